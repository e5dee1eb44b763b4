"""Patrols of every door on every floor of the reference data and on the default building: the doors
reached, those left out with the reasons, the round's planned and driven metres, actions per stop and
mission time, with the stops in the shortest round and, beside it, in the map's order; the route
solvers on each floor's round; and how many of the floor's locations a plan reaches from the start.

Each patrol is missions/patrol.yaml (every door but the elevators', one round) in simulation, seed 0,
from where the mission starts a robot nobody placed, with an empty folder for learned data; once with
`order: route` and once with `order: listed` (floor by floor, left to right). A patrol is the same on
every run (one seed, one trace), so it runs once; the solvers' times are the median of `--repeats`.

- route_vs_map_order: driven metres in the shortest round over driven metres in the map's order
  (goal <= 0.8 on GDC 3, maps/real/3).
- through_to_face: `gothrough(D)` immediately followed by `approach(D)`: a door gone through only to
  face it from its far side (goal 0).
- locations_plannable: locations L for which the planner (the mission's, from the start) finds a
  plan to `loc(L)`, over all locations.
- solvers: planned seconds of one round of the floor's stops by nearest neighbour, nearest neighbour
  + 2-opt and OR-Tools (world/route.py), and in the map's order with each door's best side; each
  solver's time (median and spread of the repeats).

    python bench/patrol.py [--floors real/3 default ...] [--repeats 5] [--no-plannable] [--json FILE]

JSON: per floor (by name): building, start, doors, locations, locations_plannable, unplannable, route
and listed (each: outcome, reached, left_out [[door, why]], skipped [[door, why]], planned_m,
planned_s, driven_m, actions, actions_per_stop, through_to_face, opendoor, questions, mission_s,
wall_s), route_vs_map_order, solvers {name: {planned_s, planned_m, ms_median, ms_spread}},
plannable_wall_s; and all_reached_or_named, through_to_face, wall_s for the whole bench.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench_data import data_file  # noqa: E402  (bench/, beside this script)

from app.run.mission import load_mission  # noqa: E402
from app.run.runner import PLANNER_CONFLICTS, Runner, knowledge_at  # noqa: E402
from world.facts import atom, term  # noqa: E402
from world.planner import Planner  # noqa: E402
from world.rounds import every_door, round_problem  # noqa: E402
from world.route import best_sides, nearest_neighbour, nearest_neighbour_two_opt, or_tools  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
MISSION = ROOT / "missions" / "patrol.yaml"
FLOORS = {
    "real/3": "data://utexas_gdc/maps/real/3/3.yaml",
    "real/3ne": "data://utexas_gdc/maps/real/3ne/3ne.yaml",
    "simulation/3ne": "data://utexas_gdc/maps/simulation/3ne/3ne.yaml",
    "simulation/multimap": "data://utexas_gdc/maps/simulation/multimap/combined.yaml",
    "default": "default",
}
GOAL_RATIO = 0.8  # route_vs_map_order on GDC 3
KEPT = ("patrol", "patrol_done", "action", "skipped")  # the events a patrol's figures come from


def patrol(building: str, order: str) -> tuple[dict, Runner]:
    """One patrol of every door in this order: what it reached and left out, and what it cost."""
    mission = load_mission(MISSION, {"order": order}, building, 0)
    events: list[dict] = []
    with tempfile.TemporaryDirectory() as folder:
        runner = Runner(mission, trace=False, data=Path(folder))
        runner.watch(lambda e: events.append(e) if e.get("kind") in KEPT else None)
        started = time.perf_counter()
        result = runner.run()
        wall = time.perf_counter() - started
    begun = next(e for e in events if e["kind"] == "patrol")
    done = next((e for e in events if e["kind"] == "patrol_done"), {})
    actions = [e["action"] for e in events if e["kind"] == "action" and e["event"] == "done"]
    skipped = [[e["target"], e["reason"]] for e in events if e["kind"] == "skipped"]
    through = sum(a.startswith("gothrough(") and b == "approach(" + a[len("gothrough("):]
                  for a, b in zip(actions, actions[1:]))
    return {"outcome": result.outcome, "reached": done.get("reached", 0), "left_out": begun.get("left_out", []),
            "skipped": skipped, "planned_m": begun["planned_m"], "planned_s": begun["planned_s"],
            "driven_m": done.get("driven_m", 0.0), "actions": len(actions),
            "actions_per_stop": round(len(actions) / max(1, done.get("visits", 0)), 2), "through_to_face": through,
            "opendoor": sum(a.startswith("opendoor(") for a in actions), "questions": runner.summary.questions,
            "mission_s": round(result.time, 1), "wall_s": round(wall, 1), "solver": begun["solver"]}, runner


def plannable(runner: Runner) -> tuple[list[str], float]:
    """The locations no plan reaches from where the mission started (with the mission's planner settings)."""
    mission, building = runner.mission, runner.context.building
    assert building is not None and runner.context.planner is not None
    knowledge = knowledge_at(mission, building, mission.robots[0].start)
    planner = Planner(building, knowledge, timings=False, conflicts=PLANNER_CONFLICTS,
                      out_of_reach=runner.context.planner.out_of_reach)
    started = time.perf_counter()
    missing = [name for name in building.locations if not planner.plan(atom("loc", term(name))).found]
    return missing, time.perf_counter() - started


def solvers(runner: Runner, repeats: int) -> dict[str, dict]:
    """Each solver on the floor's round (from the start, one round, open at its end), timed."""
    mission, building = runner.mission, runner.context.building
    assert building is not None and runner.context.planner is not None
    knowledge = knowledge_at(mission, building, mission.robots[0].start)
    made = round_problem(building, knowledge, every_door(building), runner.context.planner.out_of_reach)
    problem = made.problem
    ways = {"map order": lambda: best_sides(problem, range(len(made.routed)))[0],
            "nearest neighbour": lambda: nearest_neighbour(problem).nodes,
            "nearest neighbour + 2-opt": lambda: nearest_neighbour_two_opt(problem).nodes,
            "OR-Tools": lambda: or_tools(problem).nodes}
    out = {}
    for name, solve in ways.items():
        times, nodes = [], []
        for _ in range(repeats):
            started = time.perf_counter()
            nodes = solve()
            times.append((time.perf_counter() - started) * 1000)
        seconds, metres = made.length(nodes)
        out[name] = {"planned_s": seconds, "planned_m": metres, "ms_median": round(statistics.median(times), 1),
                     "ms_spread": round(max(times) - min(times), 1)}
    return out


def measure(name: str, where: str, repeats: int, with_plannable: bool) -> dict:
    building = where if where == "default" else str(data_file(where))
    route, runner = patrol(building, "route")
    listed, _ = patrol(building, "listed")
    b = runner.context.building
    assert b is not None
    row = {"building": where, "start": b.nearest_location(runner.mission.robots[0].start), "doors": len(every_door(b)),
           "locations": len(b.locations), "route": route, "listed": listed,
           "route_vs_map_order": round(route["driven_m"] / listed["driven_m"], 3) if listed["driven_m"] else None,
           "solvers": solvers(runner, repeats)}
    if with_plannable:
        missing, seconds = plannable(runner)
        row.update(locations_plannable=round(1 - len(missing) / len(b.locations), 3), unplannable=missing,
                   plannable_wall_s=round(seconds, 1))
    return row


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--floors", nargs="+", choices=list(FLOORS), default=list(FLOORS))
    parser.add_argument("--repeats", type=int, default=5, help="times each route solver is timed")
    parser.add_argument("--no-plannable", action="store_true", help="leave out locations_plannable (the slow part)")
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    started = time.perf_counter()
    floors = {}
    for name in args.floors:
        floors[name] = measure(name, FLOORS[name], args.repeats, not args.no_plannable)
        print(f"{name}: done ({time.perf_counter() - started:.0f} s)", file=sys.stderr)
    figures = {"floors": floors, "wall_s": round(time.perf_counter() - started, 1),
               "all_reached_or_named": all(f["route"]["reached"] + len(f["route"]["left_out"]) == f["doors"]
                                           for f in floors.values()),
               "through_to_face": sum(f[o]["through_to_face"] for f in floors.values() for o in ("route", "listed"))}
    report(figures)
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1) + "\n")
    return 0


