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
- `head_on`: standoffs (two busy robots within NEAR metres, both with their way blocked), and
  `head_on_ended`: how each ended: one stepped aside by the local rule (`local`), one backed off
  as the coordinator told it (`coordinator`), or neither (`unresolved`: their navigation gave up);
- `turn_waits`: robot-seconds standing before a shared resource for its turn (reserved only);
- `collisions`: pairs of robots closer than their two radii (0.6 m) at some tick;
- `deadlocks`: robots that stood (moved less than STALL_MOVE metres) for STALL seconds with an errand
  under way (TURN_STALL while waiting in a queue for their turn; STALL from when their turn came),
  detected and reported in `stalls` (the errand is then ended: nobody waits forever), and robots
  whose errands were not done at the limit; `failed`: errands that failed;
- `reserved_vs_alone`: makespan with the table over without it.

Both runs have the robots' local give-way rules (app.fleet.giving_way, app.fleet.making_room: each
robot hears the others' states, through the contract, every STATE_EVERY seconds and when its way
becomes blocked or clear; an idle robot makes room for a blocked busy one, of two busy ones in a
standoff the one whose name sorts later steps aside). With the table, a robot blocked in a shared
resource tells the coordinator (`blocked`), which settles a head-on meeting there by the traffic
rule (app.fleet.traffic) and tells the loser to back off: it steps aside off the winner's way.

    python bench/traffic.py [--robots 3 5] [--errands N] [--seed S] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.fleet import contract  # noqa: E402
from app.fleet.agent import STATE_EVERY  # noqa: E402
from app.fleet.board import Board  # noqa: E402
from app.fleet.coordinator import Coordinator  # noqa: E402
from app.fleet.gate import Gate  # noqa: E402
from app.fleet.giving_way import NEAR  # noqa: E402
from app.fleet.making_room import MakingRoom  # noqa: E402
from app.fleet.passage import Passage  # noqa: E402
from app.fleet.peers import Peers  # noqa: E402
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
SETTLE = 3.0  # seconds the coordinator has to settle a standoff it was told of before the local rule does
STALL, STALL_MOVE = 90.0, 0.5  # a busy robot that moved less than STALL_MOVE metres in STALL seconds is stuck
TURN_STALL = 300.0  # seconds standing in a queue for its turn before a robot counts as stuck (a queue moves)
QUEUE_GAP = 1.0  # seconds since its gate last said it waits for a turn that a robot still counts as queueing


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


LOGGED = ("planned", "replan", "gave_up", "reached", "traffic", "action")  # kinds --events keeps


