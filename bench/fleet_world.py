"""The fleet's deliveries in one shared building (app.fleet.sim): the robots, an in-process
coordinator and a submitter, all over a real Mosquitto (the fleet's contract, checked on receipt),
on the shared world's simulated clock. One elevator and the doors are shared; the robots give way
from the states they publish (app.fleet.peers), never from the simulator's truth.

The workload is drawn from the seed alone, whatever the allocation: TASKS deliveries, each to a
person of the building drawn uniformly (on both floors, in their rooms; dan walks a route) with an
item drawn uniformly, arriving as a Poisson process (exponential gaps of mean GAP simulated
seconds). The same seed gives every allocation the same tasks at the same times, and the same world.

Deterministic for a seed: the world does not tick while an auction is under way (each arrival is
submitted, called for, bid on and assigned, every message heard, before the next tick), each robot
hears every state sent before each tick (FleetSim.hear_states), and a task's end is timed by the
world's own event (the tick its mission ended), not by when its report reached the coordinator.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app.fleet import contract
from app.fleet.auction import chooser
from app.fleet.board import Board
from app.fleet.broker import COORDINATOR, start_broker
from app.fleet.coordinator import Coordinator, Out
from app.fleet.link import Link
from app.fleet.serve import LISTENS
from app.fleet.sim import FleetSim
from app.fleet.waits import Waits
from world.building import Building
from world.loader import load_building

SETTLE_LIMIT = 60.0  # wall seconds for an auction's messages to go round (a deadline, not a wait)
TIME_LIMIT = 7200.0  # simulated seconds before a run is given up (a task lost, a robot stuck)


@dataclass(frozen=True)
class Delivery:
    task: str
    person: str
    item: str
    at: float  # simulated seconds after the start when it is submitted


def workload(building: Building, tasks: int, gap: float, seed: int) -> list[Delivery]:
    rng = np.random.default_rng([seed, 44])
    people, items = sorted(building.people), sorted(building.items)
    arrivals = np.cumsum(rng.exponential(gap, tasks)) - 0.0
    return [Delivery(f"d{i + 1}", people[int(rng.integers(len(people)))], items[int(rng.integers(len(items)))],
                     round(float(at), 1)) for i, at in enumerate(arrivals)]


class SharedRun:
    """One run: `robots` robots, the deliveries, the coordinator choosing by `allocation`."""

    def __init__(self, folder: Path, robots: int, allocation: str, seed: int):
        self.names = [f"r{i}" for i in range(1, robots + 1)]
        self.broker = start_broker(folder / "fleet", self.names)
        users = self.broker.credentials()["users"]
        self.world = FleetSim(load_building("default"), self.names, self.broker.address, users, seed=seed,
                              clock_runs_idle=True, rounds=False)  # its coordinator is in process, on the world's time
        self.waits = Waits(self.world)
        self.board = Board(folder / "board.sqlite")
        self.coordinator = Coordinator(self.board, lambda: self.world.now, chooser(allocation, seed))
        self.link = Link(self.broker.address, COORDINATOR, users[COORDINATOR], LISTENS).connect()
        self.submitter = Link(self.broker.address, "submit", users["submit"], []).connect()
        self.sent: dict[str, int] = {}  # topic -> orders sent on it (a robot's task topic)
        self.ended: dict[str, float] = {}  # task -> when its mission ended (the world's event)
        self.started: dict[str, float] = {}
        self.world.listeners.append(self._event)

    def _event(self, event: dict) -> None:
        if event.get("kind") == "fleet" and event.get("event") in ("started task", "ended task"):
            (self.started if event["event"] == "started task" else self.ended).setdefault(event["task"], self.world.now)

    def send(self, outs: list[Out]) -> None:
        for out in outs:
            self.link.publish(out.topic, out.payload, retain=out.retain)
            self.sent[out.topic] = self.sent.get(out.topic, 0) + 1

    def pump(self, wait: float | None = None) -> bool:
        """The coordinator's messages in and its answers out; whether any came."""
        came = False
        while (message := self.link.take(wait)) is not None:
            self.send(self.coordinator.heard(message))
            came, wait = True, None
        self.send(self.coordinator.tick())
        return came

    def settle(self, submitted: int) -> None:
        """Until the coordinator has every task submitted, no auction is open, and every robot has taken
        in every order sent to it."""
        deadline = time.monotonic() + SETTLE_LIMIT

        def quiet() -> bool:
            agents = self.world.agents
            return (len(self.board.tasks()) == submitted and not self.coordinator.calls
                    and not self.board.tasks("queued") and set(self.coordinator.online) == set(self.names)
                    and all(agents[n].link.received[contract.topic("task", n)] >= self.sent.get(contract.topic(
                        "task", n), 0) and agents[n].link.inbox.empty() for n in self.names))

        while not quiet():
            if time.monotonic() > deadline:
                raise RuntimeError(f"the fleet's messages did not settle within {SETTLE_LIMIT:.0f} s")
            self.pump(wait=0.005)
            self.world.take_messages()

    def run(self, deliveries: list[Delivery]) -> dict:
        for agent in self.world.agents.values():
            agent.come_online()
        self.send([self.coordinator.board_message()])
        self.settle(0)
        waiting = list(deliveries)
        names = {d.task for d in deliveries}
        while not names <= set(self.ended):
            while waiting and waiting[0].at <= self.world.now + 1e-9:
                d = waiting.pop(0)
                self.submitter.publish(contract.topic("submit"), contract.write(
                    "submit", mission="delivery", task=d.task, params={"person": d.person, "item": d.item}))
                self.settle(len(deliveries) - len(waiting))
            self.world.step()
            self.pump()
            if self.world.now > TIME_LIMIT:
                raise RuntimeError(f"not done after {TIME_LIMIT:.0f} simulated s: {sorted(names - set(self.ended))}")
        deadline = time.monotonic() + SETTLE_LIMIT
        while any(t.status not in ("done", "failed") for t in self.board.tasks()):  # the last reports
            if time.monotonic() > deadline:
                raise RuntimeError("the last reports did not come")
            self.pump(wait=0.05)
        failed = [(t.task, t.reason) for t in self.board.tasks() if t.status != "done"]
        at = {d.task: d.at for d in deliveries}
        latency = [self.ended[t] - at[t] for t in sorted(names)]
        robots = {t.task: t.robot for t in self.board.tasks()}
        return {"makespan": round(max(self.ended.values()), 1), "latency_mean": round(statistics.mean(latency), 1),
                "waiting_s": round(sum(self.waits.waiting.values()), 1),
                "elevator_queue_s": round(sum(self.waits.elevator_queue.values()), 1),
                "elevator_calls": self.waits.elevator_calls, "failed": failed,
                "per_robot": {n: sum(1 for r in robots.values() if r == n) for n in self.names}}

    def close(self) -> None:
        self.world.close()
        self.link.close()
        self.submitter.close()
        self.board.close()
        self.broker.stop()


def shared(robots: int, deliveries: list[Delivery], allocation: str, seed: int) -> dict:
    """The figures of one run in the shared building (and its wall seconds)."""
    began = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        run = SharedRun(Path(folder), robots, allocation, seed)
        try:
            figures = run.run(deliveries)
        finally:
            run.close()
    figures["wall_s"] = round(time.perf_counter() - began, 1)
    return figures