def report(figures: dict) -> None:
    floors = figures["floors"]
    print(f"{'floor':20} {'doors':>5} {'reached':>7} {'left':>4} {'planned m':>9} {'driven m':>13} {'ratio':>5} "
          f"{'act/stop':>9} {'mission s':>11} {'wall s':>11} {'thru':>4} {'plannable':>9}")
    print(f"{'':20} {'':>5} {'':>7} {'out':>4} {'route':>9} {'route  map':>13} {'':>5} {'route map':>9} "
          f"{'route  map':>11} {'route  map':>11} {'':>4}")
    for name, f in floors.items():
        r, m = f["route"], f["listed"]
        share = f"{f['locations_plannable']:.2f}" if "locations_plannable" in f else "-"
        print(f"{name:20} {f['doors']:5d} {r['reached']:7d} {len(r['left_out']):4d} {r['planned_m']:9.0f} "
              f"{r['driven_m']:6.0f} {m['driven_m']:6.0f} {f['route_vs_map_order'] or 0:5.2f} "
              f"{r['actions_per_stop']:4.1f} {m['actions_per_stop']:4.1f} {r['mission_s']:5.0f} {m['mission_s']:5.0f} "
              f"{r['wall_s']:5.0f} {m['wall_s']:5.0f} {r['through_to_face'] + m['through_to_face']:4d} {share:>9}")
    for name, f in floors.items():
        for door, why in f["route"]["left_out"]:
            print(f"  {name}: left out {door}: {why}")
        for door, why in f["route"]["skipped"] + f["listed"]["skipped"]:
            print(f"  {name}: skipped {door}: {why}")
        unplanned = f"; no plan reaches {len(f['unplannable'])} of its {f['locations']} locations" \
            if f.get("unplannable") else ""
        print(f"  {name}: from {f['start']}, {f['route']['outcome']} ({f['route']['solver']}), "
              f"{f['listed']['outcome']} in map order{unplanned}")
    print(f"\n{'route solvers (one round)':26} {'solver':26} {'planned s':>9} {'planned m':>9} {'ms':>7} {'spread':>7}")
    for name, f in floors.items():
        for solver, r in f["solvers"].items():
            print(f"{name:26} {solver:26} {r['planned_s']:9.1f} {r['planned_m']:9.1f} {r['ms_median']:7.0f} "
                  f"{r['ms_spread']:7.0f}")
    gdc = floors.get("real/3")
    if gdc is not None:
        print(f"\nGDC 3: driven {gdc['route_vs_map_order']:.2f} of the map order's (goal <= {GOAL_RATIO})")
    print(f"every door reached or named with a reason: {figures['all_reached_or_named']}; doors gone through "
          f"only to face them: {figures['through_to_face']}; bench wall {figures['wall_s']:.0f} s")


if __name__ == "__main__":
    sys.exit(main())
