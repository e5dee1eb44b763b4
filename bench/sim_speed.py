"""How fast the simulation runs: real-time factor with 1 to 100 robots, each with a
360-ray lidar at 10 Hz, on the default building and on GDC floor 3 (maps/real/3).

As in a mission, each robot navigates with the full stack (hal/nav: costmap updates from its
scans, Dijkstra replans, DWA, AMCL corrections as it moves) to a random goal, and on to another
when it arrives or gives up. The wandering figures of before are kept beside them: robots that
drive forward and turn away from what their lidar sees, without navigation (ray casting and
bodies only). The real-time factor is simulated seconds over wall seconds for the whole loop.

    python bench/sim_speed.py [--seconds S] [--robots N [--diagnose]] [--compare REV [--repeats K]] [--json FILE]

--robots N runs only GDC floor 3 with N robots, navigating. --compare REV runs that configuration (N
100 unless given) here and at commit REV in the same session, K times each in turns, each in a fresh
process: REV's tree is exported with `git archive` to a temporary folder with ../shared beside it, and
its own bench/sim_speed.py's run is run there; the key rtf_N_compare has REV, the medians and their
ratio (here over REV), every run, and the load averages before and after. --diagnose (with --robots N)
lists each relocalization with the estimate's true error (ground truth) before it and after its turn:
how many were of robots that were not lost, and how many left a robot in a wrong place.

Each run has a fresh process, so that its peak resident memory is its own. JSON keys: rtf_1, rtf_10,
rtf_25, rtf_50, rtf_100 (navigating, GDC floor 3), rss_mb_* (peak resident MB of that run; rss_mb_100
is the issue's), default_rtf_* (default building), wander_rtf_* / default_wander_rtf_* for the
wandering robots.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from at_commit import AtCommit  # noqa: E402
from bench_data import data_file  # noqa: E402  (bench/, beside this script)

from hal.interfaces import Pose2D, Velocity  # noqa: E402
from hal.nav.floor_maps import FLEET_NAVIGATION  # noqa: E402
from hal.sim import SimBackend, SimConfig  # noqa: E402
from hal.sim.bodies import ROBOT_RADIUS  # noqa: E402
from world.loader import load_building  # noqa: E402

GDC3 = "data://utexas_gdc/maps/real/3/3.yaml"
DT = 0.1


def free_spots(building, n: int, rng: np.random.Generator) -> list[Pose2D]:
    """n random poses in free space with a robot's clearance, apart from each other."""
    spots: list[Pose2D] = []
    floor = next(iter(building.floors))
    grid = building.floors[floor].grid
    blocked = grid.blocked
    free = np.argwhere(~blocked)
    clearance = int(math.ceil((ROBOT_RADIUS + 0.1) / grid.resolution))
    while len(spots) < n:
        row, col = free[rng.integers(len(free))]
        window = blocked[max(row - clearance, 0):row + clearance + 1, max(col - clearance, 0):col + clearance + 1]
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


class Relocalizations:
    """Each relocalization a robot starts, with its estimate's true error (ground truth, which navigation
    never sees) just before the step that decided it and when its turn in place ended: a robot that was
    where it believed (error under FALSE_ERROR) relocalized for nothing, and one that ends far off was put
    in a wrong place by the global search."""

    def __init__(self) -> None:
        self.events: list[dict] = []
        self.verdicts: list[dict] = []
        self._before: dict[str, float] = {}

    def emit(self, event: dict) -> None:
        if event.get("kind") == "nav" and event.get("event") in ("recovery", "recovered", "relocalized"):
            self.events.append(event)

    def before_step(self, backend: SimBackend) -> None:
        self._before = {robot.name: error_of(backend, robot) for robot in backend.robots}

    def after_step(self, backend: SimBackend, now: float) -> None:
        by_name = {robot.name: robot for robot in backend.robots}
        for event in self.events:
            name = event["robot"]
            if event["event"] == "recovered" and event["recovery"] == "relocalize":
                open_ = [v for v in self.verdicts if v["robot"] == name and "error_after" not in v]
                if open_:
                    open_[-1]["error_after"] = round(error_of(backend, by_name[name]), 2)
            elif event["event"] == "relocalized" or event.get("recovery") == "relocalize":
                self.verdicts.append({"robot": name, "t": round(now, 1), "error_before": round(self._before[name], 2),
                                      "fit": event.get("fit"), "reason": event.get("reason", "filter lost")})
        self.events.clear()

    def summary(self) -> dict:
        return {"relocalizations": len(self.verdicts),
                "false_relocalizations": sum(v["error_before"] < FALSE_ERROR for v in self.verdicts),
                "ended_off": sum(v.get("error_after", 0.0) > ENDED_OFF for v in self.verdicts),
                "verdicts": self.verdicts}


FALSE_ERROR = 0.5  # metres: a robot whose estimate was this close to the truth was not lost
ENDED_OFF = 1.0  # metres: a relocalization that left the estimate this far off put the robot in a wrong place


