"""The fleet's figures. So far: `assign_ms`, the time from a task submitted to its assignment with
10 robots, as a user's fleet does it: a real Mosquitto on a free loopback port, `bwi fleet serve`
and ten `bwi fleet robot` processes on the default building, each bidding its planner's cost
(cost-optimal plans from where it is) for every task called for. Tasks (deliveries to the
building's people, in turn) are submitted one at a time over MQTT as `bwi fleet submit` sends them,
each once the last is assigned; the clock runs from the submit's publish to the board showing the
task assigned. The robots run the missions they win meanwhile, so later bids come from busy robots
(the cost to finish first), as in a real fleet.

Still to come with `bwi fleet sim` (robots on one simulated clock): makespan_1, makespan_3 and
auction_vs_random.

    python bench/fleet.py [--tasks N] [--robots R] [--json FILE]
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

from app.fleet import contract  # noqa: E402
from app.fleet.broker import start_broker  # noqa: E402
from app.fleet.launch import start  # noqa: E402
from app.fleet.link import Link  # noqa: E402

PEOPLE = ("alice", "bob", "carol", "eve")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", type=int, default=20)
    parser.add_argument("--robots", type=int, default=10)
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    names = [f"r{i}" for i in range(1, args.robots + 1)]
    with tempfile.TemporaryDirectory() as folder:
        broker = start_broker(Path(folder) / "fleet", names)
        credentials = str(broker.folder / "credentials.json")
        users = broker.credentials()["users"]
        coordinator = start("serve", "--credentials", credentials)
        robots = [start("robot", "--name", name, "--credentials", credentials) for name in names]
        board = Link(broker.address, "submit", users["submit"], [contract.topic("tasks")], client_id="bench").connect()
        online = Link(broker.address, "coordinator", users["coordinator"], [f"{contract.PREFIX}/+/connection"],
                      client_id="bench-online").connect()
        seen: set[str] = set()
        while len(seen) < len(names):  # every robot has said it is online (retained)
            message = online.take(60)
            if message is None:
                raise RuntimeError(f"robots online: {sorted(seen)} of {names}")
            if message.body["state"] == "online":
                seen.add(message.robot)
        online.close()
        latencies = []
        try:
            for i in range(args.tasks):
                task = f"b{i + 1}"
                payload = contract.write("submit", mission="delivery", task=task,
                                         params={"person": PEOPLE[i % len(PEOPLE)], "item": "coffee"})
                sent = time.perf_counter()
                board.publish(contract.topic("submit"), payload)
                while True:
                    message = board.take(60)
                    if message is None:
                        raise RuntimeError(f"task {task} was not assigned within 60 s")
                    mine = [t for t in message.body["tasks"] if t["task"] == task]
                    if mine and mine[0]["status"] in ("assigned", "running", "done"):
                        latencies.append((time.perf_counter() - sent) * 1000)
                        break
        finally:
            board.close()
            for started in [*robots, coordinator]:
                started.stop()
            broker.stop()
    deciles = statistics.quantiles(latencies, n=10, method="inclusive")
    figures = {"assign_ms": round(statistics.median(latencies), 1), "assign_ms_p10": round(deciles[0], 1),
               "assign_ms_p90": round(deciles[-1], 1), "robots": args.robots, "tasks": args.tasks}
    print(f"submit -> assigned with {args.robots} robots bidding, {args.tasks} deliveries one after another")
    print(f"{'':10} {'median':>8} {'p10':>8} {'p90':>8} {'min':>8} {'max':>8}")
    print(f"{'ms':10} {figures['assign_ms']:>8} {figures['assign_ms_p10']:>8} {figures['assign_ms_p90']:>8} "
          f"{min(latencies):>8.1f} {max(latencies):>8.1f}")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
