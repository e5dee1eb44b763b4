"""The coordinator on a simulated world's clock (`bwi fleet serve --sim-time`, for `bwi fleet sim`): its
time is the world's, and it answers the world round by round, so that what it decides, and when the
robots hear it, does not depend on the machine's speed.

A round is a step of the world or a few (app.fleet.sim): each robot of the world sends its messages, then its
`clock` (the round's number, the world's time, the robots of the world). The broker keeps one client's
messages in order, so when a robot's clock has come, all its messages of the round have. The
coordinator holds every message until the round is complete (every robot of the world has sent its
clock), then handles them in an order of the world's, not the network's: robot by robot by name (each
one's in the order it sent them), then the others' (submissions) in the order they came; then its tick,
at the round's time; then it says the round is handled (`round`, after all it sent for it: the world
waits for that before its next step). So its windows (BID_WINDOW, RECALL, the reservations' times) are
simulated seconds, and between two rounds no time passes for it.

On a real fleet the coordinator keeps the wall clock (app.fleet.serve) and none of this applies: it is
for simulations only, since with it any robot of the fleet (who may send a clock) holds up its time.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from app.fleet import contract
from app.fleet.contract import Message
from app.fleet.coordinator import Out


@dataclass
class Round:
    """A round complete: its number, the world's time, and what was heard in it, in the order to handle."""

    number: int
    time: float
    messages: list[Message] = field(default_factory=list)


class Rounds:
    def __init__(self) -> None:
        self.time = 0.0  # the coordinator's: the world's, going on from the last world's when a new one starts
        self._base, self._world_time = 0.0, 0.0
        self._held: dict[str | None, list[Message]] = {}  # sender (None: a submitter) -> not yet in a round
        self._closed: dict[str, tuple[int, list[Message]]] = {}  # robot -> the round its clock ended, its messages

    def now(self) -> float:
        return self.time

    def heard(self, message: Message) -> Round | None:
        """Take `message`; the round it completes, if it is the last clock of one."""
        if message.kind != "clock":
            self._held.setdefault(message.robot, []).append(message)
            return None
        robot, body = message.robot, message.body
        assert robot is not None
        kept = self._closed.pop(robot, (0, []))[1]  # a clock again before the round was complete: both rounds'
        self._closed[robot] = (body["round"], kept + self._held.pop(robot, []))
        world = sorted(body["world"])
        if any(self._closed.get(r, (None,))[0] != body["round"] for r in world):
            return None
        messages = [m for r in world for m in self._closed.pop(r)[1]]
        others = sorted((sender for sender in self._held if sender not in world), key=lambda s: (s is None, s or ""))
        messages += [m for sender in others for m in self._held.pop(sender)]
        return Round(body["round"], self._at(float(body["time"])), messages)

    def _at(self, world_time: float) -> float:
        """The coordinator's time at `world_time`: a world started again (its time back at 0) does not take
        the coordinator's time back (the board's and the reservations' times only go on)."""
        if world_time < self._world_time:
            self._base = self.time
        self._world_time = world_time
        self.time = max(self.time, self._base + world_time)
        return self.time

    def answer(self, done: Round) -> Out:
        """Round `done` handled: sent after what the coordinator answered in it."""
        return Out(contract.topic("round"), contract.write("round", round=done.number, time=round(done.time, 6)))
