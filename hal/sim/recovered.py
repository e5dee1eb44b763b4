"""Whether a robot recovered from each fault injected into it, judged from the simulation's ground truth.

Each kind of fault says what recovering from it is (issue 44), checked on the truth tick by tick
(`Truth`: the true pose beside the robot's estimate, whether scans truly arrive, whether a fault is
still on), never on what the robot says about itself:

- kidnap: localization within 0.5 m of the true pose, and the errand resumed: the robot drove 1 m
  (true distance) towards a goal with its estimate within 0.5 m all the while;
- door_jam: the errand replanned around the door or reported it (a `door_jammed` event, or a replan
  or skipped stop whose reason names the door), or, once the robot has met the jammed door (come
  within 2 m of it, or named it), a goal reached by another way. A jam the robot never met (freed,
  or the next fault, before it came near) is `unmet`: it is left out of the share recovered, and counted;
  its time to recover runs from the meeting, not the injection;
- lidar_dropout: the robot stopped within its stopping distance (what it drives in the navigator's
  SILENT_AFTER counted from its last scan (up to a scan period before the dropout) and the one tick
  it takes to act on it, at its speed when the scan stopped, plus what
  braking from that speed takes at the base's deceleration, plus 5 cm) and resumed when the scan came
  back (it moved again; or had no goal to resume). A robot that speeds up while blind can take
  more than that, and is judged not recovered;
- lidar_spurious: once the phantoms are gone, localization within 0.3 m of the truth;
- odometry_slip: localization error back under 0.3 m once the wheels grip again;
- battery_glitch: while the reading is wrong, the reading refused (`battery_reading_refused`) or a
  recharge started (`low_battery`). A glitch that reads within 2 % of what the battery truly holds
  (99 % on a full battery) is no wrong reading: `unmet`, left out of the share like an unmet jam.

A fault's window closes when the next fault comes (or the run ends): one not recovered by then is
judged not recovered, with why ("the next fault came at ..."), even if it recovered later. Times to
recover are simulated seconds from the injection (a door jam: from the meeting) to the recovery.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass, field

from hal.interfaces import DriveLimits
from hal.nav.recovery import SILENT_AFTER

KIDNAP_M = 0.5  # localization within this of the truth: found again
RESUMED_M = 1.0  # true metres driven towards a goal, well localized, to say the errand resumed
SLIP_M = 0.3  # localization error under this: the odometry's lie corrected
MEET_M = 2.0  # a jammed door this near the robot (centre to centre) is met
MOVING = 0.05  # m/s (or rad/s): above this the robot is moving
STOP_SLACK = 0.05  # metres beyond the stopping distance a dropout may take (a tick's discretisation)
HARMLESS_PERCENT = 2.0  # a glitch reading this near the true level is no wrong reading (the gauge's SLACK)
JUDGED = ("kidnap", "door_jam", "lidar_dropout", "lidar_spurious", "odometry_slip", "battery_glitch")


@dataclass(frozen=True)
class Truth:
    """One tick's ground truth of one robot (poses in the map frame of `floor`)."""

    t: float
    x: float
    y: float
    theta: float
    floor: str
    est_x: float
    est_y: float
    est_floor: str
    navigating: bool  # the navigator has a goal
    scan_ok: bool  # scans truly arrive (no dropout)
    faulty: frozenset[str] = frozenset()  # the kinds whose fault is on right now (slip, glitch, phantoms)
    jammed: dict[str, tuple[float, float, str]] = field(default_factory=dict)  # jammed door -> its centre
    battery: float = math.nan  # the battery's true level, percent

    @property
    def error(self) -> float:
        if self.est_floor != self.floor:
            return math.inf
        return math.hypot(self.est_x - self.x, self.est_y - self.y)


@dataclass
class Case:
    """One injected fault and what became of it."""

    kind: str
    at: float
    args: dict
    recovered_at: float | None = None
    why: str = ""  # not recovered: why; recovered: how
    met_at: float | None = None  # door_jam: when the robot met the door
    unmet: bool = False  # door_jam freed (or cut short) before the robot came near it
    closed: bool = False
    # working state
    ended_at: float | None = None  # when the fault stopped acting (scan back, slip over, glitch over)
    driven: float = 0.0
    stopped_at: float | None = None
    v0: float | None = None
    reaction: float = 0.0  # lidar_dropout: seconds the robot may drive on before it stops
    worst: float = 0.0

    @property
    def recover_s(self) -> float | None:
        if self.recovered_at is None:
            return None
        return round(self.recovered_at - (self.met_at if self.met_at is not None else self.at), 2)


