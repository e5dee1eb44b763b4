"""The coordinator's traffic schedule: robots' requests for shared resources (the contract's
`reserve`), answered from its reservation table (app.fleet.reservations), with head-on meetings
settled by the traffic rule (app.fleet.traffic). Every change is journalled on the board.

Windows travel as seconds from the message (`start` in 3 s, `end` in 11 s): a robot needs no clock
in common with the coordinator. The retained table (`fleet/reservations`) has the coordinator's time.

- ask: granted when free; else the robot is given the next free window, reserved for it (`wait`):
  robots take turns in the order they asked. A window released early brings the next robot's
  forward (`go`).
- extend: more time, for a robot running late (later windows pushed back are told `moved`).
- enter / blocked: the robot is in the resource, having come in by `via`, `way_back` metres from it.
  Two robots in one resource one robot wide from opposite ends meet head-on: one is told `back_off`
  (to its end, its window moved after the other's), the other `go`. Nobody waits for the other.
- release: it has passed.
- A robot still in the resource near the end of its window is late: it is given OVERRUN seconds
  more, and the windows after it are pushed back (`moved`), before they begin (`tick`).
- A robot not in the resource NO_SHOW seconds after its window began, while the resource stands empty
  and a robot told to wait asked for it from within READY seconds of it: the waiting one is told
  `go`, the windows it now overlaps (the one not there, if its window is not over) `moved` behind it
  (`tick`). Windows come from plans' estimated costs, and a robot held up on its way (at a door, by
  people) had ten robots wait behind it for an elevator nobody used.
- A robot offline loses its reservations LOST_AFTER seconds later, if it has not come back (`tick`).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import replace

from app.fleet import contract
from app.fleet.board import Board
from app.fleet.contract import Message
from app.fleet.reservations import Answer, Reservation, ReservationTable
from app.fleet.traffic import Approach, head_on, resolve

log = logging.getLogger("bwi.fleet")
SHOWN = 500  # reservations on the retained table at most (the contract's limit)
LEAD = 2.0  # seconds before its window ends that a robot still in the resource is given more time
OVERRUN = 5.0  # seconds more it is given at a time (the robots after it are told their windows moved)
NO_SHOW = 5.0  # seconds into its window a robot not in the resource may lose its turn to one waiting
READY = 3.0  # seconds from setting off to the resource within which a waiting robot takes a turn


class Schedule:
    def __init__(self, board: Board, now: Callable[[], float], out: Callable[..., object],
                 priority_of: Callable[[str | None], int] = lambda task: 0):
        """`out(topic, payload, retain)` makes the coordinator's message to send; `priority_of(task)`: a task's."""
        self.board, self.now, self.out, self.priority_of = board, now, out, priority_of
        self.table = ReservationTable()
        self.inside: dict[tuple[str, str], Approach] = {}  # (robot, resource) -> how it came in
        self.waiting: dict[tuple[str, str], float] = {}  # (robot, resource) -> seconds to it, as it asked to wait

    # -- messages in -------------------------------------------------------------------------------

    def heard(self, message: Message) -> list:
        body, robot = message.body, message.robot
        assert robot is not None
        op, resource, now = body["op"], body["resource"], self.now()
        if op == "ask":
            priority = max(body.get("priority", 0), self.priority_of(body.get("task")))
            request = Reservation(resource, robot, now + body.get("start", 0.0), now + body.get("end", 0.0),
                                  priority, body.get("task"))
            if request.end <= request.start:
                return [self._answer(robot, resource, "wait", None, reason="an empty window")]
            outs = self._asked(request)
            self.waiting.pop((robot, resource), None)
            if self.table.of(robot, resource)[0].start > request.start + 1e-9:  # told to wait, `start` s from it
                self.waiting[(robot, resource)] = body.get("start", 0.0)
            return outs
        if op == "extend":
            answer = self.table.extend(robot, resource, now + body.get("end", 0.0))
            outs = [self._told(robot, resource, "granted" if answer.granted else "wait", answer,
                               "more time" if answer.granted else "taken by then")]
            for moved in answer.moved:
                outs.append(self._told(moved.robot, resource, "moved", Answer(True, (moved.start, moved.end)),
                                       f"{robot} runs late", holder=robot))
            return outs + [self.table_message()]
        self.waiting.pop((robot, resource), None)
        if op in ("enter", "blocked"):
            if op == "enter" or any(r.start <= now for r in self.table.of(robot, resource)):
                self.table.enter(robot, resource)  # blocked before its turn began: it is not in it by right
            held = self.table.of(robot, resource)
            priority = held[0].priority if held else self.priority_of(body.get("task"))
            self.inside[(robot, resource)] = Approach(robot, resource, body.get("via", ""), priority,
                                                      body.get("way_back", 0.0))
            self.board.note_reservation(resource, robot, op, None, body.get("via", ""), now)
            return self._meetings(robot, resource)
        return self._released(robot, resource)

    def _asked(self, request: Reservation) -> list:
        answer = self.table.reserve(request)
        if answer.granted:
            return [self._told(request.robot, request.resource, "granted", answer, "free"), self.table_message()]
        turn = replace(request, start=answer.window[0], end=answer.window[1])
        self.table.reserve(turn)  # its turn, after those in the way
        holder = answer.conflicts[0].robot
        return [self._told(request.robot, request.resource, "wait", Answer(True, answer.window),
                           f"held by {holder}", holder=holder), self.table_message()]

    def _released(self, robot: str, resource: str) -> list:
        self.inside.pop((robot, resource), None)
        gone = self.table.release(robot, resource)
        if gone:
            self.board.note_reservation(resource, robot, "released", None, "passed", self.now())
        return [*self._forward(resource), self.table_message()] if gone else []

    def _forward(self, resource: str) -> list:
        """The next robot's window brought forward to now when the resource is free before it began."""
        now, outs = self.now(), []
        for nxt in self.table.of(resource=resource):
            if nxt.start <= now or self.table.conflicts(resource, now, nxt.end, nxt.robot):
                break
            moved = replace(nxt, start=now, end=now + nxt.end - nxt.start)
            self.table.release(nxt.robot, resource)
            self.table.reserve(moved)
            outs.append(self._told(nxt.robot, resource, "go", Answer(True, (moved.start, moved.end)), "it is free"))
            break
        return outs

    def _meetings(self, robot: str, resource: str) -> list:
        """A head-on meeting of `robot` with another in `resource`, settled (see above)."""
        me = self.inside[(robot, resource)]
        for (other, there), approach in sorted(self.inside.items()):
            if there != resource or not head_on(me, approach):
                continue
            settled = resolve(me, approach)
            log.info("head-on in %s: %s goes, %s backs off (%s)", resource, settled.goes, settled.backs_off,
                     settled.reason)
            self.inside.pop((settled.backs_off, resource))
            winner = self.table.of(settled.goes, resource)
            after = max([r.end for r in winner], default=self.now())
            loser = self.table.of(settled.backs_off, resource)
            length = (loser[0].end - loser[0].start) if loser else 10.0
            self.table.release(settled.backs_off, resource)
            self.table.reserve(Reservation(resource, settled.backs_off, after, after + length,
                                           loser[0].priority if loser else 0))
            return [self._told(settled.backs_off, resource, "back_off", Answer(True, (after, after + length)),
                               settled.reason, holder=settled.goes),
                    self._told(settled.goes, resource, "go", Answer(True, (self.now(), after)), settled.reason,
                               holder=settled.goes),
                    self.table_message()]
        return []

    # -- robots and time -----------------------------------------------------------------------------

    def offline(self, robot: str) -> None:
        self.table.went_offline(robot, self.now())

    def online(self, robot: str) -> None:
        self.table.came_online(robot)

    def tick(self) -> list:
        """Give robots late in a resource more time; expire what is over or lost, telling robots still
        online; and bring the next windows forward."""
        outs = self._overruns() + self._no_shows()
        gone = self.table.expire(self.now())
        for reservation in gone:
            self.inside.pop((reservation.robot, reservation.resource), None)
            self.waiting.pop((reservation.robot, reservation.resource), None)
            lost = reservation.robot in self.table.lost
            why = "its robot was lost" if lost else "over, never released"
            self.board.note_reservation(reservation.resource, reservation.robot, "expired",
                                        (reservation.start, reservation.end), why, self.now())
            if not lost:
                outs.append(self._answer(reservation.robot, reservation.resource, "expired", None, reason=why))
        for resource in sorted({r.resource for r in gone}):
            outs += self._forward(resource)
        return outs + ([self.table_message()] if gone else [])

    def _overruns(self) -> list:
        now, outs = self.now(), []
        for late in self.table.of():
            if not late.inside or late.end - now > LEAD or late.robot in self.table.lost:
                continue
            answer = self.table.extend(late.robot, late.resource, now + OVERRUN)
            outs.append(self._told(late.robot, late.resource, "granted", answer, "still in it: more time"))
            for moved in answer.moved:
                outs.append(self._told(moved.robot, late.resource, "moved", Answer(True, (moved.start, moved.end)),
                                       f"{late.robot} is late", holder=late.robot))
        return outs + ([self.table_message()] if outs else [])

    def _no_shows(self) -> list:
        """A turn not taken (see above) given to the robot waiting for the resource that can be there first."""
        now, outs = self.now(), []
        for resource in sorted({resource for _, resource in self.waiting}):
            held = self.table.of(resource=resource)
            if not held or any(r.inside for r in held) or any(there == resource for _, there in self.inside):
                continue  # someone is in it (by a turn, or come in without one)
            due = held[0]
            ready = sorted(((self.waiting[(r.robot, resource)], r.start, r.robot), r) for r in held
                           if self.waiting.get((r.robot, resource), READY + 1) <= READY
                           and r.robot not in self.table.lost)
            if not ready or due.start + NO_SHOW > now or due.robot in self.table.lost \
                    or any(r.robot == due.robot for _, r in ready):
                continue  # nobody waiting, not late yet, lost (it expires), or there (held up by another resource)
            (ahead, _, robot), mine = ready[0]
            window = (now + ahead, now + ahead + mine.end - mine.start)
            moved = self.table.take_turn(robot, resource, *window)  # it stays waiting until it enters: not passed by
            outs.append(self._told(robot, resource, "go", Answer(True, window),
                                   f"{due.robot} is not there for its turn"))
            for later in moved:
                outs.append(self._told(later.robot, resource, "moved", Answer(True, (later.start, later.end)),
                                       f"{robot} was there first", holder=robot))
        return outs + ([self.table_message()] if outs else [])

    # -- messages out --------------------------------------------------------------------------------

    def _told(self, robot: str, resource: str, what: str, answer: Answer, reason: str, holder: str | None = None):
        self.board.note_reservation(resource, robot, what, answer.window, reason, self.now())
        return self._answer(robot, resource, what, answer.window, reason, holder)

    def _answer(self, robot: str, resource: str, what: str, window: tuple[float, float] | None,
                reason: str = "", holder: str | None = None):
        now = self.now()
        start, end = (None, None) if window is None else (max(0.0, round(window[0] - now, 2)),
                                                          max(0.0, round(window[1] - now, 2)))
        return self.out(contract.topic("reservation", robot),
                        contract.write("reservation", resource=resource, answer=what, start=start, end=end,
                                       holder=holder, reason=reason[:512] or None))

    def table_message(self):
        """The retained reservation table, in the coordinator's time."""
        held = [{"resource": r.resource, "robot": r.robot, "start": round(max(r.start, 0.0), 2),
                 "end": round(max(r.end, 0.0), 2), "priority": r.priority, "inside": r.inside,
                 **({"task": r.task} if r.task else {})} for r in self.table.of()[:SHOWN]]
        return self.out(contract.topic("reservations"),
                        contract.write("reservations", time=round(self.now(), 2), reservations=held), True)
