"""What the coordinator decides, apart from how messages travel: it is given each message that passed
the contract (`heard`) and the time (`tick`), and answers with the messages to send. The loop
that moves them over MQTT (`bwi fleet serve`) stays thin, and this can be tested message by message.

- A task submitted goes on the board (queued). Tasks are auctioned one at a time, oldest first
  (sequential single-item auctions): every robot online is asked to bid, so that a robot's bid
  counts the tasks it has just won (several auctions at once would let one robot win them all).
- The auction closes when every robot asked has bid, or BID_WINDOW seconds after the call once
  someone has (RECALL seconds when nobody has: a busy machine's robots are slow, not unable); the
  lowest bid of a robot still online wins (app.fleet.auction) and is assigned the task. When no
  robot can do it, it stays queued and is called for again when a robot comes online, or after
  RECALL seconds, after any task not yet called for: a pile of tasks nobody can take (a flood from a
  submitter) never keeps a new one waiting.
- A robot reports its task running, done or failed; only the robot that has the task is heard.
- A robot that goes offline (its last will) puts its unfinished tasks back on the queue, to be
  called for again: another robot does them. A task done is never done again.
- A `guide` task with a destination (`to`) is a visitor asking the way: with a building to guide in,
  it is not auctioned but planned (app.fleet.guiding): robots are assigned to stand at the decision
  points of the visitor's way, and re-planned from what they say they saw of the visitor.
- Robots reserve shared resources (elevators, doors to ask, ways one robot wide) for time windows:
  the schedule (app.fleet.schedule) answers them, settles head-on meetings, and lets a robot
  offline keep its reservations only for a while (app.fleet.reservations.LOST_AFTER).
The board is journalled (app.fleet.board), so a coordinator started again goes on from it; the
retained board message shows what fits of it, the open tasks first.
"""

from __future__ import annotations

import json
import logging
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field

from app.fleet import contract
from app.fleet.auction import Bid, winner
from app.fleet.board import Board, BoardError
from app.fleet.contract import Message
from app.fleet.guiding import Guiding, asks_the_way
from app.fleet.schedule import Schedule
from world.building import Building

log = logging.getLogger("bwi.fleet")
BID_WINDOW = 2.0  # seconds a call for bids stays open for robots that have not answered
RECALL = 10.0  # seconds before a task nobody could take is called for again
REASON_LIMIT = 1024  # characters of the reasons a task stays queued, on the board
BOARD_SHOWN = 500  # tasks on the board message at most (the contract takes 1000)
FINAL = ("done", "failed")


@dataclass(frozen=True)
class Out:
    """A message to send."""

    topic: str
    payload: bytes
    retain: bool = False


@dataclass
class Call:
    """An auction under way: when it was called, whom it asked, what they bid."""

    task: str
    at: float
    asked: set[str]
    bids: dict[str, Bid] = field(default_factory=dict)


Choose = Callable[[list[Bid], set[str]], "Bid | None"]


