"""Nav2's shipped behaviour trees on our navigation: each XML file of a folder (navigation2's
nav2_bt_navigator/behavior_trees, fetched) read unchanged, and each that loads run in the simulation
of the default building from the lab to the lounge (l1_113; `{goals}`: the kitchen, then the lounge).
A table: file, loads or why not, outcome, ticks, mission seconds, wall seconds, metres from the goal.

    python bench/nav2_trees.py FOLDER [--ticks 3000] [--json FILE]

A tree that never finishes by design (follow_point.xml keeps following the goal) ends at the tick limit.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from app.run.mission import Limits
from app.run.runner import Runner
from app.testing import tree_mission
from hal.interfaces import Pose2D
from world.diagnostics import LoadError
from world.loader import load_building

START = Pose2D(23.0, 10.5, 0.0, "1")  # in the lab


def run_one(path: Path, ticks: int, goals: list[Pose2D]) -> dict:
    row: dict = {"file": path.name}
    try:
        mission = tree_mission(path, start=START, limits=Limits(seconds=ticks / 10, ticks=ticks))
    except LoadError as error:
        row["loads"] = False
        row["why"] = [str(d).split(": ", 1)[-1] for d in error.diagnostics]
        return row
    began = time.perf_counter()
    runner = Runner(mission, blackboard={"goal": goals[-1], "goals": goals})
    try:
        while runner.ticks < ticks and not runner.lifecycle.finished:
            runner.tick()
        result, truth = runner.result(), runner.backend.world.robot_poses["bwibot"]
    finally:
        runner.backend.close()
    return {**row, "loads": True, "outcome": result.outcome, "reason": result.reason, "ticks": result.ticks,
            "seconds": round(result.time, 1), "wall": round(time.perf_counter() - began, 2),
            "from_goal": round(math.hypot(truth.x - goals[-1].x, truth.y - goals[-1].y), 2)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--ticks", type=int, default=3000)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    files = sorted(args.folder.glob("*.xml"))
    if not files:
        print(f"{args.folder}: no XML files", file=sys.stderr)
        return 2
    building = load_building("default")
    goals = [Pose2D(*building.locations[n].centre, 0.0, "1") for n in ("l1_kitchen", "l1_113")]
    rows = [run_one(f, args.ticks, goals) for f in files]
    print(f"{'file':<72} {'outcome':<10} {'ticks':>6} {'sim s':>6} {'wall s':>6} {'m off':>6}")
    for r in rows:
        if not r["loads"]:
            print(f"{r['file']:<72} does not load: {'; '.join(r['why'])[:140]}")
        else:
            print(f"{r['file']:<72} {r['outcome']:<10} {r['ticks']:>6} {r['seconds']:>6} {r['wall']:>6} "
                  f"{r['from_goal']:>6}")
    loaded = [r for r in rows if r["loads"]]
    print(f"{len(loaded)} of {len(rows)} load; {sum(r['outcome'] == 'succeeded' for r in loaded)} succeed")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
