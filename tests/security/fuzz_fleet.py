"""The fleet as a fuzzing surface (tests/security/fuzzing.py): the real Mosquitto set up as `bwi fleet
up` sets it up, the real coordinator and robot r1 (an Agent on its own catalogue) on threads, and an
attacker holding the `submit` password and robot r2's (r2 runs nothing: its credentials are the
attacker's). What the attacker sends goes out on r2's connection when the topic is under bwi/v1/r2/,
else on submit's; the broker's ACL decides what gets through.

`tally` waits without sleeping: every publish acknowledged by the broker, then (the attacker's r2
says it is offline, so that no auction waits for it) a sentinel task on the same submit connection,
which comes after everything the attacker sent; the tally is taken when r1 has reported the sentinel
done. What it counts:

- tried: messages sent;
- crashes: the coordinator's or the robot's loop raised, either's connection dropped (its link
  connected more than once), or the sentinel task never came back done;
- dropped: refused with a reason: by the broker (its PUBACK reason code, e.g. Not authorized), by the
  contract (logged by the link that refused it), or by the coordinator (logged: not taken, why);
- unexplained (besides the Tally): messages the broker let through that never reached the
  coordinator, and refusals no log record explains: the test wants 0;
- ticks_lost: the sentinel is `hold` (a wait of HOLD seconds, from the robot's own --missions
  folder), whose ticks do not depend on where the robot is; run alone it takes `reference` ticks.
  A robot bidding or taking in orders between its ticks must not change its mission: each sentinel
  done in fewer ticks than that (or not done) loses the difference.
"""

from __future__ import annotations

import itertools
import json
import logging
import shutil
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from hypothesis import strategies as st

from app.cli.sim import robot_at
from app.fleet import contract as c
from app.fleet.agent import Agent
from app.fleet.board import Board
from app.fleet.broker import COORDINATOR
from app.fleet.catalogue import Catalogue
from app.fleet.coordinator import Coordinator
from app.fleet.link import Link
from app.fleet.serve import LISTENS, coordinate
from app.run.mission import load_mission
from app.run.runner import Runner
from tests.security.fleet_net import WAIT, raw, spied_broker, spy
from tests.security.fuzzing import Records, Tally
from world.loader import load_building

HOLD = 1.0  # seconds of mission time the sentinel waits
HOLD_MISSION = """mission: hold
doc: Wait a while where the robot is (the fuzzing's sentinel).
building: default
tree: trees/hold.yaml
params: {seconds: 1.0}
limits: {seconds: 20}
"""
HOLD_TREE = """tree: hold
doc: Wait.
params:
  seconds: {type: float, default: 1.0, doc: how long}
root:
  wait: {seconds: "${seconds}"}
"""
ATTACKER_TOPICS = (f"{c.PREFIX}/fleet/submit", *(f"{c.PREFIX}/r2/{kind}" for kind in c.ROBOT_KINDS))
MISSIONS = ["hold", "nosuch", "delivery", "../../etc/passwd", "/etc/passwd", "missions/hold.yaml", "hold.yaml", "",
            "a" * 65, "hold\u0000", "évil", "HOLD", "hold-", "-"]


def _numbers() -> st.SearchStrategy[Any]:
    return st.one_of(st.floats(), st.integers(min_value=-10**40, max_value=10**40), st.just(1e308), st.just(-0.0))


def _json(value: Any) -> bytes:
    return json.dumps(value).encode()  # NaN and Infinity come out as the non-JSON words: hostile too


