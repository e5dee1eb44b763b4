"""The fleet's figures, as a user's fleet makes them: a real Mosquitto on a free loopback port,
`bwi fleet serve` and `bwi fleet robot` processes on the default building, each robot bidding its
planner's cost (cost-optimal plans from where it is; a busy robot adds the cost to finish what it
has) for every task called for. Tasks are deliveries to the building's people in turn, submitted
over MQTT as `bwi fleet submit` sends them, each once the last is assigned; the robots run the
missions they win meanwhile, so later bids come from busy robots, as in a real fleet.

- `assign_ms`: submit -> the board showing the task assigned, with 10 robots (median, p10, p90).
- `makespan_1`, `makespan_3`: simulated seconds until 12 deliveries are done with 1 and 3 robots.
  Each robot runs its missions back to back on its own simulated clock (each its own world, as
  `bwi fleet robot` does today), so a robot's busy time is the sum of its missions' simulated
  times (from their done reports) and the makespan is the longest of these.
- `auction_vs_random`: the makespan with 3 robots when the coordinator gives each task to any robot
  that can do it (`--allocation random`, 5 seeds, median) over the auction's.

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


class Fleet:
    """A broker, a coordinator and robots, all real processes, for one measurement."""

    def __init__(self, folder: Path, robots: int, allocation: str = "auction", seed: int = 0):
        self.names = [f"r{i}" for i in range(1, robots + 1)]
        self.broker = start_broker(folder / "fleet", self.names)
        credentials = str(self.broker.folder / "credentials.json")
        users = self.broker.credentials()["users"]
        self.processes = [start("serve", "--credentials", credentials, "--allocation", allocation, "--seed", str(seed))]
        self.processes += [start("robot", "--name", name, "--credentials", credentials) for name in self.names]
        self.board = Link(self.broker.address, "submit", users["submit"], [contract.topic("tasks")]).connect()
        self.watch = Link(self.broker.address, "watch", users["watch"],  # one connection a user: not the coordinator
                          [f"{contract.PREFIX}/+/connection", f"{contract.PREFIX}/+/report"]).connect()
        self.reports: list[dict] = []
        seen: set[str] = set()
        while len(seen) < len(self.names):  # every robot has said it is online (retained)
            message = self.watch.take(60)
            if message is None:
                raise RuntimeError(f"robots online: {sorted(seen)} of {self.names}")
            if message.kind == "connection" and message.body["state"] == "online":
                seen.add(message.robot)

    def submit(self, task: str, person: str) -> float:
        """Give the fleet a delivery; milliseconds until the board shows it assigned."""
        payload = contract.write("submit", mission="delivery", task=task, params={"person": person, "item": "coffee"})
        sent = time.perf_counter()
        self.board.publish(contract.topic("submit"), payload)
        while True:
            message = self.board.take(60)
            if message is None:
                raise RuntimeError(f"task {task} was not assigned within 60 s")
            mine = [t for t in message.body["tasks"] if t["task"] == task]
            if mine and mine[0]["status"] in ("assigned", "running", "done"):
                return (time.perf_counter() - sent) * 1000

    def finished(self, tasks: set[str], timeout: float = 600) -> list[dict]:
        """The done or failed reports of `tasks`, once all have come."""
        ended = {r["task"]: r for r in self.reports if r["status"] != "running"}
        deadline = time.monotonic() + timeout
        while not tasks <= set(ended):
            message = self.watch.take(max(0.1, deadline - time.monotonic()))
            if message is None:
                raise RuntimeError(f"tasks not ended within {timeout:.0f} s: {sorted(tasks - set(ended))}")
            if message.kind == "report" and message.body["status"] != "running":
                ended[message.body["task"]] = message.body
        return [ended[t] for t in sorted(tasks)]

    def close(self) -> None:
        self.board.close()
        self.watch.close()
        for started in self.processes:
            started.stop()
        self.broker.stop()


def makespan(robots: int, tasks: int, allocation: str = "auction", seed: int = 0) -> tuple[float, dict[str, float]]:
    """(makespan in simulated seconds, each robot's busy simulated seconds) of `tasks` deliveries."""
    with tempfile.TemporaryDirectory() as folder:
        fleet = Fleet(Path(folder), robots, allocation, seed)
        try:
            names = {f"m{i + 1}" for i in range(tasks)}
            for i in range(tasks):
                fleet.submit(f"m{i + 1}", PEOPLE[i % len(PEOPLE)])
            reports = fleet.finished(names)
        finally:
            fleet.close()
    failed = [r for r in reports if r["status"] != "done"]
    if failed:
        raise RuntimeError(f"deliveries failed: {failed}")
    busy = {name: 0.0 for name in fleet.names}
    for report in reports:
        busy[report["robot"]] += report["summary"]["time"]
    return max(busy.values()), busy


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", type=int, default=20, help="deliveries for assign_ms (default 20)")
    parser.add_argument("--robots", type=int, default=10, help="robots for assign_ms (default 10)")
    parser.add_argument("--makespan-tasks", type=int, default=12, help="deliveries for the makespans (default 12)")
    parser.add_argument("--random-seeds", type=int, default=5, help="random allocations to take the median of")
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        fleet = Fleet(Path(folder), args.robots)
        try:
            latencies = [fleet.submit(f"b{i + 1}", PEOPLE[i % len(PEOPLE)]) for i in range(args.tasks)]
        finally:
            fleet.close()
    deciles = statistics.quantiles(latencies, n=10, method="inclusive")
    figures: dict[str, object] = {"assign_ms": round(statistics.median(latencies), 1),
                                  "assign_ms_p10": round(deciles[0], 1), "assign_ms_p90": round(deciles[-1], 1),
                                  "robots": args.robots, "tasks": args.tasks}
    one, _ = makespan(1, args.makespan_tasks)
    three, busy = makespan(3, args.makespan_tasks)
    randoms = [makespan(3, args.makespan_tasks, "random", seed)[0] for seed in range(args.random_seeds)]
    figures.update(makespan_1=round(one, 1), makespan_3=round(three, 1), makespan_3_busy=busy,
                   makespan_3_random=[round(r, 1) for r in randoms],
                   auction_vs_random=round(statistics.median(randoms) / three, 3))
    print(f"submit -> assigned with {args.robots} robots bidding, {args.tasks} deliveries one after another")
    print(f"{'':10} {'median':>8} {'p10':>8} {'p90':>8} {'min':>8} {'max':>8}")
    print(f"{'ms':10} {figures['assign_ms']:>8} {figures['assign_ms_p10']:>8} {figures['assign_ms_p90']:>8} "
          f"{min(latencies):>8.1f} {max(latencies):>8.1f}")
    print(f"\n{args.makespan_tasks} deliveries, simulated seconds until the last is done")
    print(f"{'1 robot, auction':28} {one:>8.1f}")
    print(f"{'3 robots, auction':28} {three:>8.1f}   busy: " + ", ".join(f"{k} {v:.0f}" for k, v in busy.items()))
    print(f"{'3 robots, random (median)':28} {statistics.median(randoms):>8.1f}   "
          f"({min(randoms):.1f}-{max(randoms):.1f} over {len(randoms)} seeds)")
    print(f"auction_vs_random {figures['auction_vs_random']:.3f} (goal >= 1.2); makespan_1 / makespan_3 "
          f"{one / three:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