def error_of(backend: SimBackend, robot) -> float:
    """How far (metres) the robot's estimate is from where it really is."""
    truth, believed = backend.world.robot_poses[robot.name], robot.navigator.pose()
    return math.hypot(truth.x - believed.x, truth.y - believed.y)


def rtf(source: str, robots: int, seconds: float, seed: int = 0, navigate: bool = True,
        diagnose: bool = False) -> dict:
    """Run `robots` robots for `seconds` of sim time, navigating to random goals (or wandering), in
    this process: the real-time factor overall and per 5 simulated seconds, setup seconds, goals
    reached, and the process's peak resident memory (MB); with `diagnose`, also each relocalization
    with the estimate's true error before and after it (Relocalizations; the loop's time then includes
    reading every robot's ground truth each step)."""
    building = load_building(source)
    rng = np.random.default_rng(seed)
    start = time.perf_counter()
    watch = Relocalizations() if diagnose else None
    backend = SimBackend(building, [(f"r{i}", p) for i, p in enumerate(free_spots(building, robots, rng))],
                         seed, watch.emit if watch else lambda event: None, SimConfig(navigation=FLEET_NAVIGATION))
    setup = time.perf_counter() - start
    steps, chunk = int(round(seconds / DT)), int(round(5.0 / DT))
    drive = Errands(building, rng) if navigate else wander
    chunks = []
    start = last = time.perf_counter()
    for step in range(1, steps + 1):
        for robot in backend.robots:
            drive(robot)
        if watch:
            watch.before_step(backend)
        backend.step(DT)
        if watch:
            watch.after_step(backend, step * DT)
        if step % chunk == 0:
            now = time.perf_counter()
            chunks.append(chunk * DT / (now - last))
            last = now
    wall = time.perf_counter() - start
    backend.close()
    searches = sum(robot.navigator.filter.searches for robot in backend.robots)  # one floor
    figures = {"rtf": steps * DT / wall, "chunks": chunks, "setup": setup,
               "arrived": drive.arrived if navigate else 0, "rss_mb": peak_rss_mb(), "searches": searches}
    return figures | (watch.summary() if watch else {})


def peak_rss_mb() -> float:
    """The process's peak resident memory (VmHWM), in MB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def in_fresh_process(*args, **kwargs) -> dict:
    """`rtf` in a process of its own: its memory is its own run's, and nothing is warm from the last."""
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        return pool.submit(rtf, *args, **kwargs).result()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated seconds per run")
    parser.add_argument("--robots", type=int, metavar="N", help="only GDC floor 3 with N robots, navigating")
    parser.add_argument("--compare", metavar="REV", help="run GDC floor 3 (N robots) here and at commit REV")
    parser.add_argument("--repeats", type=int, default=1, metavar="K", help="with --compare: runs of each")
    parser.add_argument("--json", metavar="FILE")
    parser.add_argument("--diagnose", action="store_true",
                        help="with --robots: list each relocalization with the estimate's true error")
    args = parser.parse_args()
    if args.robots is not None and args.robots < 1 or args.repeats < 1:
        parser.error("--robots and --repeats take a count of 1 or more")
    if args.diagnose and (args.robots is None or args.compare):
        parser.error("--diagnose goes with --robots N (and not with --compare)")
    if args.compare:
        figures = compare(args.compare, args.robots or 100, args.seconds, args.repeats)
    elif args.diagnose:
        figures = diagnose(args.seconds, args.robots)
    else:
        figures = table(args.seconds, args.robots)
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")
    return 0


def table(seconds: float, robots: int | None) -> dict:
    """Every configuration (or GDC floor 3 with `robots` only), printed as a table; the figures."""
    figures: dict[str, float] = {}
    rows = []
    plan = [("default building", "default_", "default", (1, 10, 25)),
            ("GDC floor 3", "", str(data_file(GDC3)), (1, 10, 25, 50, 100))]
    if robots is not None:
        plan = [("GDC floor 3", "", str(data_file(GDC3)), (robots,))]
    for label, prefix, source, counts in plan:
        for n in counts:
            run = in_fresh_process(source, n, seconds)
            wander = robots is None and n <= 25
            wandering = in_fresh_process(source, n, seconds, navigate=False)["rtf"] if wander else math.nan
            figures[f"{prefix}rtf_{n}"] = round(run["rtf"], 2)
            if wander:
                figures[f"{prefix}wander_rtf_{n}"] = round(wandering, 2)
            figures[f"{prefix}goals_reached_{n}"] = run["arrived"]
            figures[f"{prefix}rss_mb_{n}"] = round(run["rss_mb"], 1)
            rows.append((label, n, run, wandering))
    print(f"real-time factor over {seconds:g} simulated seconds, each run in a fresh process; navigating: "
          "the full navigation stack as fleets configure it (FLEET_NAVIGATION) to random goals, lidar at 10 Hz; "
          "wandering: bodies and lidars only. Spread: the real-time factor of each 5 simulated s.")
    print(f"{'world':18} {'robots':>6} {'navigating':>11} {'median 5 s':>11} {'p10-p90':>13} {'wandering':>10} "
          f"{'goals':>6} {'setup s':>8} {'peak RSS MB':>12}")
    for label, n, run, wandering in rows:
        p10, p50, p90 = np.percentile(run["chunks"], [10, 50, 90]) if run["chunks"] else (math.nan,) * 3
        wander = f"{wandering:>9.1f}x" if math.isfinite(wandering) else f"{'-':>10}"
        print(f"{label:18} {n:>6} {run['rtf']:>10.2f}x {p50:>10.2f}x {p10:>6.2f}-{p90:<6.2f} {wander} "
              f"{run['arrived']:>6} {run['setup']:>8.2f} {run['rss_mb']:>12.0f}")
    print("goals: rtf_10 >= 10, rtf_25 >= 5, rtf_100 >= 1.5 (GDC floor 3), rss_mb_100 <= 2000")
    return figures


