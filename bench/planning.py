"""ASP planning measured on the GDC simulation multimap (2 floors, 2 elevators).

For goals across rooms and floors, from l3_414b: the time to the first (shortest) plan, the time
to the cost-optimal plan, plan lengths and costs (seconds, from the default action costs). In the
same run, the same problems in the equivalent PDDL domain (bench/pddl/navigation.pddl) solved by
Fast Downward (optimal, A* + LM-cut) through unified-planning: its time and plan cost side by side.
Needs the bench extra (pip install -e '.[bench]'); --no-pddl leaves Fast Downward out.

    python bench/planning.py [--goals N] [--no-pddl] [--json FILE]

JSON: goals, first_max_s, optimal_max_s, proven (goals whose cheapest plan the ASP planner proved
cheapest; the others are the cheapest within `within_steps`), fast_downward_max_s, same_costs (goals
where both planners' costs agree: Fast Downward's A* proves its own), and per goal: goal, first_s,
optimal_s, first_steps, optimal_steps, optimal_cost_s, proven, within_steps, fast_downward_s,
fast_downward_parse_s, fast_downward_cost_s, fast_downward_steps.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench_data import data_file  # noqa: E402  (bench/, beside this script)
from pddl_twin import Twin  # noqa: E402

from world.facts import term  # noqa: E402
from world.knowledge import KnowledgeBase  # noqa: E402
from world.loader import load_building  # noqa: E402
from world.planner import Planner  # noqa: E402

MULTIMAP = "data://utexas_gdc/maps/simulation/multimap/combined.yaml"
START = "l3_414b"


def goals_across(building, n: int, seed: int = 0) -> list[str]:
    """n rooms reachable from the start, alternating floors."""
    rng = np.random.default_rng(seed)
    joined = building.reachable_from(START) - {START}
    by_floor = {f: sorted(name for name, loc in building.locations.items()
                          if loc.floor == f and loc.kind != "elevator" and name in joined)
                for f in sorted(building.floors)}
    floors = list(by_floor)
    picks = []
    for i in range(n):
        rooms = [r for r in by_floor[floors[i % len(floors)]] if r not in picks]
        picks.append(rooms[int(rng.integers(len(rooms)))])
    return picks


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--goals", type=int, default=12)
    parser.add_argument("--no-pddl", action="store_true", help="leave out Fast Downward")
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    building = load_building(data_file(MULTIMAP))
    twin = None if args.no_pddl else Twin(building, KnowledgeBase.from_building(building, START))
    folder = tempfile.TemporaryDirectory()
    rows = []
    for room in goals_across(building, args.goals):
        planner = Planner(building, KnowledgeBase.from_building(building, START), time_limit=30.0)
        goal = f"loc({term(room)})"
        t = time.perf_counter()
        first = planner.plan(goal)
        first_s = time.perf_counter() - t
        t = time.perf_counter()
        best = planner.plan(goal, optimal=True)
        optimal_s = time.perf_counter() - t
        assert first.found and best.found, (goal, first.reason, best.reason)
        rows.append({"goal": goal, "floor": building.locations[room].floor, "first_s": round(first_s, 3),
                     "optimal_s": round(optimal_s, 3), "first_steps": len(first), "optimal_steps": len(best),
                     "optimal_cost_s": best.cost, "proven": best.optimal, "within_steps": best.within})
        if twin is not None:
            solved = twin.solve(START, room, Path(folder.name))
            rows[-1].update({"fast_downward_s": round(solved.seconds, 3), "fast_downward_parse_s":
                             round(solved.parse_seconds, 3), "fast_downward_cost_s": solved.cost,
                             "fast_downward_steps": len(solved.plan)})
    figures = {"goals": len(rows), "first_max_s": max(r["first_s"] for r in rows),
               "optimal_max_s": max(r["optimal_s"] for r in rows), "proven": sum(r["proven"] for r in rows),
               "per_goal": rows}
    if twin is not None:
        figures["fast_downward_max_s"] = max(r["fast_downward_s"] for r in rows)
        figures["same_costs"] = sum(abs(r["fast_downward_cost_s"] - r["optimal_cost_s"]) < 0.05 for r in rows)
    print(f"{'goal':28} {'floor':>5} {'first s':>8} {'optimal s':>10} {'steps':>6} {'opt steps':>9} {'cost s':>7}"
          + (f" {'FD s':>7} {'FD cost s':>9} {'FD steps':>8}" if twin else ""))
    for r in rows:
        print(f"{r['goal']:28} {r['floor']:>5} {r['first_s']:8.3f} {r['optimal_s']:10.3f} {r['first_steps']:6d} "
              f"{r['optimal_steps']:9d} {r['optimal_cost_s']:7.1f}"
              + (f" {r['fast_downward_s']:7.3f} {r['fast_downward_cost_s']:9.1f} {r['fast_downward_steps']:8d}"
                 if twin else ""))
    print(f"\n{figures['goals']} goals from {START}: first plan at most {figures['first_max_s']:.3f} s, "
          f"cost-optimal at most {figures['optimal_max_s']:.3f} s (goal <= 2 s); proven cheapest: "
          f"{figures['proven']} (the others are the cheapest within {min(r['within_steps'] for r in rows)}+ steps)")
    if twin is not None:
        print(f"Fast Downward (optimal): at most {figures['fast_downward_max_s']:.3f} s "
              f"({max(r['fast_downward_s'] / r['optimal_s'] for r in rows):.1f}x the ASP planner's time at worst); "
              f"same optimal cost on {figures['same_costs']} of {len(rows)} goals")
    folder.cleanup()
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