def one_run(building_name: str, robots: int, count: int, seed: int, reserved: bool, limit: float,
            events: Callable[[dict], object] | None = None) -> dict:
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
    folder = tempfile.TemporaryDirectory(prefix="bwi-traffic-")  # the coordinator's journal, gone with the run
    coordinator = Coordinator(Board(Path(folder.name) / "board.sqlite"), lambda: now[0])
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
    navigators = {robot.name: robot.navigator for robot in backend.robots}
    peers = {name: Peers(name) for name in names}
    stated = {name: (-math.inf, False, False) for name in names}  # (when, blocked, busy) at the last state sent
    room = MakingRoom(building)
    gates: dict[str, Gate] = {}
    standoffs: dict[tuple[str, str], float] = {}  # two busy robots blocking each other -> since when
    head_on_ended: list[str] = []
    told_blocked: dict[str, tuple[str, float]] = {}  # robot -> (resource, when) it said it is blocked in
    backing: dict[str, str] = {}  # robot told to back off -> for whom
    entered: dict[tuple[str, str], tuple[float, float]] = {}  # (robot, resource) -> where it went in
    still_since = {name: (0.0, backend.world.robot_poses[name]) for name in names}
    stalls: list[dict] = []
    waited_at: dict[str, float] = {}  # robot -> when its gate last said it waits for its turn
    turn_waits, logged = 0.0, 0

    def standing(name: str) -> bool:
        """Whether a robot stands with nowhere to go: done, or waiting for its turn (it makes room then)."""
        gate = gates.get(name)
        return runners[name] is None or (gate is not None and gate.waiting and navigators[name].request is None)

    def tell_states() -> None:
        """Each robot's state to the others (through the contract) every STATE_EVERY seconds and on a change."""
        for name in names:
            navigator, busy = navigators[name], not standing(name)
            at, said, was = stated[name]
            if now[0] - at < STATE_EVERY - 1e-9 and navigator.blocked == said and busy == was:
                continue
            pose = navigator.pose()
            topic = contract.topic("state", name)
            body = contract.read(topic, contract.write(
                "state", robot=name, time=now[0], busy=busy, blocked=navigator.blocked,
                pose={"x": round(pose.x, 3), "y": round(pose.y, 3), "theta": round(pose.theta, 3),
                      "floor": pose.floor})).body
            for other in names:
                if other != name:
                    peers[other].heard(body, now[0])
            stated[name] = (now[0], navigator.blocked, busy)

    def settle_standoffs() -> None:
        """Standoffs of two busy robots: counted, and (with the table) told to the coordinator when one
        of them is in a shared resource; a robot told to back off steps aside off the other's way."""
        blocked = [n for n in names if not standing(n) and navigators[n].blocked]
        poses = {n: navigators[n].pose() for n in blocked}
        pairs = {(a, b) for i, a in enumerate(blocked) for b in blocked[i + 1:] if poses[a].floor == poses[b].floor
                 and math.dist((poses[a].x, poses[a].y), (poses[b].x, poses[b].y)) <= NEAR}
        for pair in pairs - set(standoffs):
            standoffs[pair] = now[0]
        for pair in set(standoffs) - pairs:
            since = standoffs.pop(pair)
            how = [s.by for s in room.log if s.robot in pair and s.to in pair and s.at >= since - 1e-9]
            head_on_ended.append("unresolved" if not how else "local" if how[-1] == "local" else "coordinator")
        if not reserved:
            return
        for name in names:
            if name not in blocked:
                told_blocked.pop(name, None)
        for a, b in sorted(pairs):
            contested = sorted(gates[a].held | gates[b].held) if a in gates and b in gates else []
            for resource in contested[:1]:
                for name in (a, b):
                    if told_blocked.get(name, ("", 0.0))[0] == resource:
                        continue
                    told_blocked[name] = (resource, now[0])
                    went_in = entered.get((name, resource))
                    here = poses[name]
                    way_back = math.dist((here.x, here.y), went_in) if went_in else 0.0
                    passages[name].enter(resource, via=gates[name].via_now() or name, way_back=way_back, blocked=True)
        for name in names:
            gate = gates.get(name)
            if gate is None or runners[name] is None:
                continue
            for resource in sorted(gate.held):
                if (name, resource) not in entered:
                    pose = navigators[name].pose()
                    entered[(name, resource)] = (pose.x, pose.y)
            told = [r for r, turn in passages[name].turns.items() if turn.status == "back_off"]
            for resource in told:
                turn = passages[name].turns[resource]
                other = turn.holder or ""
                if backing.get(name) == other or other not in navigators:
                    continue
                there = navigators[other].pose()
                step = room.steps_aside(name, navigators[name], True, other, there, now[0], "coordinator",
                                        off=[(x, y) for x, y in navigators[other].path()[:40]])
                if step is not None:
                    backing[name] = other
                    turn.status = "wait"  # its turn comes after the other's (the coordinator moved it)

    def watch_stalls() -> None:
        """A busy robot that has not moved for STALL seconds is stuck: reported, its errand ended."""
        for name in names:
            runner = runners[name]
            here = backend.world.robot_poses[name]
            since, there = still_since[name]
            moved = here.floor != there.floor or math.dist((here.x, here.y), (there.x, there.y)) > STALL_MOVE
            if name in gates and gates[name].waiting:
                waited_at[name] = now[0]
            # Queueing for a turn, a robot stands still for up to TURN_STALL; its turn come, it has STALL
            # from then to move. A replan while queueing (a moved window) is not its turn: for the tick
            # between, the gate says it waits for nothing (before, both ended a queue's long wait at once as a stall).
            queueing = now[0] - waited_at.get(name, -math.inf) <= QUEUE_GAP
            limit, since = (TURN_STALL, since) if queueing else (STALL, max(since, waited_at.get(name, since)))
            if runner is None or moved:
                still_since[name] = (now[0], here)
            elif now[0] - since >= limit and not runner.stop.requested:
                near = sorted(n for n in names if n != name and backend.world.robot_poses[n].floor == here.floor
                              and math.dist((here.x, here.y), (backend.world.robot_poses[n].x,
                                                               backend.world.robot_poses[n].y)) <= NEAR)
                waits = sorted(passages[name].turns) if reserved else []
                stalls.append({"robot": name, "at": now[0], "goal": todo[name][done[name]],
                               "where": [round(here.x, 1), round(here.y, 1), here.floor], "near": near,
                               "turns": waits})
                runner.stop.request(f"stuck for {limit:.0f} s: a deadlock, reported")
                if events is not None:
                    events({"t": now[0], "kind": "stall", **stalls[-1]})

    def start(name: str) -> None:
        goal = todo[name][done[name]]
        pose = backend.world.robot_poses[name]
        mission = tree_mission(TREE, {"goal": goal}, building=building_name, start=pose, seed=seed)
        runner = Runner(mission, trace=False, backend=OneRobot(backend, name))
        if events is not None:
            runner.watch(lambda event, n=name, e=done[name]: events(
                {"t": now[0], "robot": n, "errand": e, **event}) if event.get("kind") in LOGGED else None)
        if reserved:
            gates[name] = runner.context.traffic = Gate(building, passages[name], resources,
                                                        where=navigators[name].pose)
            backing.pop(name, None)
            for key in [k for k in entered if k[0] == name]:
                del entered[key]
        runners[name] = runner
        still_since[name] = (now[0], backend.world.robot_poses[name])  # a new errand: its own clock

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
        tell_states()
        settle_standoffs()
        room.tick(navigators, {n: not standing(n) for n in names}, peers, now[0],
                  local={n: now[0] - told_blocked.get(n, ("", -math.inf))[1] >= SETTLE for n in names},
                  waiting_for={n: gates[n].holders for n in gates if runners[n] is not None and standing(n)})
        watch_stalls()
        if events is not None:
            for step in room.log[logged:]:
                events({"t": now[0], "kind": "steps_aside", "robot": step.robot, "to": step.to, "by": step.by,
                        "spot": [round(step.spot.x, 1), round(step.spot.y, 1)]})
        logged = len(room.log)
        turn_waits += DT * sum(gate.waiting and runners[n] is not None for n, gate in gates.items())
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
    folder.cleanup()
    backend.close()
    return {"robots": robots, "reserved": reserved, "seed": seed,
            "makespan": round(max(finished_at.values(), default=now[0]) if len(finished_at) == robots else now[0], 1),
            "waiting": round(waiting, 1), "elevator_queue": queue, "meetings": meetings,
            "meetings_ended": {o: meeting_outcomes.count(o) for o in sorted(set(meeting_outcomes))},
            "head_on": len(head_on_ended) + len(standoffs),
            "head_on_ended": {o: head_on_ended.count(o) for o in sorted(set(head_on_ended))},
            "turn_waits": round(turn_waits, 1), "stalls": stalls,
            "collisions": len(collisions), "deadlocks": len(stalls) + robots - len(finished_at),
            "failed": sum(o != "succeeded" for o in outcomes), "errands": len(outcomes)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--building", default="default")
    parser.add_argument("--robots", type=int, nargs="+", default=[3, 5])
    parser.add_argument("--errands", type=int, default=2, help="errands per robot")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--limit", type=float, default=900.0, help="simulated seconds per run at most")
    parser.add_argument("--json", metavar="FILE")
    parser.add_argument("--modes", nargs="+", choices=("alone", "reserved"), default=["alone", "reserved"])
    parser.add_argument("--events", metavar="FILE", help="each robot's plans, actions and traffic, JSON lines")
    args = parser.parse_args()
    rows = []
    for robots in args.robots:
        pair = {}
        for reserved in [mode == "reserved" for mode in args.modes]:
            started = time.perf_counter()
            with open(args.events or os.devnull, "a", buffering=1) as out:
                row = one_run(args.building, robots, args.errands, args.seed, reserved, args.limit,
                              (lambda event: out.write(json.dumps({"robots": robots, "reserved": reserved, **event},
                                                                  default=str) + "\n")) if args.events else None)
            row["wall_s"] = round(time.perf_counter() - started, 1)
            pair[reserved] = row
            rows.append(row)
            print(json.dumps(row), flush=True)
        if len(pair) < 2:
            continue
        ratio = pair[True]["makespan"] / pair[False]["makespan"] if pair[False]["makespan"] else None
        rows.append({"robots": robots, "reserved_vs_alone": None if ratio is None else round(ratio, 3)})
        print(json.dumps(rows[-1]), flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
