"""Navigation's settings (NavigationConfig; the fleet's, FLEET_NAVIGATION) and what a navigator
builds from them for each floor it drives on (FloorMaps: costmap, planning graph, particle filter)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hal.nav.astar import landmarks_of
from hal.nav.controller import ControllerConfig
from hal.nav.costmap import Costmap, CostmapConfig
from hal.nav.localization import LocalizationConfig, ParticleFilter
from hal.nav.planner import GridGraph, where_it_fits
from hal.nav.shared import per_map
from world.building import Building


@dataclass(frozen=True)
class NavigationConfig:
    planner: str = "dijkstra"  # or "astar"
    replan_period: float = 3.0  # seconds
    # 0: every replan searches all the way to the goal (NavFn). Above 0: a replan re-routes only the
    # next `replan_ahead` metres of the plan and keeps the rest, which nothing the robot has seen since
    # can have changed when it lies beyond its costmap window; it searches to the goal if that fails.
    # A fleet sharing one process cannot afford full searches across a large floor every few seconds.
    replan_ahead: float = 0.0
    xy_tolerance: float = 0.25
    yaw_tolerance: float = 0.3
    stuck_time: float = 20.0  # seconds without getting 0.3 m closer along the plan
    patience: float = 10.0  # seconds to wait for a way the lidar sees blocked (the map has one)
    retry: float = 1.0  # seconds between searches while the way is blocked
    costmap: CostmapConfig = field(default_factory=CostmapConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    localization: LocalizationConfig = field(default_factory=LocalizationConfig)


# Many robots in one process: A* reads each robot's costmap (Dijkstra would need its own copy of the
# floor's edge weights, 48 MB on GDC floor 3); it replans only when the way ahead is blocked (move_base's
# default planner_frequency 0), re-routing the next 8 m first; the costmap takes in a scan every 0.2 s
# (move_base's usual 5 Hz); localization keeps 500 particles (AMCL's least while it tracks well) and
# updates after 0.2 m or 30 degrees (ROS AMCL's update_min_d / _a defaults). Blocked, a robot searches
# again every 2 s: robots in each other's way make most searches fail (100 robots on GDC floor 3: the
# real-time factor 5-7% higher than retrying every second, in three runs side by side, and as many goals).
FLEET_NAVIGATION = NavigationConfig(planner="astar", replan_ahead=8.0, replan_period=math.inf, retry=2.0,
                                    costmap=CostmapConfig(update_period=0.2),
                                    localization=LocalizationConfig(particles=500, update_min_d=0.2,
                                                                    update_min_a=math.pi / 6))


class FloorMaps:
    """What navigation keeps per floor: costmap, planning graph, particle filter (made when first needed)."""

    def __init__(self, building: Building, config: NavigationConfig, rng: np.random.Generator, max_range: float):
        self.building, self.config, self.rng, self.max_range = building, config, rng, max_range
        self._floors: dict[str, tuple[Costmap, GridGraph | None, ParticleFilter]] = {}

    def get(self, floor: str) -> tuple[Costmap, GridGraph | None, ParticleFilter]:
        if floor not in self._floors:
            grid = self.building.floors[floor].grid
            costmap = Costmap(grid, self.config.costmap)
            # The graph's structure is the floor's, shared by every robot on it; its weights are this
            # robot's (A* needs no graph: it reads the costmap).
            graph = None
            if self.config.planner == "dijkstra":
                graph = per_map(grid, ("graph", self.config.costmap.shape_of_costs),
                                lambda: GridGraph(grid, costmap.static_cost)).alike()
            else:
                landmarks_of(costmap)
            particles = ParticleFilter(grid, self.config.localization, self.rng, self.max_range)
            particles.can_be = where_it_fits(costmap, graph)
            self._floors[floor] = (costmap, graph, particles)
        return self._floors[floor]