class FleetSurface:
    name = "fleet"

    def __init__(self, folder: Path | None = None):
        self._own = folder is None
        self.folder = Path(tempfile.mkdtemp(prefix="bwi-fuzz-fleet-")) if folder is None else folder
        self.sent: list[tuple[Any, int, str]] = []  # (attacker, message id, topic)
        self.tally_so_far = Tally(self.name)
        self.unexplained = 0
        self._sentinels = itertools.count(1)
        self._counted = 0  # messages of self.sent already tallied

    # -- the fleet -----------------------------------------------------------------------------

    def __enter__(self) -> "FleetSurface":
        missions = self.folder / "missions"
        (missions / "trees").mkdir(parents=True, exist_ok=True)
        (missions / "hold.yaml").write_text(HOLD_MISSION)
        (missions / "trees" / "hold.yaml").write_text(HOLD_TREE)
        self.reference = self._ticks_alone(missions / "hold.yaml")
        self.records = Records(logging.INFO)
        fleet_log = logging.getLogger("bwi.fleet")
        self._level = fleet_log.level
        fleet_log.addHandler(self.records)
        fleet_log.setLevel(logging.INFO)  # the coordinator says at INFO why it drops a bid
        self.broker, users = spied_broker(self.folder / "broker", ["r1", "r2"])
        self.spy = spy(self.broker, users)
        self.stop = threading.Event()
        self.errors: list[str] = []
        self.coordinator_link = Link(self.broker.address, COORDINATOR, users[COORDINATOR], LISTENS).connect()
        self.robot_link = Link(self.broker.address, "r1", users["r1"], [c.topic("task", "r1")],
                               Agent.will("r1")).connect()
        start = robot_at("r1", load_building("default"), 1)[1]
        self.agent = Agent("r1", self.robot_link, start, catalogue=Catalogue.read("r1", missions))
        self.threads = [self._run("coordinator", self._coordinate),
                        self._run("r1", self.agent.run, self.stop)]
        self.submit = raw(self.broker, "submit", users["submit"])
        self.r2 = raw(self.broker, "r2", users["r2"])
        assert self.spy.wait(lambda: self._seen("bwi/v1/r1/connection", b"online")
                             and self._seen(c.topic("tasks"))), "the fleet never came up"
        # what the coordinator had received from the attackers, refused, and what was logged, at the last tally
        self._marks = (0, len(self.coordinator_link.refused), len(self.records.records))
        return self

    def _sentinel_done(self, sentinel: str) -> bool:
        """Whether r1 reports the sentinel done. Tasks the attacker submitted that r1 can do (a delivery
        with its default params, say) come before it and are work, not harm: it is waited for as long as
        r1 keeps reporting (a task running, done or failed) within each WAIT * 2."""
        def reports() -> list[bytes]:
            return [m.payload for m in self.spy.messages if m.topic == c.topic("report", "r1")]

        while True:
            seen = len(reports())
            if self.spy.wait(lambda: any(f'"{sentinel}"'.encode() in p and b'"done"' in p for p in reports())
                             or len(reports()) > seen, WAIT * 2):
                if any(f'"{sentinel}"'.encode() in p and b'"done"' in p for p in reports()):
                    return True
                continue  # r1 is at work on what came first
            return False

    def _coordinate(self) -> None:
        board = Board(self.folder / "board.sqlite")  # SQLite: on the thread that uses it
        try:
            coordinate(self.coordinator_link, Coordinator(board, time.time), self.stop)
        finally:
            board.close()

    def _ticks_alone(self, mission: Path) -> int:
        runner = Runner(load_mission(mission, {"seconds": HOLD}), trace=False)
        while not runner.lifecycle.finished:
            runner.tick()
        runner.backend.close()
        return runner.ticks

    def _run(self, name: str, target, *args) -> threading.Thread:
        def guarded() -> None:
            try:
                target(*args)
            except BaseException as exc:  # noqa: BLE001 - a loop that raised is a crash, whatever it was
                self.errors.append(f"{name}: {type(exc).__name__}: {exc}")

        thread = threading.Thread(target=guarded, daemon=True, name=f"fuzz-{name}")
        thread.start()
        return thread

    def __exit__(self, *exc: object) -> None:
        self.stop.set()
        for thread in self.threads:
            thread.join(WAIT)
        self.agent.leave("the fuzzing is over")
        self.coordinator_link.close(linger=1.0)
        for client in (self.submit, self.r2, self.spy):
            client.close()
        self.broker.stop()
        logging.getLogger("bwi.fleet").removeHandler(self.records)
        logging.getLogger("bwi.fleet").setLevel(self._level)
        if self._own:
            shutil.rmtree(self.folder, ignore_errors=True)

    def _seen(self, topic: str, contains: bytes = b"") -> bool:
        return any(m.topic == topic and contains in m.payload for m in self.spy.messages)

    # -- what an attacker sends ---------------------------------------------------------------

    def messages(self) -> st.SearchStrategy[tuple[str, bytes]]:
        task_ids = st.one_of(st.sampled_from(["f1", "f2", "f3", "t1"]), st.text(max_size=70))
        params = st.dictionaries(st.sampled_from(["seconds", "seconds", "person", "item", "x", "__class__", "a" * 100]),
                                 st.one_of(st.floats(allow_nan=False), st.integers(-10**40, 10**40), _numbers(),
                                           st.text(max_size=30), st.booleans(), st.none(),
                                           st.lists(st.integers(), max_size=3)), max_size=3)
        submits = st.fixed_dictionaries({"v": st.just(1), "mission": st.sampled_from(MISSIONS)},
                                        optional={"task": task_ids, "params": params}).map(_json)
        names = st.sampled_from(["r2", "r2", "r2", "r1", "R2", "coordinator", "", "r2" * 20])
        n = st.one_of(st.floats(allow_nan=False, allow_infinity=False), st.integers(-10**40, 10**40))  # JSON's
        robot_says = {  # kind -> its payloads, well-formed or nearly
            "connection": st.fixed_dictionaries({"v": st.just(1), "robot": names,
                                                 "state": st.sampled_from(["online", "offline", "x"])}),
            "bid": st.fixed_dictionaries({"v": st.just(1), "robot": names, "task": task_ids,
                                          "cost": st.one_of(n, st.none())}, optional={"reason": st.text(max_size=20)}),
            "report": st.fixed_dictionaries({"v": st.just(1), "robot": names, "task": task_ids,
                                             "status": st.sampled_from(["running", "done", "failed", "won"])}),
            "state": st.fixed_dictionaries({"v": st.just(1), "robot": names, "time": n, "busy": st.booleans(),
                                            "pose": st.fixed_dictionaries({"x": n, "y": n, "theta": n,
                                                                           "floor": st.text(max_size=3)})},
                                           optional={"battery": n, "task": task_ids, "node": st.text(max_size=9)}),
            "task": st.fixed_dictionaries({"v": st.just(1), "order": st.sampled_from(["call", "assign", "abort"]),
                                           "task": task_ids, "mission": st.sampled_from(MISSIONS)}),
        }
        well_formed = st.one_of(st.tuples(st.just(c.topic("submit")), submits),
                                *(st.tuples(st.just(c.topic(kind, "r2")), says.map(_json))
                                  for kind, says in robot_says.items()))
        json_values = st.recursive(st.none() | st.booleans() | _numbers() | st.text(max_size=10),
                                   lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5),
                                                                                               inner, max_size=3),
                                   max_leaves=10).map(_json)
        hostile = st.one_of(st.binary(max_size=300), st.integers(1, 60_000).map(lambda n: b"[" * n),
                            st.integers(1, 3000).map(lambda n: b'{"v":1,"mission":' * n),
                            st.just(b'{"v": 1, "mission": "hold", "params": {"seconds": NaN}}'),
                            st.just(b'{"v": 1e400, "mission": "hold"}'), st.just(b"\xff\xfe{}"),
                            st.integers(60_000, 70_000).map(lambda n: b'"' + b"a" * n + b'"'))
        topics = st.one_of(st.sampled_from(ATTACKER_TOPICS),
                           st.sampled_from([f"{c.PREFIX}/r1/state", f"{c.PREFIX}/r1/task", f"{c.PREFIX}/fleet/tasks",
                                            f"{c.PREFIX}/R2/state", f"{c.PREFIX}/fleet/other", "other/x", "$SYS/x",
                                            f"{c.PREFIX}/r2/state/x"]))
        anything = st.one_of(submits, *(says.map(_json) for says in robot_says.values()), json_values, hostile)
        return st.one_of(well_formed, st.tuples(topics, anything))

    def send(self, message: tuple[str, bytes]) -> None:
        topic, payload = message
        attacker = self.r2 if topic.startswith(f"{c.PREFIX}/r2/") else self.submit
        self.sent.append((attacker, attacker.publish(topic, payload), topic))

    # -- what became of it -------------------------------------------------------------------

    def tally(self) -> Tally:
        tally, new = self.tally_so_far, self.sent[self._counted:]
        self._counted = len(self.sent)
        denied = 0
        for attacker in (self.submit, self.r2):
            mids = [mid for who, mid, _ in new if who is attacker]
            denied += sum(reason != "Success" for reason in attacker.acked(mids).values())
        before, refused_before, records_before = self._marks
        offline = c.write("connection", robot="r2", state="offline")
        self.r2.acked([self.r2.publish(c.topic("connection", "r2"), offline)])
        sentinel = f"sentinel-{next(self._sentinels)}"
        self.submit.acked([self.submit.publish(c.topic("submit"), c.write("submit", mission="hold", task=sentinel,
                                                                          params={"seconds": HOLD}))])
        done = self._sentinel_done(sentinel)
        # less the r2 offline and the sentinel
        reached = sum(self.coordinator_link.received[t] for t in ATTACKER_TOPICS) - before - 2
        refused = self.coordinator_link.refused[refused_before:]
        records = self.records.records[records_before:]
        self._marks = (before + reached + 2, len(self.coordinator_link.refused), len(self.records.records))
        taken_back = [r for r in records if r.levelno >= logging.INFO and r.name == "bwi.fleet"
                      and r.getMessage().startswith(("not taken", "bid of", "r2 reported"))]
        tally.tried += len(new)
        tally.dropped += denied + len(refused) + len(taken_back)
        logged = [r for r in records if r.getMessage().startswith("refused a message: ")]
        # every message the broker let through is on a topic the coordinator reads: each must have reached it
        self.unexplained += abs(reached - (len(new) - denied)) + abs(len(refused) - len(logged))
        self.unexplained += sum(not why for _, why in refused)
        tally.crashes = len(self.errors) + (self.coordinator_link.connections - 1) + (self.robot_link.connections - 1)
        reports = [json.loads(m.payload) for m in self.spy.messages if m.topic == c.topic("report", "r1")]
        ticks = [r.get("summary", {}).get("ticks", 0) for r in reports
                 if r["task"] == sentinel and r["status"] == "done"]
        if not done:
            tally.crashes += 1
        tally.ticks_lost += max(0, self.reference - (ticks[-1] if ticks else 0))
        tally.unexplained = self.unexplained
        return tally
