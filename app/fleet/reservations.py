"""The coordinator's reservation table: which robot holds which shared resource (world/resources.py)
for which window of fleet time [start, end), and at what priority. Plain data, no MQTT: the
coordinator keeps one and answers robots' requests from it.

- `reserve`: a window no other robot's overlaps is granted; else the request is refused with the
  earliest free window of the same length from its start on (the robot waits for it or goes
  another way), and the reservations it ran into.
- `extend`: a robot running late asks for more time. Granted if free; else, when it is already in
  the resource (it cannot give it back mid-way), the later reservations are pushed back by what
  it overran, in order (renegotiated: their robots are told their new windows).
- `take_turn`: a robot there for a resource takes the turn of one that is not (pushed back behind it).
- `release`: a robot has passed (or gives up its windows).
- `expire(now)`: windows that ended more than GRACE seconds ago without a release, and every window
  of a robot lost more than LOST_AFTER seconds (offline, or silent) go.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

GRACE = 5.0  # seconds past its end a window is kept for a robot that has not said it passed
LOST_AFTER = 10.0  # seconds a robot may be offline before its reservations go


@dataclass(frozen=True)
class Reservation:
    resource: str
    robot: str
    start: float
    end: float
    priority: int = 0  # of the robot's task: higher goes first in a head-on meeting
    task: str | None = None
    inside: bool = False  # the robot said it has entered the resource

    def overlaps(self, start: float, end: float) -> bool:
        return self.start < end and start < self.end


@dataclass
class Answer:
    """What a request got: granted (with the window it holds), or the free window offered instead
    and the others' reservations in the way; and the reservations moved to make room (renegotiated)."""

    granted: bool
    window: tuple[float, float]
    conflicts: list[Reservation] = field(default_factory=list)
    moved: list[Reservation] = field(default_factory=list)


class ReservationTable:
    def __init__(self) -> None:
        self.reservations: list[Reservation] = []
        self.lost: dict[str, float] = {}  # robot -> when it went offline

    def of(self, robot: str | None = None, resource: str | None = None) -> list[Reservation]:
        """The reservations held (by `robot`, of `resource`), by start."""
        return sorted((r for r in self.reservations if robot in (None, r.robot) and resource in (None, r.resource)),
                      key=lambda r: (r.start, r.robot))

    def conflicts(self, resource: str, start: float, end: float, robot: str) -> list[Reservation]:
        """Other robots' reservations of `resource` overlapping [start, end)."""
        return [r for r in self.of(resource=resource) if r.robot != robot and r.overlaps(start, end)]

    def free_from(self, resource: str, start: float, length: float, robot: str) -> float:
        """The earliest start >= `start` of a window of `length` no other robot's overlaps."""
        at = start
        for other in self.of(resource=resource):
            if other.robot != robot and other.overlaps(at, at + length):
                at = max(at, other.end)
        return at

    def reserve(self, request: Reservation) -> Answer:
        if request.end <= request.start:
            raise ValueError(f"an empty window [{request.start:g}, {request.end:g}) for {request.resource}")
        in_way = self.conflicts(request.resource, request.start, request.end, request.robot)
        if in_way:
            at = self.free_from(request.resource, request.start, request.end - request.start, request.robot)
            return Answer(False, (at, at + request.end - request.start), in_way)
        self.reservations = [r for r in self.reservations  # the robot's own window of it, replaced
                             if not (r.robot == request.robot and r.resource == request.resource)]
        self.reservations.append(request)
        return Answer(True, (request.start, request.end))

    def extend(self, robot: str, resource: str, end: float) -> Answer:
        """More time for `robot` in `resource`, to `end` (see above)."""
        held = [r for r in self.of(robot, resource)]
        if not held:
            return Answer(False, (end, end))
        mine = held[0]
        in_way = self.conflicts(resource, mine.end, end, robot)
        if in_way and not mine.inside:
            return Answer(False, (mine.start, mine.end), in_way)
        self.reservations.remove(mine)
        self.reservations.append(replace(mine, end=end))
        return Answer(True, (mine.start, end), moved=self._push_back(resource, robot, mine.start, end))

    def take_turn(self, robot: str, resource: str, start: float, end: float) -> list[Reservation]:
        """`robot`'s window of `resource` moved to [start, end), ahead of the others not in it yet (pushed
        back, in order): a turn taken from robots who are not there for theirs; those moved."""
        held = self.of(robot, resource)
        mine = replace(held[0], start=start, end=end) if held else Reservation(resource, robot, start, end)
        self.reservations = [r for r in self.reservations if r not in held] + [mine]
        return self._push_back(resource, robot, start, end)

    def _push_back(self, resource: str, robot: str, start: float, until: float) -> list[Reservation]:
        """The others' windows of `resource` from `start` on that `robot`'s now overlaps, each pushed back
        to after the one before it, in order of start; those moved."""
        moved: list[Reservation] = []
        for other in self.conflicts(resource, start, 10**9, robot):
            if other.start >= until:
                break
            if other.inside:
                continue  # in it already (a head-on meeting: the traffic rule settles it)
            shifted = replace(other, start=until, end=until + other.end - other.start)
            self.reservations.remove(other)
            self.reservations.append(shifted)
            moved.append(shifted)
            until = shifted.end
        return moved

    def enter(self, robot: str, resource: str) -> bool:
        """Note that `robot` is in `resource` (its reservation holds); whether it had one."""
        held = self.of(robot, resource)
        for r in held:
            self.reservations.remove(r)
            self.reservations.append(replace(r, inside=True))
        return bool(held)

    def release(self, robot: str, resource: str | None = None) -> list[Reservation]:
        """Drop `robot`'s reservations (of `resource`, or all); those dropped."""
        gone = self.of(robot, resource)
        self.reservations = [r for r in self.reservations if r not in gone]
        return gone

    def went_offline(self, robot: str, at: float) -> None:
        self.lost.setdefault(robot, at)

    def came_online(self, robot: str) -> None:
        self.lost.pop(robot, None)

    def expire(self, now: float) -> list[Reservation]:
        """Drop the windows long over and those of robots lost too long (see above); those dropped."""
        lost = {robot for robot, since in self.lost.items() if now - since >= LOST_AFTER}
        gone = [r for r in self.reservations if r.robot in lost or (now - r.end >= GRACE and not r.inside)]
        self.reservations = [r for r in self.reservations if r not in gone]
        return sorted(gone, key=lambda r: (r.start, r.robot, r.resource))
