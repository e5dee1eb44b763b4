"""The fleet's figures, as a user's fleet makes them.

In one shared building (bench/fleet_world.py; the default building, 3 robots in one simulated world,
one elevator and the doors shared, the robots giving way from the poses they publish), the same
random deliveries (to the building's people on both floors, Poisson arrivals) for every allocation
and seed: the auction, and as baselines `random` (any robot that can), `round_robin` (in turn) and
`greedy` (the idle robot cheapest to the task by the same bids; none idle: the one that frees
soonest). Per allocation, median and range over the seeds of:
- `makespan`: simulated seconds from the start until the last delivery is done;
- `latency_mean`: mean seconds from a task's arrival until its delivery is done;
- `waiting_s`: robot-seconds busy robots spent blocked next to another robot or giving way;
- `elevator_queue_s`: robot-seconds elevator calls and rides waited for the car or its door
  (app.fleet.waits says how);
- `failed`: deliveries that failed (over all seeds): in a shared building a robot can give up on a
  way others keep blocked; a failed task counts for the makespan and latency when it failed.
`auction_vs_greedy`, `auction_vs_round_robin`, `auction_vs_random`: the median over seeds of each
seed's makespan ratio, baseline over auction. `makespan_3` is the auction's median, `"world": "shared"`.

Separate worlds (as before this benchmark shared one, kept beside): a real Mosquitto, `bwi fleet
serve` and `bwi fleet robot` processes, each robot running its missions back to back in a world of
its own; `makespan_3_separate` (and `makespan_1_separate`) is the longest robot's sum of its
missions' simulated times, for the first seed's deliveries submitted one after another.
`assign_ms`: submit -> the board showing the task assigned, with 10 robots (median, p10, p90).

    python bench/fleet.py [--seeds 3] [--deliveries 8] [--gap 20] [--jobs 2] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.fleet import contract  # noqa: E402
from app.fleet.broker import start_broker  # noqa: E402
from app.fleet.launch import start  # noqa: E402
from app.fleet.link import Link  # noqa: E402
from bench.fleet_world import shared, workload  # noqa: E402
from world.loader import load_building  # noqa: E402

PEOPLE = ("alice", "bob", "carol", "eve")  # assign_ms's deliveries, in turn
ALLOCATIONS = ("auction", "greedy", "round_robin", "random")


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

    def submit(self, task: str, person: str, item: str = "coffee") -> float:
        """Give the fleet a delivery; milliseconds until the board shows it assigned."""
        payload = contract.write("submit", mission="delivery", task=task, params={"person": person, "item": item})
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


def makespan(robots: int, deliveries: list[tuple[str, str]], allocation: str = "auction",
             seed: int = 0) -> tuple[float, dict[str, float]]:
    """In separate worlds: (makespan in simulated seconds, each robot's busy simulated seconds) of the
    (person, item) deliveries, submitted one after another."""
    with tempfile.TemporaryDirectory() as folder:
        fleet = Fleet(Path(folder), robots, allocation, seed)
        try:
            names = {f"m{i + 1}" for i in range(len(deliveries))}
            for i, (person, item) in enumerate(deliveries):
                fleet.submit(f"m{i + 1}", person, item)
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


def _shared_run(job: tuple[str, int, int, float]) -> tuple[str, int, dict]:
    allocation, seed, count, gap = job
    return allocation, seed, shared(3, workload(load_building("default"), count, gap, seed), allocation, seed)


def spread(values: list[float]) -> dict[str, float]:
    return {"median": round(statistics.median(values), 3), "min": round(min(values), 3), "max": round(max(values), 3)}


def shared_figures(seeds: int, count: int, gap: float, jobs: int) -> dict[str, object]:
    """Every allocation on every seed's workload in the shared building, and the figures of them."""
    work = [(allocation, seed, count, gap) for seed in range(seeds) for allocation in ALLOCATIONS]
    if jobs > 1:
        with ProcessPoolExecutor(jobs) as pool:  # each run its own world, broker and clock: independent
            done = list(pool.map(_shared_run, work))
    else:
        done = [_shared_run(job) for job in work]
    return summarise({(allocation, seed): figures for allocation, seed, figures in done}, seeds, count, gap)


def summarise(runs: dict[tuple[str, int], dict], seeds: int, count: int, gap: float) -> dict[str, object]:
    """The figures of the runs of (allocation, seed)."""
    failed = {f"{a}/{s}": r["failed"] for (a, s), r in runs.items() if r["failed"]}
    table = {a: {key: spread([runs[a, s][key] for s in range(seeds)])
                 for key in ("makespan", "latency_mean", "waiting_s", "elevator_queue_s")} for a in ALLOCATIONS}
    for a in ALLOCATIONS:
        table[a]["failed"] = sum(len(runs[a, s]["failed"]) for s in range(seeds))  # of seeds x deliveries
    ratios = {b: spread([runs[b, s]["makespan"] / runs["auction", s]["makespan"] for s in range(seeds)])
              for b in ALLOCATIONS[1:]}
    return {"world": "shared", "robots": 3, "seeds": seeds, "deliveries": count, "mean_gap_s": gap,
            "makespan_3": table["auction"]["makespan"]["median"], "shared": table,
            "auction_vs_greedy": ratios["greedy"]["median"], "auction_vs_round_robin": ratios["round_robin"]["median"],
            "auction_vs_random": ratios["random"]["median"], "ratios": ratios, "failed": failed,
            "runs": {f"{a}/{s}": r for (a, s), r in sorted(runs.items())}}


def print_shared(figures: dict) -> None:
    print(f"\n{figures['deliveries']} deliveries arriving every {figures['mean_gap_s']:g} s on average, 3 robots in "
          f"one building, {figures['seeds']} seeds: median (min-max), simulated seconds")
    print(f"{'allocation':12} {'makespan':>20} {'latency':>20} {'waiting':>18} {'elevator queue':>18} {'failed':>7}")
    for allocation, row in figures["shared"].items():
        cells = [f"{row[k]['median']:.1f} ({row[k]['min']:.0f}-{row[k]['max']:.0f})"
                 for k in ("makespan", "latency_mean", "waiting_s", "elevator_queue_s")]
        print(f"{allocation:12} {cells[0]:>20} {cells[1]:>20} {cells[2]:>18} {cells[3]:>18} {row['failed']:>7}")
    for baseline, r in figures["ratios"].items():
        print(f"auction_vs_{baseline:12} {r['median']:.3f} ({r['min']:.3f}-{r['max']:.3f})" +
              ("  (goal >= 1.1)" if baseline != "random" else ""))
    if figures["failed"]:
        print(f"failed deliveries: {figures['failed']}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", type=int, default=20, help="deliveries for assign_ms (default 20)")
    parser.add_argument("--robots", type=int, default=10, help="robots for assign_ms (default 10)")
    parser.add_argument("--seeds", type=int, default=3, help="workloads (and worlds) in the shared building")
    parser.add_argument("--deliveries", type=int, default=8, help="deliveries of each workload (default 8)")
    parser.add_argument("--gap", type=float, default=20.0, help="mean simulated seconds between arrivals")
    parser.add_argument("--jobs", type=int, default=2, help="shared-building runs at once (default 2)")
    parser.add_argument("--shared-only", action="store_true", help="skip assign_ms and the separate worlds")
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    figures = shared_figures(args.seeds, args.deliveries, args.gap, args.jobs)
    print_shared(figures)
    if not args.shared_only:
        figures.update(separate(args))
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")
    return 0


def separate(args: argparse.Namespace) -> dict[str, object]:
    """assign_ms, and the makespans in separate worlds of the first seed's deliveries."""
    with tempfile.TemporaryDirectory() as folder:
        fleet = Fleet(Path(folder), args.robots)
        try:
            latencies = [fleet.submit(f"b{i + 1}", PEOPLE[i % len(PEOPLE)]) for i in range(args.tasks)]
        finally:
            fleet.close()
    deciles = statistics.quantiles(latencies, n=10, method="inclusive")
    deliveries = [(d.person, d.item) for d in workload(load_building("default"), args.deliveries, args.gap, 0)]
    one, _ = makespan(1, deliveries)
    three, busy = makespan(3, deliveries)
    figures = {"assign_ms": round(statistics.median(latencies), 1), "assign_ms_p10": round(deciles[0], 1),
               "assign_ms_p90": round(deciles[-1], 1), "assign_robots": args.robots, "assign_tasks": args.tasks,
               "makespan_1_separate": round(one, 1), "makespan_3_separate": round(three, 1),
               "makespan_3_separate_busy": busy}
    print(f"\nsubmit -> assigned with {args.robots} robots bidding, {args.tasks} deliveries one after another: "
          f"median {figures['assign_ms']} ms (p10 {figures['assign_ms_p10']}, p90 {figures['assign_ms_p90']})")
    print(f"separate worlds (each robot its own, missions back to back), seed 0's {len(deliveries)} deliveries: "
          f"makespan_1 {one:.1f}, makespan_3 {three:.1f} (busy: " + ", ".join(f"{k} {v:.0f}" for k, v in busy.items())
          + ")")
    return figures


if __name__ == "__main__":
    sys.exit(main())
