"""Guiding visitors on GDC floor 3 (the real map): visitors come up by elevator and ask for a room;
robots at work around the floor are sent to stand at the decision points of their way (corridor
junctions, the elevator lobby) and show an arrow and say the way when the visitor comes near, then go
back to their tasks (app.fleet.guidance: visitor seconds + weight x robot seconds diverted, greedy;
re-planned after each wrong turn). Compared: nobody guiding (the visitor asks or reads the signs at
each junction), 1 to 4 robots guiding, and one robot escorting the visitor (the only robot, or the
best placed of 4). All in-process on the walkways (app.fleet.guided_visit): kinematic robots at the
planner's speed, simulated visitors (hal.sim.humans.visitors) with their own pace and chances of a
wrong turn; no MQTT, no physics. The last row lets the planner choose for each visitor between 4
robots standing and one escorting, by its objective (app.fleet.guidance.best).

Each seed draws where the 4 robots work (rooms of the floor), then each visitor's room and traits
(pace, chance of a wrong turn where shown the way, of finding it alone, seconds asking) and their
choices' own seed: the same for every configuration, so the rows differ by the guidance only. Figures
per configuration, per visitor (mean over a seed's visitors), then median and spread (25th-75th
percentile) over seeds:

- `visitor_s`: seconds from asking at the elevator to the room (the wait they were asked for, and the
  escort's fetching, included); LIMIT (900 s) for one who never got there;
- `wrong_turns`: ways taken other than the shortest from where they were;
- `robot_min`: robot minutes away from their tasks (travel, standing, going back);
- `reached`: the share of visitors who reached their room within LIMIT.

Same seed => same numbers.

    python bench/guidance.py [--seeds N] [--visitors V] [--weight W] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_data import data_file  # noqa: E402

from app.fleet.guidance import WEIGHT  # noqa: E402
from app.fleet.guided_visit import GuidedVisit, GuideRobot, VisitResult  # noqa: E402
from hal.sim.humans.visitors import Traits, Visitor, destinations, draw_traits  # noqa: E402
from world.loader import load_building  # noqa: E402
from world.walkways import Walkways, entrance, walkways  # noqa: E402

GDC3 = "data://utexas_gdc/maps/real/3/3.yaml"
ROBOTS = 4
CONFIGS = (("nobody", 0, False), ("1 guiding", 1, False), ("2 guiding", 2, False), ("3 guiding", 3, False),
           ("4 guiding", 4, False), ("escort (1 robot)", 1, True), ("escort (best of 4)", 4, True),
           ("planner's choice (4)", 4, None))
FIGURES = ("visitor_s", "wrong_turns", "robot_min", "reached")


def draw(ways: Walkways, seed: int, visitors: int) -> tuple[list[str], list[tuple[str, Traits, int]]]:
    """Where the robots work, and each visitor's room, traits and choices' seed, for `seed`."""
    rng = random.Random(seed)
    rooms = [n for n in sorted(ways.centres) if n not in ways.cabs]
    homes = rng.sample(rooms, ROBOTS)
    goals = destinations(ways)
    return homes, [(rng.choice(goals), draw_traits(rng), rng.randrange(2**31)) for _ in range(visitors)]


def visit(ways: Walkways, homes: list[str], goal: str, traits: Traits, choices: int, robots: int, escort: bool | None,
          weight: float) -> VisitResult:
    team = [GuideRobot(f"r{i + 1}", home, home, ways.centres[home]) for i, home in enumerate(homes[:robots])]
    visitor = Visitor("visitor", ways, entrance(ways), goal, traits, random.Random(choices))
    return GuidedVisit(ways, team, visitor, escort=escort, weight=weight).run()


def run(seeds: int, visitors: int, weight: float) -> dict:
    ways = walkways(load_building(str(data_file(GDC3))), "3")
    per_seed: dict[str, list[dict[str, float]]] = {name: [] for name, _, _ in CONFIGS}
    for seed in range(seeds):
        homes, people = draw(ways, seed, visitors)
        for name, robots, escort in CONFIGS:
            results = [visit(ways, homes, goal, traits, choices, robots, escort, weight)
                       for goal, traits, choices in people]
            per_seed[name].append({
                "visitor_s": statistics.fmean(r.time for r in results),
                "wrong_turns": statistics.fmean(r.wrong_turns for r in results),
                "robot_min": statistics.fmean(r.diverted_minutes for r in results),
                "reached": statistics.fmean(1.0 if r.reached else 0.0 for r in results)})
    summary = {}
    for name, rows in per_seed.items():
        summary[name] = {}
        for figure in FIGURES:
            values = sorted(row[figure] for row in rows)
            q = statistics.quantiles(values, n=4, method="inclusive") if len(values) > 1 else [values[0]] * 3
            summary[name][figure] = {"median": round(statistics.median(values), 3), "p25": round(q[0], 3),
                                     "p75": round(q[2], 3)}
    return {"building": GDC3, "seeds": seeds, "visitors_per_seed": visitors, "weight": weight,
            "configurations": summary,
            "per_seed": {name: [{k: round(v, 3) for k, v in row.items()} for row in rows]
                         for name, rows in per_seed.items()}}


def table(figures: dict) -> str:
    lines = [f"GDC floor 3: {figures['seeds']} seeds x {figures['visitors_per_seed']} visitors, weight "
             f"{figures['weight']:g}; median [25th-75th percentile] over seeds, per visitor",
             f"{'':20} {'visitor s':>22} {'wrong turns':>18} {'robot min':>18} {'reached':>18}"]
    for name, row in figures["configurations"].items():
        cells = [f"{row[f]['median']:.2f} [{row[f]['p25']:.2f}-{row[f]['p75']:.2f}]" for f in FIGURES]
        lines.append(f"{name:20} {cells[0]:>22} {cells[1]:>18} {cells[2]:>18} {cells[3]:>18}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--visitors", type=int, default=5, help="visitors per seed")
    parser.add_argument("--weight", type=float, default=WEIGHT, help="visitor seconds a robot second is worth")
    parser.add_argument("--json", metavar="FILE", help="write the figures to FILE")
    args = parser.parse_args(argv)
    if args.seeds < 1 or args.visitors < 1 or args.weight < 0:
        parser.error("--seeds and --visitors must be at least 1, --weight not negative")
    figures = run(args.seeds, args.visitors, args.weight)
    print(table(figures))
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