class RecoveryJudge:
    """Feed it `fault(t, kind, args)` when a fault starts, `event(t, event)` with the robot's trace
    events, and `tick(truth)` after every tick; `close(t, why)` at the end; then `cases` and `report()`."""

    def __init__(self, limits: DriveLimits | None = None, scan_period: float = 0.1):
        """`scan_period`: the lidar's (the sim's default 10 Hz): the robot counts its silence from
        its last scan, which may have come that long before the dropout."""
        self.limits = limits or DriveLimits()
        self.scan_period = scan_period
        self.cases: list[Case] = []
        self._last: Truth | None = None
        self._speed = 0.0
        self._tick = 0.0  # the last tick's length: how long the robot takes to act on what it sees

    # -- input ---------------------------------------------------------------------------

    def fault(self, t: float, kind: str, args: dict) -> None:
        for case in self._open():
            self._cut(case, t, f"the next fault ({kind}) came at {t:.1f} s")
        if kind in JUDGED:
            case = Case(kind, t, dict(args), v0=self._speed, reaction=SILENT_AFTER + self.scan_period + self._tick)
            self.cases.append(case)

    def event(self, t: float, event: dict) -> None:
        kind, what = event.get("kind", ""), str(event.get("event", ""))
        for case in self._open():
            if case.kind == "battery_glitch" and case.ended_at is None:
                if kind == "battery_reading_refused":
                    self._recover(case, t, f"reading {event.get('reading')} refused")
                elif kind == "low_battery":
                    self._recover(case, t, f"recharge started at a reading of {event.get('level')}")
            elif case.kind == "door_jam":
                door = str(case.args.get("door", ""))
                named = (kind == "door_jammed" and event.get("door") == door) or \
                    (kind in ("replan", "skipped") and door and door in str(event.get("reason", "")))
                if named:
                    if case.met_at is None:
                        case.met_at = t
                    self._recover(case, t, f"{kind}: {event.get('reason', door)}")
                elif kind == "nav" and what == "arrived" and case.met_at is not None and t > case.met_at:
                    self._recover(case, t, "went round it: a goal reached after meeting it")

    def tick(self, now: Truth) -> None:
        last, self._last = self._last, now
        step = 0.0
        if last is not None and last.floor == now.floor and now.t > last.t:
            dt = self._tick = now.t - last.t
            step = math.hypot(now.x - last.x, now.y - last.y)
            turn = abs(math.remainder(now.theta - last.theta, 2 * math.pi))
            self._speed = max(step / dt, turn / dt)
        moving = self._speed > MOVING
        for case in self._open():
            getattr(self, f"_{case.kind}")(case, now, step, moving)

    def close(self, t: float, why: str = "the run ended") -> None:
        for case in self._open():
            self._cut(case, t, f"{why} at {t:.1f} s")

    # -- each kind -----------------------------------------------------------------------

    def _kidnap(self, case: Case, now: Truth, step: float, moving: bool) -> None:
        if now.t <= case.at:
            return
        case.worst = max(case.worst, now.error)
        if now.error >= KIDNAP_M or not now.navigating:
            case.driven = 0.0  # the errand resumes only well localized and under a goal, in one go
            return
        case.driven += step
        if case.driven >= RESUMED_M:
            self._recover(case, now.t, f"within {now.error:.2f} m and {case.driven:.1f} m driven on its errand")

    def _door_jam(self, case: Case, now: Truth, step: float, moving: bool) -> None:
        door = str(case.args.get("door", ""))
        if door not in now.jammed:
            if now.t > case.at + 1e-6 and case.met_at is None:
                case.unmet, case.closed = True, True
                case.why = f"freed at {now.t:.1f} s before the robot came near it"
            elif case.met_at is not None:
                self._cut(case, now.t, f"freed at {now.t:.1f} s before the robot went round it or said so")
            return
        x, y, floor = now.jammed[door]
        if case.met_at is None and floor == now.floor and math.hypot(x - now.x, y - now.y) <= MEET_M:
            case.met_at = now.t

    def _lidar_dropout(self, case: Case, now: Truth, step: float, moving: bool) -> None:
        v0 = case.v0 or 0.0
        allowed = v0 * case.reaction + v0 * v0 / (2 * self.limits.linear_accel) + STOP_SLACK
        if case.ended_at is None:
            if now.scan_ok and now.t > case.at:
                case.ended_at = now.t
            else:
                if case.stopped_at is None:
                    case.driven += step
                    if not moving:
                        case.stopped_at = now.t
                    if case.driven > allowed:
                        self._cut(case, now.t, f"drove {case.driven:.2f} m blind, more than the {allowed:.2f} m "
                                               f"it needs to stop from {v0:.2f} m/s")
                return
        if case.stopped_at is None and now.t - case.at > SILENT_AFTER + v0 / self.limits.linear_accel + 0.5:
            self._cut(case, now.t, f"still moving when the scan came back ({case.driven:.2f} m driven blind)")
            return
        if moving or not now.navigating:
            how = "moved again" if moving else "no goal to resume"
            self._recover(case, now.t, f"stopped after {case.driven:.2f} m (of {allowed:.2f}), {how}")

    def _lidar_spurious(self, case: Case, now: Truth, step: float, moving: bool) -> None:
        self._corrected(case, now, "lidar_spurious")

    def _odometry_slip(self, case: Case, now: Truth, step: float, moving: bool) -> None:
        self._corrected(case, now, "odometry_slip")

    def _corrected(self, case: Case, now: Truth, kind: str) -> None:
        case.worst = max(case.worst, now.error)
        if kind in now.faulty or now.t <= case.at:
            return
        case.ended_at = case.ended_at or now.t
        if now.error < SLIP_M:
            self._recover(case, now.t, f"error {now.error:.2f} m (at worst {case.worst:.2f} m)")

    def _battery_glitch(self, case: Case, now: Truth, step: float, moving: bool) -> None:
        reading = float(case.args.get("reading", math.nan))
        if case.ended_at is None and abs(reading - now.battery) <= HARMLESS_PERCENT:
            case.unmet, case.closed = True, True
            case.why = f"read {reading:g} % with {now.battery:.1f} % in the battery: not wrong, nothing to refuse"
            return
        if case.ended_at is None and now.t > case.at and "battery_glitch" not in now.faulty:
            case.ended_at = now.t
            self._cut(case, now.t, f"the glitch ({case.args.get('reading')} %) ended at {now.t:.1f} s, "
                                   "neither refused nor making it recharge")

    # -- bookkeeping ---------------------------------------------------------------------

    def _open(self) -> list[Case]:
        return [c for c in self.cases if not c.closed]

    def _recover(self, case: Case, t: float, how: str) -> None:
        case.recovered_at, case.why, case.closed = t, how, True

    def _cut(self, case: Case, t: float, why: str) -> None:
        if case.kind == "door_jam" and case.met_at is None:
            case.unmet, case.why = True, f"never met: {why}"
        else:
            case.why = why
        case.closed = True

    def report(self, kinds: tuple[str, ...] = JUDGED) -> dict:
        """`by_kind: {KIND: {injected, recovered, recover_s_median, recover_s_max, ...}}` and the
        cases not recovered, with why."""
        by_kind: dict[str, dict] = {}
        for kind in [*kinds, *sorted({c.kind for c in self.cases} - set(kinds))]:
            cases = [c for c in self.cases if c.kind == kind]
            times = [c.recover_s for c in cases if c.recover_s is not None]
            judged = [c for c in cases if not c.unmet]
            row = {"injected": len(cases), "recovered": len(times),
                   "recover_s_median": round(statistics.median(times), 2) if times else None,
                   "recover_s_max": round(max(times), 2) if times else None,
                   "share": round(len(times) / len(judged), 3) if judged else None}
            if kind in ("door_jam", "battery_glitch"):
                row["unmet"] = len(cases) - len(judged)
            by_kind[kind] = row
        not_recovered = [{"kind": c.kind, "at": round(c.at, 1), "args": c.args, "why": c.why}
                         for c in self.cases if c.recovered_at is None and not c.unmet]
        unmet = [{"kind": c.kind, "at": round(c.at, 1), "args": c.args, "why": c.why}
                 for c in self.cases if c.unmet]
        return {"by_kind": by_kind, "not_recovered": not_recovered, "unmet": unmet}
