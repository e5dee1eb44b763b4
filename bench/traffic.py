"""Traffic in one shared world: robots doing errands across a building's two floors, each running
its plans through the normal runner, all in one simulated world (as `bwi fleet sim` has them), with
the coordinator's reservation table (every robot's plans reserve the elevator, doors and narrow ways,
and wait their turn or go another way) and without it (each plans alone; the navigation's local
avoidance is all there is), same seeds. The coordinator runs in-process on the world's clock; every
message goes through the fleet's contract both ways (written and read back), without a broker.

Each robot is given errands in turn (a room on the other floor, then one on this floor, ...; seeded),
the next as soon as the last ends. Figures per run:

- `makespan`: simulated seconds until every robot has done its errands (or the limit);
- `waiting`: robot-seconds standing still with an errand under way;
- `elevator_queue`: the most robots at once standing by an elevator's landing door;
- `meetings`: ticks two robots were both within a narrow doorway's or corridor's reach at once (head-on
  or crowding), and `meetings_ended`: how the errands of the robots in them ended;
- `collisions`: pairs of robots closer than their two radii (0.6 m) at some tick;
- `deadlocks`: robots whose errands were not done at the limit; `failed`: errands that failed;
- `reserved_vs_alone`: makespan with the table over without it.

    python bench/traffic.py [--robots 3 5] [--errands N] [--seed S] [--json FILE]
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

from app.fleet import contract  # noqa: E402
from app.fleet.board import Board  # noqa: E402
from app.fleet.coordinator import Coordinator  # noqa: E402
from app.fleet.gate import Gate  # noqa: E402
from app.fleet.passage import Passage  # noqa: E402
from app.fleet.sim import spread_out  # noqa: E402
from app.run.runner import Runner  # noqa: E402
from app.testing import tree_mission  # noqa: E402
from hal.nav.floor_maps import FLEET_NAVIGATION  # noqa: E402
from hal.sim import SimBackend, SimConfig  # noqa: E402
from hal.sim.robot import OneRobot  # noqa: E402
from world.loader import load_building  # noqa: E402
from world.resources import shared_resources  # noqa: E402

DT = 0.1
TREE = """
params:
  goal: {type: goal}
root:
  execute_plan: {goal: "${goal}"}
