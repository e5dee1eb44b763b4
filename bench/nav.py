"""Navigation measured: planning time, localization update time, and a run of random goals.

- plan_ms: a replan as a mission pays it: the lidar scan of the simulated robot at the west end of
  GDC floor 3 (maps/real/3) goes into the costmap (a new costmap version, as the navigator makes on
  every scan), then Dijkstra to the east end, edge weights refreshed where the scan changed them.
  plan_cached_ms: the same plan again on the same costmap version (no refresh: what plan_ms used to
  measure); astar_ms the same plan with A*. The one-off setup (costmap and graph) is setup_s.
- amcl_ms: one particle-filter correction with 2000 particles x 60 beams.
- goals / goals_reached: random reachable goals across GDC floor 3 driven to one after the
  other in the simulation, half of them in open space (clearance > 0.6 m) and half inside rooms
  close to walls and furniture (clearance > 0.45 m), never inside a wall (checked against the map at every step);
  mean_speed (m/s), wall_s, rtf, and loc_error_m (median localization error over the run).
  The same run on the default building's first floor is reported under default_*.

    python bench/nav.py [--goals N] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench_data import data_file  # noqa: E402  (bench/, beside this script)

from hal.interfaces import LidarScan, Pose2D  # noqa: E402
from hal.nav.astar import plan_astar  # noqa: E402
from hal.nav.costmap import Costmap  # noqa: E402
from hal.nav.localization import ParticleFilter  # noqa: E402
from hal.nav.planner import GridGraph, plan_dijkstra  # noqa: E402
from hal.sim import SimBackend  # noqa: E402
from hal.sim.bodies import ROBOT_RADIUS  # noqa: E402
from world.loader import load_building  # noqa: E402

GDC3 = "data://utexas_gdc/maps/real/3/3.yaml"
DT = 0.1


def planning(building) -> dict[str, float]:
    grid = building.floors["3"].grid
    start = time.perf_counter()
    costmap = Costmap(grid)
    graph = GridGraph(grid, costmap.static_cost)
    setup = time.perf_counter() - start
    rows, cols = np.divmod(graph.cells, grid.cols)
    west = grid.centre_of(int(rows[np.argmin(cols)]), int(cols[np.argmin(cols)]))
    east = grid.centre_of(int(rows[np.argmax(cols)]), int(cols[np.argmax(cols)]))
    backend = SimBackend(building, [("bwibot", Pose2D(west[0], west[1], 0.0, "3"))], 0, lambda event: None)
    backend.step(DT)
    scan = backend.robots[0].lidar.scan()
    backend.close()
    plan_dijkstra(graph, costmap, west, east, 0)  # weights from the costmap: part of setup
    plan_astar(costmap, west, east)  # compiles A* once
    fresh_ms, cached_ms, astar_ms = [], [], []
    for version in range(1, 8):
        t = time.perf_counter()
        costmap.update(west[0], west[1], 0.0, scan.angles, scan.ranges)
        plan = plan_dijkstra(graph, costmap, west, east, version)
        fresh_ms.append((time.perf_counter() - t) * 1000)
        t = time.perf_counter()
        plan_dijkstra(graph, costmap, west, east, version)
        cached_ms.append((time.perf_counter() - t) * 1000)
        t = time.perf_counter()
        other = plan_astar(costmap, west, east)
        astar_ms.append((time.perf_counter() - t) * 1000)
    assert plan.found and other.found and abs(plan.cost - other.cost) < 1e-3 * plan.cost
    return {"plan_ms": round(float(np.median(fresh_ms)), 1),
            "plan_spread_ms": round(float(np.max(fresh_ms) - np.min(fresh_ms)), 1),
            "plan_cached_ms": round(float(np.median(cached_ms)), 1), "astar_ms": round(float(np.median(astar_ms)), 1),
            "plan_length_m": round(plan.length, 1), "setup_s": round(setup, 2)}


def localization(building) -> float:
    grid = building.floors["3"].grid
    pf = ParticleFilter(grid)
    x, y = building.locations["l3_500"].centre
    pf.initialise(Pose2D(x, y, 0.0))
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    scan = LidarScan(angles, np.random.default_rng(0).uniform(1.0, 8.0, 360), 20.0, 0.0)
    times = []
    for _ in range(60):
        t = time.perf_counter()
        pf.correct(scan)
        times.append((time.perf_counter() - t) * 1000)
    return round(float(np.median(times)), 3)


def reachable_spots(building, floor: str, n: int, rng: np.random.Generator, clearance: float = 0.6,
                    rooms_only: bool = False):
    """n cells in the floor's main free region with `clearance` around them (inside rooms only, if
    asked), away from where people stand."""
    grid = building.floors[floor].grid
    costmap = Costmap(grid)
    graph = GridGraph(grid, costmap.static_cost)
    from scipy.sparse.csgraph import connected_components

    _, labels = connected_components(graph.graph, directed=False)
    main = np.bincount(labels).argmax()
    ok = (labels == main) & (costmap.static_distance.ravel()[graph.cells] > clearance)
    rows, cols = np.divmod(graph.cells, grid.cols)
    if rooms_only:
        names = building.floors[floor].location_names
        label = building.floors[floor].labels[rows, cols]
        ok &= np.array([lab >= 0 and building.locations[names[lab]].is_room for lab in label])
    for person in building.people.values():
        px, py = building.locations[person.location or person.office].centre
        pr, pc = grid.cell_of(px, py)
        ok &= np.hypot(rows - pr, cols - pc) * grid.resolution > 1.5
    deep = np.flatnonzero(ok)
    picks = graph.cells[deep[rng.choice(len(deep), size=n, replace=False)]]
    rows, cols = np.divmod(picks, grid.cols)
    return [grid.centre_of(int(r), int(c)) for r, c in zip(rows, cols)], costmap.static_distance


def run_goals(building, floor: str, goals: int, seed: int = 1, limit: float = 400.0) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    open_spots, distance = reachable_spots(building, floor, goals // 2 + 1, rng)
    tight, _ = reachable_spots(building, floor, goals - goals // 2, rng, clearance=0.45, rooms_only=True)
    spots = [open_spots[0], *[p for pair in zip(open_spots[1:], tight) for p in pair], *tight[len(open_spots) - 1:]]
    grid = building.floors[floor].grid
    start = Pose2D(spots[0][0], spots[0][1], 0.0, floor)
    backend = SimBackend(building, [("bwibot", start)], seed, lambda event: None)
    robot = backend.robots[0]
    errors, reached, travelled, driving, in_wall, failures = [], 0, 0.0, 0.0, 0, []
    wall = time.perf_counter()
    for x, y in spots[1:]:
        request = robot.navigator.go_to(Pose2D(x, y, float(rng.uniform(-math.pi, math.pi)), floor))
        waited = 0.0
        while request.pending and waited < limit:
            before = backend.world.robot_poses["bwibot"]
            backend.step(DT)
            waited += DT
            truth = backend.world.robot_poses["bwibot"]
            travelled += math.hypot(truth.x - before.x, truth.y - before.y)
            row, col = grid.cell_of(truth.x, truth.y)
            if grid.blocked[row, col] or distance[row, col] < ROBOT_RADIUS - 0.05:
                in_wall += 1
            estimate = robot.navigator.pose()
            errors.append(math.hypot(truth.x - estimate.x, truth.y - estimate.y))
        driving += waited
        reached += request.status == "done"
        if request.status != "done":
            failures.append(f"({x:.1f}, {y:.1f}): {request.reason or 'timed out'}")
        if request.pending:
            robot.navigator.cancel("timed out")
    wall = time.perf_counter() - wall
    backend.close()
    return {"goals": goals, "goals_reached": reached, "steps_in_wall": in_wall,
            "mean_speed": round(travelled / max(driving, 1e-9), 3), "wall_s": round(wall, 1),
            "rtf": round(driving / wall, 1), "loc_error_m": round(float(np.median(errors)), 3),
            "loc_error_p95_m": round(float(np.percentile(errors, 95)), 3), "failures": failures}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--goals", type=int, default=20)
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    gdc = load_building(data_file(GDC3))
    figures: dict[str, float] = {**planning(gdc), "amcl_ms": localization(gdc)}
    figures.update(run_goals(gdc, "3", args.goals))
    default = run_goals(load_building("default"), "1", args.goals)
    figures.update({f"default_{k}": v for k, v in default.items()})
    rows = [
        ("replan after a scan, Dijkstra, GDC 3", f"{figures['plan_ms']} ms", "<= 100 ms",
         f"{figures['plan_length_m']} m path, west -> east; spread {figures['plan_spread_ms']} ms"),
        ("same plan, costmap unchanged", f"{figures['plan_cached_ms']} ms", "", "no refresh (the old figure)"),
        ("plan, A*, same", f"{figures['astar_ms']} ms", "", ""),
        ("AMCL update, 2000 x 60", f"{figures['amcl_ms']} ms", "<= 2 ms", ""),
    ]
    for prefix, name in (("", "GDC 3"), ("default_", "default 1")):
        f = {k[len(prefix):]: v for k, v in figures.items() if k.startswith(prefix)}
        rows += [(f"{name}: goals reached", f"{f['goals_reached']} / {f['goals']}", ">= 19 / 20",
                  f"{f['steps_in_wall']} steps in a wall"),
                 (f"{name}: localization error", f"{f['loc_error_m']} m median", "< 0.2 m",
                  f"p95 {f['loc_error_p95_m']} m"),
                 (f"{name}: mean speed, wall time", f"{f['mean_speed']} m/s", "", f"{f['wall_s']} s, {f['rtf']}x")]
    print(f"{'measure':38} {'value':>16} {'goal':>11}   notes")
    for name, value, goal, note in rows:
        print(f"{name:38} {value:>16} {goal:>11}   {note}")
    for failure in figures["failures"] + figures["default_failures"]:
        print("not reached:", failure)
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
