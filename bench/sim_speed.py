"""How fast the simulation runs: real-time factor with 1, 10 and 25 robots, each with a
360-ray lidar at 10 Hz, on the default building and on GDC floor 3 (maps/real/3).

As in a mission, each robot navigates with the full stack (hal/nav: costmap updates from its
scans, Dijkstra replans, DWA, AMCL corrections as it moves) to a random goal, and on to another
when it arrives or gives up. The wandering figures of before are kept beside them: robots that
drive forward and turn away from what their lidar sees, without navigation (ray casting and
bodies only). The real-time factor is simulated seconds over wall seconds for the whole loop.

    python bench/sim_speed.py [--seconds S] [--json FILE]

JSON keys: rtf_1, rtf_10, rtf_25 (navigating, GDC floor 3), default_rtf_* (default building), and
wander_rtf_* / default_wander_rtf_* for the wandering robots.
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

from hal.interfaces import Pose2D, Velocity  # noqa: E402
from hal.sim import SimBackend  # noqa: E402
from hal.sim.bodies import ROBOT_RADIUS  # noqa: E402
from world.loader import load_building  # noqa: E402

GDC3 = Path(__file__).resolve().parents[2] / "shared" / "data" / "utexas_gdc" / "maps" / "real" / "3" / "3.yaml"
DT = 0.1


def free_spots(building, n: int, rng: np.random.Generator) -> list[Pose2D]:
    """n random poses in free space with a robot's clearance, apart from each other."""
    spots: list[Pose2D] = []
    floor = next(iter(building.floors))
    grid = building.floors[floor].grid
    free = np.argwhere(~grid.blocked)
    clearance = int(math.ceil((ROBOT_RADIUS + 0.1) / grid.resolution))
    while len(spots) < n:
        row, col = free[rng.integers(len(free))]
        window = grid.blocked[max(row - clearance, 0):row + clearance + 1, max(col - clearance, 0):col + clearance + 1]
        x, y = grid.centre_of(int(row), int(col))
        if window.any() or any(math.hypot(x - s.x, y - s.y) < 1.0 for s in spots):
            continue
        spots.append(Pose2D(x, y, float(rng.uniform(-math.pi, math.pi)), floor))
    return spots


def wander(robot) -> None:
    scan = robot.lidar.scan()
    ahead = np.abs(scan.angles) < 0.5
    close = np.min(scan.ranges[ahead]) if ahead.any() else np.inf
    if close < 1.0 or robot.base.bumped:
        robot.base.set_velocity(Velocity(0.0, 0.8))
    else:
        robot.base.set_velocity(Velocity(0.6, 0.0))


class Errands:
    """Sends each robot to a random goal, and to another once it has arrived or given up."""

    def __init__(self, building, rng: np.random.Generator):
        self.goals = free_spots(building, 200, rng)
        self.rng = rng
        self.requests: dict[str, object] = {}
        self.arrived = 0

    def __call__(self, robot) -> None:
        request = self.requests.get(robot.name)
        if request is not None and request.pending:
            return
        self.arrived += request is not None and request.status == "done"
        goal = self.goals[int(self.rng.integers(len(self.goals)))]
        self.requests[robot.name] = robot.navigator.go_to(goal)


def rtf(building, robots: int, seconds: float, seed: int = 0, navigate: bool = True) -> tuple[float, float, int]:
    """(real-time factor, setup seconds, goals reached) of `robots` robots for `seconds` of sim time,
    navigating to random goals (or wandering)."""
    rng = np.random.default_rng(seed)
    start = time.perf_counter()
    backend = SimBackend(building, [(f"r{i}", p) for i, p in enumerate(free_spots(building, robots, rng))],
                         seed, lambda event: None)
    setup = time.perf_counter() - start
    steps = int(round(seconds / DT))
    drive = Errands(building, rng) if navigate else wander
    start = time.perf_counter()
    for _ in range(steps):
        for robot in backend.robots:
            drive(robot)
        backend.step(DT)
    wall = time.perf_counter() - start
    backend.close()
    return steps * DT / wall, setup, drive.arrived if navigate else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated seconds per run")
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    figures: dict[str, float] = {}
    rows = []
    for label, prefix, source in (("default building", "default_", "default"), ("GDC floor 3", "", str(GDC3))):
        building = load_building(source)
        for n in (1, 10, 25):
            factor, setup, arrived = rtf(building, n, args.seconds)
            wandering, _, _ = rtf(building, n, args.seconds, navigate=False)
            figures[f"{prefix}rtf_{n}"] = round(factor, 2)
            figures[f"{prefix}wander_rtf_{n}"] = round(wandering, 2)
            figures[f"{prefix}goals_reached_{n}"] = arrived
            rows.append((label, n, factor, wandering, arrived, setup))
    print(f"real-time factor over {args.seconds:g} simulated seconds; navigating: the full navigation stack to "
          "random goals (as in a mission); wandering: bodies and lidars only")
    print(f"{'world':18} {'robots':>6} {'navigating':>11} {'wandering':>10} {'goals reached':>14} {'setup s':>8}"
          "   goals: >= 30x (1), >= 5x (10)")
    for label, n, factor, wandering, arrived, setup in rows:
        print(f"{label:18} {n:>6} {factor:>10.1f}x {wandering:>9.1f}x {arrived:>14} {setup:>8.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
