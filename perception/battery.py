"""The battery's reading, checked before the planner believes it.

A battery gauge glitches: a loose contact reads 0 %, a bus error 250 %. Believed, one such reading
makes the planner think the robot is flat (no plan at all) or full (it skips a recharge it needs).
`BatteryGauge` keeps the last reading it accepted and refuses one that no battery could reach from
it in the time since: more than `max_drain` percent a second down (or `max_charge` up while
charging), or outside 0-100. Refused readings that agree with each other for `CONFIRM` seconds are
believed: the battery really is there now (swapped, or drained by something the model does not know).
"""

from __future__ import annotations

from dataclasses import dataclass

MAX_DRAIN = 0.2  # percent a second: far above what driving costs, so only a glitch is refused
MAX_CHARGE = 1.0  # percent a second on the charger
SLACK = 2.0  # percent: what two honest readings may differ by at once
AGREE = 2.0  # percent: refused readings this close say the same
CONFIRM = 60.0  # seconds refused readings must agree for before they are believed (glitches are shorter)


@dataclass
class Reading:
    level: float
    accepted: bool
    kept: float | None = None  # the level believed instead, when refused


class BatteryGauge:
    def __init__(self, max_drain: float = MAX_DRAIN, max_charge: float = MAX_CHARGE):
        self.max_drain, self.max_charge = max_drain, max_charge
        self.last: tuple[float, float] | None = None  # (level, time) last accepted
        self.refused: tuple[float, float] | None = None  # (level, since) of the refused readings in a row

    def read(self, level: float, now: float, charging: bool) -> Reading:
        plausible = 0.0 <= level <= 100.0
        if plausible and self.last is not None:
            before, then = self.last
            dt = max(0.0, now - then)
            low = before - self.max_drain * dt - SLACK
            high = before + (self.max_charge * dt if charging else 0.0) + SLACK
            plausible = low <= level <= high
        if not plausible and 0.0 <= level <= 100.0 and self.refused is not None \
                and abs(level - self.refused[0]) <= AGREE and now - self.refused[1] >= CONFIRM:
            plausible = True  # refused alike for long enough: it is real
        if plausible:
            self.last, self.refused = (level, now), None
            return Reading(level, True)
        if self.refused is None or abs(level - self.refused[0]) > AGREE:
            self.refused = (level, now)
        return Reading(level, False, self.last[0] if self.last else None)