class Coordinator:
    def __init__(self, board: Board, now: Callable[[], float], choose: Choose = winner,
                 building: Building | None = None):
        """`choose` picks the robot from the bids: the auction's `winner`, or a baseline to compare it with.
        `building`: where visitors are guided (without it, a visitor's `guide` request is refused)."""
        self.board, self.now, self.choose = board, now, choose
        self.online: set[str] = set()
        self.states: dict[str, dict] = {}  # robot -> its last state
        self.calls: dict[str, Call] = {}
        self._called_at: dict[str, float] = {}  # queued task -> when it was last called for
        self.schedule = Schedule(board, now, Out, self._priority)
        self.guiding = Guiding(building, board, now, Out, self.states, self.online) if building is not None else None
        for task in board.tasks():  # a journal from before tasks named catalogue missions: no file is sent on
            if not re.match(contract.MISSION_NAME, task.mission) and task.status not in FINAL:
                board.move(task.task, "failed", now(), reason="it names a file, not a mission of the catalogue")

    # -- messages in -----------------------------------------------------------------------------

    def heard(self, message: Message) -> list[Out]:
        handler = {"submit": self._submitted, "connection": self._connection, "state": self._state,
                   "bid": self._bid, "report": self._report, "reserve": self.schedule.heard,
                   "visitor": self.guiding.heard if self.guiding is not None else None}.get(message.kind)
        if handler is None:
            return []
        try:
            return handler(message)
        except BoardError as exc:
            log.error("not taken from %s: %s", message.robot or "a submitter", exc)
            return []

    def _submitted(self, message: Message) -> list[Out]:
        body = message.body
        task = self.board.submit(body["mission"], body.get("params", {}), self.now(), body.get("task"))
        guided = []
        if asks_the_way(task.mission, task.params):  # planned, not auctioned
            if self.guiding is None:
                self.board.move(task.task, "failed", self.now(), reason="this coordinator guides no visitors "
                                "(it was started without a building)")
            else:
                guided = self.guiding.submitted(task)
        return [self.board_message(), *guided, *self._call_next()]

    def _connection(self, message: Message) -> list[Out]:
        robot = message.robot
        assert robot is not None
        if message.body["state"] == "online":
            return self._came_online(robot)
        self.online.discard(robot)
        self.schedule.offline(robot)
        back = self.board.orphaned(robot, self.now(), f"{robot} went offline")
        for call in self.calls.values():
            call.asked.discard(robot)
        outs = [self.board_message()] if back else []
        return outs + self._close_auctions() + self._call_next()

    def _state(self, message: Message) -> list[Out]:
        assert message.robot is not None
        self.states[message.robot] = message.body
        if message.robot not in self.online:  # a state is as good as a hello (after a restart of ours)
            return self._came_online(message.robot)
        return []

    def _came_online(self, robot: str) -> list[Out]:
        """Count `robot` in, and call for a queued task it might take."""
        self.online.add(robot)
        self.schedule.online(robot)
        return self._call_next()

    def _bid(self, message: Message) -> list[Out]:
        body = message.body
        call = self.calls.get(body["task"])
        if call is None or message.robot not in call.asked:  # late, or unasked for: the auction is over
            log.info("bid of %s for task %s not taken: %s", message.robot, body["task"],
                     "no auction for it is open" if call is None else "it was not asked")
            return []
        call.bids[message.robot] = Bid(message.robot, body["cost"], body.get("reason", ""), body.get("ahead"))
        return self._close_auctions()

    def _report(self, message: Message) -> list[Out]:
        body, robot = message.body, message.robot
        task = self.board.get(body["task"])
        if task.robot != robot:
            log.error("%s reported task %s, which is %s's", robot, task.task, task.robot)
            return []
        if task.status == body["status"]:
            return []  # said again
        self.board.move(task.task, body["status"], self.now(), robot=robot, reason=body.get("reason", ""))
        return [self.board_message()]

    # -- time ------------------------------------------------------------------------------------

    def tick(self) -> list[Out]:
        """Close the auctions whose window has passed; call again for tasks nobody could take; expire
        reservations that are over or whose robot is lost."""
        return self._close_auctions() + self._call_next() + self.schedule.tick()

    def _priority(self, task: str | None) -> int:
        """A task's priority: its `priority` parameter (0 when it has none, or is no task of the board)."""
        found = [t for t in self.board.tasks() if t.task == task] if task else []
        value = found[0].params.get("priority", 0) if found else 0
        return int(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else 0

    # -- auctions --------------------------------------------------------------------------------

    def _call_next(self) -> list[Out]:
        """Call for a queued task (none that nobody could take less than RECALL ago): one never called
        for first, oldest first; else the one whose last call is longest ago. Tasks nobody can take are
        called for again in turn, after every new task: however many pile up, a new one is not starved."""
        now = self.now()
        due = [task for task in self.board.tasks("queued") if now - self._called_at.get(task.task, -RECALL) >= RECALL]
        if not due:
            return []
        return self._call(min(due, key=lambda task: self._called_at.get(task.task, -math.inf)).task)

    def _call(self, task: str) -> list[Out]:
        # One auction at a time: a robot's bid for this task counts the tasks it has just won.
        if self.calls or not self.online:
            return []
        queued = self.board.get(task)
        call = Call(task, self.now(), set(self.online))
        self.calls[task] = call
        self._called_at[task] = call.at
        order = contract.write("task", order="call", task=task, mission=queued.mission, params=queued.params)
        return [Out(contract.topic("task", robot), order) for robot in sorted(call.asked)]

    def _close_auctions(self) -> list[Out]:
        outs: list[Out] = []
        now, closed = self.now(), False
        for task, call in list(self.calls.items()):
            waited = now - call.at
            if call.asked - set(call.bids) and (waited < BID_WINDOW or not call.bids and waited < RECALL):
                continue  # still waiting for someone (for the first bid, longer: slow is not unable)
            del self.calls[task]
            closed = True
            best = self.choose(list(call.bids.values()), self.online)
            if best is None:
                why = _nobody(call)
                log.warning("no robot online can do task %s now (%s): it stays queued", task, why)
                if self.board.explain(task, why, now):
                    outs.append(self.board_message())
                continue
            assigned = self.board.move(task, "assigned", now, robot=best.robot, reason=f"bid {best.cost:g}")
            outs.append(Out(contract.topic("task", best.robot),
                            contract.write("task", order="assign", task=task, mission=assigned.mission,
                                           params=assigned.params)))
            outs.append(self.board_message())
        return outs + (self._call_next() if closed else [])  # the next auction, as soon as one is over

    def board_message(self) -> Out:
        """The retained board: the open tasks, then the latest finished, as many as the contract takes
        (BOARD_SHOWN, MAX_PAYLOAD): a flood of tasks never makes a board nobody would read (the journal
        keeps them all)."""
        tasks = self.board.tasks()
        order = {t.task: i for i, t in enumerate(tasks)}
        tasks = [t for t in tasks if re.match(contract.MISSION_NAME, t.mission)]  # not an old journal's files
        first = [t for t in tasks if t.status not in FINAL] + [t for t in reversed(tasks) if t.status in FINAL]
        shown, size = [], 0
        for task in first[:BOARD_SHOWN]:
            entry = task.as_dict()
            size += len(json.dumps(entry, separators=(",", ":"))) + 1
            if size > contract.MAX_PAYLOAD - 1024:
                break
            shown.append(entry)
        shown.sort(key=lambda entry: order[entry["task"]])
        return Out(contract.topic("tasks"), contract.write("tasks", tasks=shown), retain=True)


def _nobody(call: Call) -> str:
    """Why no robot took the task called for: each refusal's reason (the board's reason, cut short)."""
    refusals = [f"{bid.robot}: {bid.reason or 'cannot do it'}" for _, bid in sorted(call.bids.items())
                if bid.cost is None]
    why = "; ".join(refusals) if refusals else "no robot online bid for it"
    return why if len(why) <= REASON_LIMIT else why[:REASON_LIMIT - 3] + "..."
