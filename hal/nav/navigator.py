"""The navigator: go to a pose on the current floor using the costmap, the planners, the DWA controller
(its commands kept clear of the people the lidar sees walking: hal/nav/people_ahead.py) and AMCL,
swapping all of them per floor (the map multiplexer) when the robot rides an elevator.

`go_to` returns a Request that stays pending while the robot drives, with feedback of the distance left;
it finishes within tolerance, and fails when there is no path or when the robot has not got closer for
`stuck_time` seconds. When the map has a way but what the lidar sees blocks it (someone in a doorway), the
robot stops and tries again every `retry` seconds for `patience` seconds before it fails (move_base's
planner patience). The backend calls `step(dt)` once per tick.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from hal.interfaces import Base, Lidar, NavigationFeedback, Pose2D, Velocity, wrap_angle
from hal.nav.astar import plan_astar
from hal.nav.astar import refusal as astar_refusal
from hal.nav.controller import DWAController
from hal.nav.costmap import INSCRIBED, static_costs
from hal.nav.floor_maps import FloorMaps, NavigationConfig
from hal.nav.path_server import PathServer
from hal.nav.people_ahead import PeopleAhead
from hal.nav.planner import ESCAPE, Plan, in_driveable_part, nearest, plan_dijkstra, thinned
from hal.nav.planner import refusal as dijkstra_refusal
from hal.nav.recovery import STUCK, Recovering, Recovery
from hal.nav.relocalization import Within
from hal.request import Request
from world.building import Building

Emit = Callable[[dict[str, Any]], None]
PATH_SPACING = 0.5  # metres between the points of path()
IDLE_CORRECTION = 10.0  # between goals, correct after ten times the usual motion
AHEAD_BOUND = 4.0  # a re-route of the way ahead costing more than this per metre of it is given up
DETOUR = 2.0  # re-routing ahead, a replan to the goal costing more than this times the route is given up
REGION_STD = 0.5  # metres: localize_at with a wider spread than this was given a region (a room), not a pose


class Navigator(PathServer, Recovering):
    """Navigation for one robot from its base and lidar only (no ground truth)."""

    def __init__(self, robot: str, base: Base, lidar: Lidar, building: Building, start: Pose2D, emit: Emit,
                 rng: np.random.Generator, config: NavigationConfig | None = None):
        self.robot, self.base, self.lidar, self.building, self.emit = robot, base, lidar, building, emit
        self.config = config or NavigationConfig()
        self.maps = FloorMaps(building, self.config, rng, lidar.scan().range_max)
        self.controller = DWAController(self.config.controller)
        self.people = PeopleAhead(self.config.controller.limits, self.config.costmap.robot_radius)  # who walks where
        self.floor = start.floor
        self.costmap, self.graph, self.filter = self.maps.get(self.floor)
        self.filter.initialise(start)
        self._odom = self._odom_now = base.odometry().pose  # when the particles last moved, and now
        self._scan_stamp = -1.0
        self._costmap_version = 0
        self._costmap_at = -math.inf  # the stamp of the scan the costmap was last updated from
        self.goal: Pose2D | None = None
        self.request: Request[NavigationFeedback] | None = None
        self.plan: Plan | None = None
        self._path: tuple[Plan | None, list[tuple[float, float]]] = (None, [])  # the plan, thinned
        self._now = 0.0
        self._replan_at = 0.0
        self._best = (math.inf, 0.0)
        self._blocked_since: float | None = None  # when the way became blocked by what the lidar sees
        self._cleared = False  # whether the obstacle layer was cleared while blocked
        self._route: Plan | None = None  # the last plan found for this goal (kept while the way is blocked)
        self._searched_at = -math.inf  # when it last searched all the way to the goal
        self._way: tuple[Pose2D, float] | None = None  # giving way: the real goal, and how long to stay aside
        self._hold_until: float | None = None  # giving way: aside, until then
        self._latched = False  # within the goal's xy tolerance since it was last reached: it only turns
        self._plan_due = False  # a new goal's first search, at the next step
        self._paused_until = -math.inf  # pause(): standing still until then, the goal kept
        self._silent_since: float | None = None  # when the lidar fell silent under a goal (a safe stop)
        self._recovery: Recovery | None = None  # the manoeuvre under way (hal/nav/recovery.py)
        self._recovered = False  # whether this goal has had its recovery
        self._relocalized = False  # whether this goal has had a relocalization (its one, lost or not)
        self._misfits = 0  # filter corrections in a row whose scan fitted the map badly (hal/nav/recovery.py)
        self._tracked: tuple[Pose2D, Pose2D] | None = None  # relocalizing: the pose tracked before, its odometry
        self._searched_globally_at = -math.inf  # when it last started a global search (hal/nav/recovery.py)
        self._room: tuple[Within, float] | None = None  # a room it was told it is in, when to search it next

    # -- what the robot believes ----------------------------------------------------------

    def pose(self) -> Pose2D:
        """The filter's estimate, carried on by the odometry since the particles last moved (AMCL's map -> odom)."""
        estimate, _ = self.filter.estimate()
        before, now = self._odom, self._odom_now
        if now == before:
            return Pose2D(estimate.x, estimate.y, estimate.theta, self.floor)
        turn = estimate.theta - before.theta
        dx, dy = now.x - before.x, now.y - before.y
        c, s = math.cos(turn), math.sin(turn)
        return Pose2D(estimate.x + c * dx - s * dy, estimate.y + s * dx + c * dy,
                      wrap_angle(estimate.theta + now.theta - before.theta), self.floor)

    def localize_at(self, pose: Pose2D, std: tuple[float, float, float]) -> None:
        """Start the filter again around `pose`, where the robot is now (an operator's initial pose). A wide
        spread (a room someone named, not a pose) is searched for where the scan fits best in it, as a
        relocalization is: particles strewn over a room by its size alone leave the estimate a metre or more
        off, and the lidar's walls drawn from there close the way out on the costmap."""
        self.filter.initialise(Pose2D(pose.x, pose.y, pose.theta, self.floor), std=std)
        self._room = None
        if min(std[0], std[1]) > REGION_STD:
            def room(x: float, y: float) -> bool:
                return abs(x - pose.x) <= 2 * std[0] and abs(y - pose.y) <= 2 * std[1]

            self.filter.relocalize(self.lidar.scan(), within=room)
            self._room = (room, self._now)  # searched again until its scans fit (recovery.py), first now
        self._odom = self._odom_now = self.base.odometry().pose
        self._look_in_room(self.lidar.scan())

    def can_reach(self, floor: str, x: float, y: float) -> bool:
        """Whether its map lets it drive to (x, y) on `floor` from the floor's driveable part."""
        grid = self.building.floors[floor].grid
        return in_driveable_part(grid, static_costs(grid, self.config.costmap), x, y)

    @property
    def blocked(self) -> bool:
        """Whether it is waiting for a way that what the lidar sees blocks (the map has one)."""
        return self.request is not None and self._blocked_since is not None and self._way is None

    def blocked_for(self) -> float:
        """Seconds it has been `blocked` (0 when it is not)."""
        return self._now - self._blocked_since if self.blocked and self._blocked_since is not None else 0.0

    def people_near(self, within: float) -> list[tuple[float, float]]:
        """Where the people its lidar tracks were last seen, those within `within` metres of it (its
        own estimate, never the simulator's truth)."""
        here = self.pose()
        return [(x, y) for _, x, y in (t.seen[-1] for t in self.people.tracks)
                if math.hypot(x - here.x, y - here.y) <= within]

    def give_way(self, spot: Pose2D, wait: float) -> bool:
        """Step aside to `spot`, stay there `wait` seconds, then go on to the goal: the request stays pending
        (who asked sees only that it takes longer). For a fleet, when another robot and this one block each
        other. Whether it went (not without a goal, nor when `spot` cannot be reached)."""
        if self.request is None or self.goal is None or self._way is not None:
            return False
        here = self.pose()
        plan = self._search((here.x, here.y), (spot.x, spot.y))
        if not plan.found:
            return False
        self._way, self.goal, self.plan, self._route, self._latched = (self.goal, wait), spot, plan, plan, False
        self._blocked_since, self._cleared, self._best = None, False, (math.inf, self._now)
        self._replan_at = self._now + self.config.replan_period
        self.controller.reset()
        self.emit({"kind": "nav", "robot": self.robot, "event": "giving way",
                   "to": [round(spot.x, 2), round(spot.y, 2)]})
        return True

    def pause(self, seconds: float) -> None:
        """Stand still for `seconds` from now, keeping the goal (0: go on at the next step)."""
        self._paused_until = self._now + max(seconds, 0.0)
        if seconds > 0:
            self.base.stop()
            self.emit({"kind": "nav", "robot": self.robot, "event": "paused", "seconds": round(seconds, 2)})

    def _go_on(self) -> None:
        """Back from giving way: on to the real goal."""
        assert self._way is not None
        self.goal, self._way, self._hold_until, self._route, self._latched = self._way[0], None, None, None, False
        self._blocked_since, self._cleared, self._best = None, False, (math.inf, self._now)
        self.controller.reset()
        self._replan(first=True)

    def path(self) -> list[tuple[float, float]]:
        """The way the robot means to go: its plan, a point every half metre (empty without one)."""
        if self.plan is None:
            return []
        if self._path[0] is not self.plan:
            self._path = (self.plan, thinned(self.plan.points, PATH_SPACING))
        return self._path[1]

    def change_floor(self, floor: str, pose: Pose2D) -> None:
        """The robot is now on `floor` near `pose` (after an elevator ride): swap maps and localization."""
        self.cancel("changed floor")
        self.floor = floor
        self.costmap, self.graph, self.filter = self.maps.get(floor)
        self.localize_at(pose, (0.3, 0.3, 0.15))
        self.emit({"kind": "nav", "robot": self.robot, "event": "floor", "floor": floor})

    # -- goals ------------------------------------------------------------------------------

    def go_to(self, pose: Pose2D) -> Request[NavigationFeedback]:
        self.cancel("new goal")
        request: Request[NavigationFeedback] = Request(f"go to ({pose.x:.2f}, {pose.y:.2f}) on floor {pose.floor}")
        self.request, self.goal = request, pose
        if pose.floor and pose.floor != self.floor:
            self._fail(f"the goal is on floor {pose.floor} and the robot on floor {self.floor}: take an elevator")
            return request
        self._best = (math.inf, self._now)
        self._blocked_since, self._cleared = None, False
        self._recovered, self._relocalized, self._misfits = False, False, 0
        self.controller.reset()
        # The search runs at the robot's next step, with its navigation (in a fleet, in a thread of its own): what
        # the map alone rules out is refused now.
        reason = self._ruled_out(pose)
        if reason:
            self._fail(reason)
        else:
            self._plan_due = True
        return request

    def _ruled_out(self, goal: Pose2D) -> str:
        """Why the planner would refuse, by the map alone, to search from here to `goal` ("" if it
        would search): what the lidar marks there (someone standing on the goal) may yet go."""
        here = self.pose()
        if self.config.planner == "astar":
            return astar_refusal(self.costmap, (here.x, here.y), (goal.x, goal.y), by_map=True)
        assert self.graph is not None
        return dijkstra_refusal(self.graph, (here.x, here.y), (goal.x, goal.y))

    def cancel(self, why: str = "cancelled") -> None:
        if self.request is not None and self.request.pending:
            self.request.cancel()
            self.emit({"kind": "nav", "robot": self.robot, "event": "cancelled", "why": why})
        self.request, self.goal, self.plan, self._route = None, None, None, None
        self._way, self._hold_until, self._plan_due, self._latched = None, None, False, False
        self._recovery = None
        self.base.stop()

    def _fail(self, reason: str) -> None:
        assert self.request is not None
        self.base.stop()
        self.emit({"kind": "nav", "robot": self.robot, "event": "failed", "reason": reason})
        self.request.fail(reason)
        self.request, self.goal, self.plan, self._route = None, None, None, None
        self._way, self._hold_until = None, None

    def _search(self, start: tuple[float, float], goal: tuple[float, float], bound: float = math.inf) -> Plan:
        """A plan from start to goal; with A*, none when it would cost more than `bound`."""
        if self.config.planner == "astar":
            return plan_astar(self.costmap, start, goal, bound)
        assert self.graph is not None
        return plan_dijkstra(self.graph, self.costmap, start, goal, self._costmap_version)

    def _reroute_ahead(self, start: tuple[float, float]) -> Plan | None:
        """The plan with only its next `replan_ahead` metres searched again (None: search it all)."""
        if self.config.replan_ahead <= 0 or self._route is None:
            return None
        points = self._route.points
        near, _ = nearest(points, *start)
        along = np.cumsum(np.hypot(*np.diff(points[near:], axis=0).T)) if len(points) - near > 1 else np.zeros(0)
        beyond = np.flatnonzero(along > self.config.replan_ahead)
        if len(beyond) == 0:
            return None  # the goal is near: search all the way
        join = near + 1 + int(beyond[0])
        # A way round costing more than this is no way round: search it all (and pay for that only then).
        bound = AHEAD_BOUND * self.config.replan_ahead + 10.0
        head = self._search(start, (float(points[join, 0]), float(points[join, 1])), bound)
        if not head.found:
            return None
        rest = points[join:]
        c = self.costmap.cost_at(rest[:, 0], rest[:, 1])
        tail = float((np.hypot(*np.diff(rest, axis=0).T) * 0.5 * (c[1:] + c[:-1])).sum()) if len(rest) > 1 else 0.0
        return Plan(np.concatenate([head.points, rest[1:]]), head.cost + tail)

    def _replan(self, first: bool = False) -> None:
        assert self.goal is not None
        here = self.pose()
        start, goal = (here.x, here.y), (self.goal.x, self.goal.y)
        plan = None if first else self._reroute_ahead(start)
        # Waiting for a blocked way, a robot re-routing ahead looks all the way to the goal again only every half
        # patience (else it re-routes ahead, if it has a route): a failed search of a whole floor is the dearest.
        if plan is None and (self._blocked_since is None or self.config.replan_ahead <= 0
                             or self._now - self._searched_at >= self.config.patience / 2):
            # With a route already, a way round costing more than DETOUR times it counts as none: a search
            # that fails explores the whole floor, and robots in each other's way make many fail.
            bound = DETOUR * self._route.cost + 20.0 if self.config.replan_ahead > 0 and self._route else math.inf
            plan = self._search(start, goal, bound)
            self._searched_at = self._now
        if plan is None:
            plan = Plan(np.empty((0, 2)), math.inf, "no path: the way ahead is blocked")
        self._replan_at = self._now + self.config.replan_period
        if self._way is not None and not plan.found:
            self._go_on()  # the way aside is blocked too: back to the goal
            return
        if not plan.found:
            self.plan = None
            if not self.costmap.joined_by_map(start, goal):
                self._give_up(plan.reason, lost_only=True)
                return
            if self._blocked_since is None:
                self._blocked_since = self._now
                self.emit({"kind": "nav", "robot": self.robot, "event": "blocked", "reason": plan.reason})
            elif not self._cleared and self._now - self._blocked_since >= self.config.patience / 2:
                self._cleared = True  # halfway: forget old marks and look again
                self.costmap.clear_obstacles()
                self._update_costmap()
                self.emit({"kind": "nav", "robot": self.robot, "event": "cleared"})
                self._replan()
                return
            if self._now - self._blocked_since >= self.config.patience:
                self._give_up(f"blocked: {plan.reason} (something in the way for {self.config.patience:.0f} s)",
                              lost_only=True)
                return
            self.base.stop()
            self._replan_at = self._now + self.config.retry
            return
        if self._blocked_since is not None:  # the way is clear again: waiting was not being stuck
            self._blocked_since, self._cleared, self._best = None, False, (self._best[0], self._now)
        self.plan = self._route = plan
        if first:
            self.emit({"kind": "nav", "robot": self.robot, "event": "plan", "length": round(plan.length, 2),
                       "goal": [round(self.goal.x, 2), round(self.goal.y, 2)]})

    # -- every tick ----------------------------------------------------------------------------

    def step(self, dt: float) -> None:
        self._now += dt
        self._localize()
        if self.request is not None and self._silent():
            return
        if self._recovery is not None:
            self._recovering()
            return
        if self._plan_due:
            self._plan_due = False
            if self.request is not None and self.goal is not None:
                self._update_costmap()
                self._replan(first=True)
        if self.request is not None and self.goal is not None and self.plan is None and self._now >= self._replan_at:
            self._replan()  # waiting for a blocked way
        if self._paused_until > -math.inf:
            if self._now < self._paused_until - 1e-9:
                if self.request is not None:
                    self.base.stop()
                    self._best = (self._best[0], self._now)  # standing still on purpose is not being stuck
                return
            self._paused_until = -math.inf
            self.emit({"kind": "nav", "robot": self.robot, "event": "resumed"})
        if self.request is None or self.goal is None or self.plan is None:
            return
        here = self.pose()
        distance = math.hypot(self.goal.x - here.x, self.goal.y - here.y)
        near, left = nearest(self.plan.points, here.x, here.y)
        self.request.feedback["distance_left"] = left
        if self._way is not None:
            if self._hold_until is None and distance <= max(self.config.xy_tolerance, 0.3):
                self._hold_until = self._now + self._way[1]
            if self._hold_until is not None:
                self.base.stop()
                if self._now >= self._hold_until:
                    self._go_on()
                return
        # As move_base's latch_xy_goal_tolerance: once there, it only turns, though turning moves the estimate
        # (else a robot on the tolerance's edge swings between turning to the goal's yaw and driving back to it).
        self._latched = distance <= self.config.xy_tolerance * (2.0 if self._latched else 1.0)
        if self._latched:
            if abs(wrap_angle(self.goal.theta - here.theta)) <= self.config.yaw_tolerance:
                self.base.stop()
                self.emit({"kind": "nav", "robot": self.robot, "event": "arrived"})
                self.request.finish(NavigationFeedback(distance, self._now))
                self.request, self.goal, self.plan, self._route = None, None, None, None
                return
            self.base.set_velocity(self.controller.turn_to(here, self.goal.theta, self.base.odometry().velocity))
            return
        # Progress is measured along the plan: the way to a goal may first lead away from it.
        if left < self._best[0] - 0.3:
            self._best = (left, self._now)
        elif self._now - self._best[1] > self.config.stuck_time:
            self._give_up(f"{STUCK}: no closer to the goal for {self.config.stuck_time:.0f} s")
            return
        if self._now >= self._replan_at or self._blocked_ahead(near):
            self._replan()
            if self.plan is None:
                return
        command = self.controller.command(here, v := self.base.odometry().velocity, self.plan.points, self.costmap)
        if command == Velocity() and distance > self.config.xy_tolerance:
            self._replan_at = min(self._replan_at, self._now + 1.0)  # boxed in: look for another way soon
        self.base.set_velocity(self.people.guard(here, v, command, self._now, self.costmap))

    def _localize(self) -> None:
        self._odom_now = self.base.odometry().pose
        scan = self.lidar.scan()
        if scan.stamp <= self._scan_stamp:
            return
        self._scan_stamp = scan.stamp
        # As AMCL: the particles move by the odometry since they last moved only when the filter updates (after
        # update_min_d or update_min_a); in between, the pose is the last estimate carried on by the odometry
        # (`pose`). Between goals it corrects ten times less often: a fleet standing by should not pay for it.
        if self.filter.due(1.0 if self.request is not None else IDLE_CORRECTION, self._odom, self._odom_now):
            self.filter.predict(self._odom, self._odom_now)
            self._odom = self._odom_now
            before = self.filter.relocalizations
            self.filter.correct(scan)
            if self.filter.relocalizations > before:  # the plan was made from where it thought it was
                self.emit({"kind": "nav", "robot": self.robot, "event": "relocalized", "floor": self.floor})
                self._replan_at = self._now
            elif self.request is not None:
                self._watch_fit(scan)
        self._look_in_room(scan)
        if self.request is None:
            return  # nobody reads the obstacle layer or who walks where between goals
        self.people.see(scan, self.pose(), self.costmap)
        if scan.stamp - self._costmap_at >= self.config.costmap.update_period - 1e-9:  # a fleet: move_base's rate
            self._update_costmap()

    def _update_costmap(self) -> None:
        scan, here = self.lidar.scan(), self.pose()
        self._costmap_at = scan.stamp
        self.costmap.update(here.x, here.y, here.theta, scan.angles, scan.ranges, scan.mount)
        self._costmap_version += 1

    def _blocked_ahead(self, near: int) -> bool:
        """Whether the plan touches something in its next 3 m, from plan point `near` (the robot's)."""
        assert self.plan is not None
        points = self.plan.points
        skip = int(ESCAPE / self.costmap.grid.resolution)  # where the robot is now does not count
        ahead = points[near + skip:near + int(3.0 / self.costmap.grid.resolution)]
        return bool(np.any(~(self.costmap.cost_at(ahead[:, 0], ahead[:, 1]) < INSCRIBED)))
