"""A robot's side of the traffic schedule (app.fleet.schedule): it asks for a shared resource before
it gets there, enters only in its window, says it entered, passed, or runs late, and backs off when
the coordinator says it lost a head-on meeting.

The coordinator's answers give windows in seconds from the message; a passage keeps them in the
robot's own time. When the coordinator has not answered a request within ANSWER_LIMIT seconds it
is out of reach: the robot goes by the local give-way rule (app.fleet.traffic.local_give_way) and
says so, once, as a `traffic` event.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from app.fleet import contract
from app.fleet.contract import Message
from app.fleet.traffic import Approach, Resolution, local_give_way

ANSWER_LIMIT = 5.0  # seconds without an answer after which the coordinator counts as out of reach


@dataclass
class Turn:
    """Where a robot stands with one resource: asked, granted, wait (for its window), back_off, or
    expired; its window in the robot's time; who holds the resource before it."""

    status: str
    start: float
    end: float
    asked_at: float
    holder: str | None = None
    reason: str = ""


class Passage:
    def __init__(self, robot: str, publish: Callable[[str, bytes], Any], now: Callable[[], float],
                 emit: Callable[[dict], None] = lambda event: None, answer_limit: float = ANSWER_LIMIT):
        self.robot, self.publish, self.now, self.emit = robot, publish, now, emit
        self.answer_limit = answer_limit
        self.turns: dict[str, Turn] = {}
        self.said_local = False

    def _send(self, op: str, resource: str, **fields: Any) -> None:
        self.publish(contract.topic("reserve", self.robot),
                     contract.write("reserve", robot=self.robot, op=op, resource=resource,
                                    **{k: v for k, v in fields.items() if v is not None}))

    # -- asking ----------------------------------------------------------------------------------

    def ask(self, resource: str, start: float, end: float, priority: int = 0, task: str | None = None) -> None:
        """Ask for `resource` from `start` to `end` seconds from now."""
        now = self.now()
        turn = self.turns.get(resource)
        if turn is not None and turn.status == "wait" and turn.start > now:
            turn.asked_at = now  # asked again (earlier, if free): its turn stands until the answer comes
        else:
            self.turns[resource] = Turn("asked", now + start, now + end, now)
        self._send("ask", resource, start=round(start, 2), end=round(end, 2), priority=priority, task=task)

    def extend(self, resource: str, end: float) -> None:
        """Running late: `resource` until `end` seconds from now."""
        self._send("extend", resource, end=round(end, 2))

    def enter(self, resource: str, via: str, way_back: float = 0.0, blocked: bool = False) -> None:
        """In `resource` (come in from `via`, `way_back` metres from that end), or `blocked` there: then the
        coordinator's answer (back off, or go) is kept even without a turn of its own."""
        if blocked and resource not in self.turns:
            now = self.now()
            self.turns[resource] = Turn("blocked", now, now, now)
        self._send("blocked" if blocked else "enter", resource, via=via, way_back=round(way_back, 2))

    def release(self, resource: str) -> None:
        self.turns.pop(resource, None)
        self._send("release", resource)

    # -- answers ---------------------------------------------------------------------------------

    def heard(self, message: Message) -> bool:
        """Take in a `reservation` answer; whether it was one."""
        if message.kind != "reservation":
            return False
        body, now = message.body, self.now()
        turn = self.turns.get(body["resource"])
        if turn is None:
            return True  # released meanwhile
        turn.status = {"go": "granted", "moved": "wait"}.get(body["answer"], body["answer"])
        if body["answer"] == "moved" and body.get("start", 0.0) <= 0.0:
            turn.status = "granted"
        if "start" in body:
            turn.start, turn.end = now + body["start"], now + body.get("end", body["start"])
        turn.holder, turn.reason = body.get("holder"), body.get("reason", "")
        if turn.status != "expired":
            self.said_local = False  # it answers again
        return True

    def local(self, resource: str) -> bool:
        """Whether the coordinator is out of reach for `resource` (asked, never answered in time); says so once."""
        turn = self.turns.get(resource)
        out = turn is not None and turn.status == "asked" and self.now() - turn.asked_at >= self.answer_limit
        if out and not self.said_local:
            self.said_local = True
            self.emit({"kind": "traffic", "robot": self.robot, "event": "coordinator out of reach",
                       "resource": resource, "rule": "local give-way"})
        return out

    def may_enter(self, resource: str, ahead: float = 0.0) -> bool:
        """Whether the robot may set off into `resource` now, to get there in `ahead` seconds: then within
        its window (granted, or its turn after others; `go` starts it now), or on its own when the
        coordinator is out of reach (local rule)."""
        turn = self.turns.get(resource)
        if turn is None:
            return False
        if turn.status in ("granted", "wait"):
            return turn.start <= self.now() + ahead < turn.end
        return self.local(resource)

    def missed(self, resource: str, ahead: float = 0.0) -> bool:
        """Whether the robot's window for `resource` is over (or gone) before it can get there, `ahead`
        seconds from now: it asks again."""
        turn = self.turns.get(resource)
        return turn is None or turn.status == "expired" or (turn.status in ("granted", "wait")
                                                           and self.now() + ahead >= turn.end)

    def backing_off(self, resource: str) -> bool:
        turn = self.turns.get(resource)
        return turn is not None and turn.status == "back_off"

    def give_way_locally(self, me: Approach, other: Approach) -> Resolution:
        """Without the coordinator, who of `me` and `other` backs off (said as a `traffic` event)."""
        settled = local_give_way(me, other)
        self.emit({"kind": "traffic", "robot": self.robot, "event": "gives way locally" if settled.backs_off ==
                   self.robot else "goes on locally", "resource": me.resource, "reason": settled.reason})
        return settled