"""
NEAR_DOOR = 0.8  # metres from a narrow doorway's centre that count as in it
LANDING = 2.5  # metres from an elevator's landing door that count as queueing for it
TOUCH = 0.6  # metres between two robots' centres: their bodies touch


def errands(building, floor_of_start: str, count: int, rng: np.random.Generator) -> list[str]:
    """Rooms to go to, alternately on the other floor and on the one the robot will then be on."""
    rooms = {floor: sorted(n for n, loc in building.locations.items() if loc.floor == floor and loc.is_room)
             for floor in building.floors}
    floors, here, out = sorted(building.floors), floor_of_start, []
    for i in range(count):
        there = [f for f in floors if f != here][0] if i % 2 == 0 else here
        out.append(f"loc({rooms[there][int(rng.integers(len(rooms[there])))]})")
        here = there
    return out


def one_run(building_name: str, robots: int, count: int, seed: int, reserved: bool, limit: float) -> dict:
    building = load_building(building_name)
    names = [f"r{i}" for i in range(1, robots + 1)]
    starts = spread_out(building, robots)
    backend = SimBackend(building, list(zip(names, starts)), seed, lambda event: None,
                         SimConfig(navigation=FLEET_NAVIGATION, navigation_threads=1))
    rng = np.random.default_rng(seed)
    todo = {n: errands(building, s.floor, count, rng) for n, s in zip(names, starts)}
    resources = shared_resources(building)
    narrow_doors = [building.doors[r] for r, res in resources.items() if res.kind in ("doorway", "door")]
    landings = [building.doors[s.door] for e in building.elevators.values() for s in e.stops.values()]
    now = [0.0]
    folder = Path(f"/tmp/bench_traffic_{seed}_{robots}_{int(reserved)}_{time.monotonic_ns()}")
    folder.mkdir(parents=True)
    coordinator = Coordinator(Board(folder / "board.sqlite"), lambda: now[0])
    passages: dict[str, Passage] = {}
    outbox: list[tuple[str, bytes]] = []

    def deliver(outs) -> None:
        for out in outs:
            owner = out.topic.split("/")[2]
            if owner in passages:
                passages[owner].heard(contract.read(out.topic, out.payload))

    runners: dict[str, Runner | None] = dict.fromkeys(names)
    done = {n: 0 for n in names}
    finished_at: dict[str, float] = {}
    outcomes: list[str] = []
    waiting = 0.0
    queue = 0
    meetings = 0
    in_meeting: set[str] = set()
    meeting_outcomes: list[str] = []
    collisions: set[tuple[str, str]] = set()
    for name in names:
        passages[name] = Passage(name, lambda topic, payload: outbox.append((topic, payload)), lambda: now[0])

    def start(name: str) -> None:
        goal = todo[name][done[name]]
        pose = backend.world.robot_poses[name]
        mission = tree_mission(TREE, {"goal": goal}, building=building_name, start=pose, seed=seed)
        runner = Runner(mission, trace=False, backend=OneRobot(backend, name))
        if reserved:
            runner.context.traffic = Gate(building, passages[name], resources)
        runners[name] = runner

    for name in names:
        start(name)
    while now[0] < limit and len(finished_at) < robots:
        backend.step(DT)
        now[0] = round(now[0] + DT, 6)
        for name in names:
            runner = runners[name]
            if runner is None:
                continue
            runner.tick()
            if runner.lifecycle.finished:
                outcome = runner.result().outcome
                outcomes.append(outcome)
                if name in in_meeting:
                    meeting_outcomes.append(outcome)
                    in_meeting.discard(name)
                for resource in list(passages[name].turns):
                    passages[name].release(resource)
                done[name] += 1
                if done[name] < count:
                    start(name)
                else:
                    runners[name], finished_at[name] = None, now[0]
        for topic, payload in outbox:
            deliver(coordinator.heard(contract.read(topic, payload)))
        outbox.clear()
        deliver(coordinator.tick())
        truth = backend.world.robot_poses
        speeds = {r.name: abs(r.base.odometry().velocity.linear) for r in backend.robots}
        busy = [n for n in names if runners[n] is not None]
        waiting += DT * sum(speeds[n] < 0.05 for n in busy)
        queue = max(queue, max((sum(truth[n].floor == d.floor and speeds[n] < 0.05
                                    and math.dist((truth[n].x, truth[n].y), d.centre) < LANDING for n in busy)
                                for d in landings), default=0))
        for door in narrow_doors:
            there = [n for n in busy if truth[n].floor == door.floor
                     and math.dist((truth[n].x, truth[n].y), door.centre) < NEAR_DOOR + 0.6]
            if len(there) >= 2:
                meetings += 1
                in_meeting.update(there)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                pa, pb = truth[a], truth[b]
                if pa.floor == pb.floor and math.dist((pa.x, pa.y), (pb.x, pb.y)) < TOUCH:
                    collisions.add((a, b))
    coordinator.board.close()
    backend.close()
    return {"robots": robots, "reserved": reserved, "seed": seed,
            "makespan": round(max(finished_at.values(), default=now[0]) if len(finished_at) == robots else now[0], 1),
            "waiting": round(waiting, 1), "elevator_queue": queue, "meetings": meetings,
            "meetings_ended": {o: meeting_outcomes.count(o) for o in sorted(set(meeting_outcomes))},
            "collisions": len(collisions), "deadlocks": robots - len(finished_at),
            "failed": sum(o != "succeeded" for o in outcomes), "errands": len(outcomes)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--building", default="default")
    parser.add_argument("--robots", type=int, nargs="+", default=[3, 5])
    parser.add_argument("--errands", type=int, default=2, help="errands per robot")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--limit", type=float, default=900.0, help="simulated seconds per run at most")
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    rows = []
    for robots in args.robots:
        pair = {}
        for reserved in (False, True):
            started = time.perf_counter()
            row = one_run(args.building, robots, args.errands, args.seed, reserved, args.limit)
            row["wall_s"] = round(time.perf_counter() - started, 1)
            pair[reserved] = row
            rows.append(row)
            print(json.dumps(row), flush=True)
        ratio = pair[True]["makespan"] / pair[False]["makespan"] if pair[False]["makespan"] else None
        rows.append({"robots": robots, "reserved_vs_alone": None if ratio is None else round(ratio, 3)})
        print(json.dumps(rows[-1]), flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