def diagnose(seconds: float, robots: int) -> dict:
    """GDC floor 3 with `robots` navigating, each relocalization listed with its estimate's true error."""
    run = in_fresh_process(str(data_file(GDC3)), robots, seconds, diagnose=True)
    print(f"GDC floor 3, {robots} robots navigating, {seconds:g} simulated s: {run['rtf']:.2f}x (ground truth read "
          f"each step), {run['arrived']} goals, {run['searches']} global searches, {run['relocalizations']} "
          f"relocalizations: {run['false_relocalizations']} of robots under {FALSE_ERROR} m from the truth, "
          f"{run['ended_off']} ending over {ENDED_OFF} m off")
    print(f"{'robot':>6} {'t s':>6} {'error m':>8} {'after m':>8} {'fit':>5}  reason")
    for v in run["verdicts"]:
        print(f"{v['robot']:>6} {v['t']:>6.1f} {v['error_before']:>8.2f} {v.get('error_after', math.nan):>8.2f} "
              f"{v['fit'] if v['fit'] is not None else math.nan:>5.2f}  {v['reason']}")
    return {f"rtf_{robots}": round(run["rtf"], 2)} | {k: run[k] for k in (
        "arrived", "searches", "relocalizations", "false_relocalizations", "ended_off", "verdicts")}


def compare(rev: str, robots: int, seconds: float, repeats: int) -> dict:
    """GDC floor 3 with `robots` navigating here and at commit `rev`, in turns, `repeats` times each:
    the medians and their ratio (here over rev), printed and as rtf_N_compare."""
    source = str(data_file(GDC3))
    load_before = os.getloadavg()
    runs: list[tuple[dict, dict]] = []
    with AtCommit(rev) as there:
        # A short run at each first, so that neither tree's timed runs compile what numba caches.
        in_fresh_process(source, 2, 1.0)
        there.rtf(source, 2, 1.0)
        for k in range(repeats):
            runs.append((in_fresh_process(source, robots, seconds), there.rtf(source, robots, seconds)))
            print(f"run {k + 1}/{repeats}: here {runs[-1][0]['rtf']:.2f}x, at {rev} {runs[-1][1]['rtf']:.2f}x "
                  f"(load {' '.join(f'{x:.1f}' for x in os.getloadavg())})", flush=True)
    here, old = (statistics.median(run[i]["rtf"] for run in runs) for i in (0, 1))
    print(f"GDC floor 3, {robots} robots navigating, {seconds:g} simulated s, {repeats} run(s) of each in turns, "
          f"each in a fresh process")
    print(f"{'tree':24} {'median':>8} {'runs':>30} {'goals':>12}")
    for i, label in ((0, "here"), (1, f"{rev} ({there.commit[:9]})")):
        rtfs, goals = " ".join(f"{run[i]['rtf']:.2f}" for run in runs), " ".join(str(run[i]["arrived"]) for run in runs)
        print(f"{label:24} {(here, old)[i]:>7.2f}x {rtfs:>30} {goals:>12}")
    print(f"ratio here / {rev}: {here / old:.2f}; load averages (1, 5, 15 min) before "
          f"{' '.join(f'{x:.1f}' for x in load_before)}, after {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    return {f"rtf_{robots}": round(here, 2), f"rtf_{robots}_compare": {
        "rev": rev, "commit": there.commit, "robots": robots, "seconds": seconds,
        "rtf": round(here, 2), "rtf_rev": round(old, 2), "ratio": round(here / old, 3),
        "runs": [{"rtf": round(a["rtf"], 3), "rtf_rev": round(b["rtf"], 3), "goals": a["arrived"],
                  "goals_rev": b["arrived"]} for a, b in runs],
        "load_before": [round(x, 2) for x in load_before], "load_after": [round(x, 2) for x in os.getloadavg()]}}


if __name__ == "__main__":
    sys.exit(main())
