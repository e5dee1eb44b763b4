"""What the navigator tries once per goal before it gives up on it (Nav2's recovery behaviours).

A robot whose scan no longer fits the map where it believes it is has been carried off, or its
odometry lied: noticed at once (three filter corrections in a row that misfit, under a goal) or when
a goal would fail (the scan judged from the pose it was taken at), it relocalizes globally (the
particle filter restarts from where the scan fits, `hal.nav.relocalization`), but only when the search
found a place where the scan fits clearly better than here (or it was noticed at once), and turns a full circle in
place, so that the scans of the turn tell the hypotheses apart; at the end of the turn it goes back to
the pose it tracked unless the new one fits clearly better (a crowd can suit a wrong place).
A robot that is where it thinks but makes no progress backs off a little with its
obstacle marks forgotten (stuck escape). Either way it then plans afresh; when that fails too, the
goal fails and the skill above decides (replan, give up). A robot whose scans still fit nowhere after
the turn fails the goal with a reason that starts with `LOST`, and one whose scans fit another
place as well (rooms alike) with one that starts with `UNSURE`: the navigation skills then ask a
person nearby which room this is (skills/navigation.py); told, it searches that room again until its
scans fit there (`_look_in_room`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from hal.interfaces import LidarScan, Pose2D, Velocity, wrap_angle
from hal.nav.costmap import INSCRIBED
from hal.nav.localization import CLUSTER
from hal.nav.scan_fit import CLEARLY_BETTER

LOST = "lost"  # how the reason of a goal failed because the robot does not know where it is begins
UNSURE = "unsure"  # ... because its scans fit as well in another place (rooms alike): it may be there
STUCK = "stuck"  # ... because it got no closer for a while, backing off and all
SILENT_AFTER = 1.0  # seconds without a scan before the robot stops rather than drive blind
SILENT_LIMIT = 30.0  # seconds of a silent lidar before the goal is given up (the robot stays stopped)
LOST_FIT = 0.5  # a scan fitting the map less than this share of how a matching scan does: lost
MISFITS = 3  # corrections in a row with a scan fitting worse than LOST_FIT: carried off, relocalize now
UNDO_SPREAD = (0.1, 0.1, 0.05)  # metres, metres, radians: the filter's spread back on the pose it tracked
# A fit that passes but is below this is doubted when a goal fails: the global search is asked whether
# the scan fits the map clearly better elsewhere. Above it, no: stuck in front of a wall with a fit of
# 1.12, the search found a place 42 m off that scored 0.1 better and put the robot there (seed-0 soak).
DOUBTFUL_FIT = 0.8
# Simulated seconds a robot lets pass between two global searches it starts for itself (the lost and
# doubt checks: every free pose of the floor scored, a second of computing on GDC floor 3). In a crowd,
# scans misfit where the robot is right (bodies all round, doors the map has shut standing open) and goals
# are given up on every few seconds: 100 robots on GDC floor 3 searching at each ran 2.4 times slower. A
# robot that is lost goes on misfitting, and is searched for again a minute later at most.
SEARCH_GAP = 60.0
# Simulated seconds between two searches of a room a person said the robot is in, while its scans fit
# badly from where it believes it is there (a lidar seeing phantoms for a while, most often).
ROOM_LOOK = 1.0
SPIN_SPEED = 0.6  # rad/s, turning in place to relocalize
BACK_SPEED = 0.15  # m/s, backing off when stuck
BACK_TIME = 2.0  # seconds


@dataclass(frozen=True)
class Recovery:
    kind: str  # "relocalize" or "escape"
    until: float  # simulated time the manoeuvre ends
    velocity: Velocity
    reason: str  # why the goal would have failed


def relocalize(now: float) -> Recovery:
    return Recovery("relocalize", now + 2 * math.pi / SPIN_SPEED, Velocity(0.0, SPIN_SPEED), "")


def escape(now: float, clear_behind: bool) -> Recovery:
    """Back off when nothing is behind; else turn half round in place, to see the way out."""
    if clear_behind:
        return Recovery("escape", now + BACK_TIME, Velocity(-BACK_SPEED, 0.0), "")
    return Recovery("escape", now + math.pi / SPIN_SPEED, Velocity(0.0, SPIN_SPEED), "")


class Recovering:
    """The navigator's safe stop and recoveries (hal/nav/navigator.py's Navigator is one): what it
    does while its lidar is silent, and instead of failing a goal the first time. It works on the
    navigator's own state: its clock (`_now`), lidar, base, filter, costmap, goal and request, the
    marks of progress (`_best`, `_blocked_since`, `_replan_at`) that it resets, and when it last
    searched the floor for where it is (`_searched_globally_at`)."""

    def _silent(self) -> bool:
        """Whether the robot is stopped because its lidar has fallen silent: it does not drive blind.
        After `SILENT_LIMIT` seconds the goal fails; when scans come back it plans afresh and goes on."""
        quiet = self._now - self.lidar.scan().stamp
        if quiet <= SILENT_AFTER + 1e-9:
            if self._silent_since is not None:
                self.emit({"kind": "nav", "robot": self.robot, "event": "sensor back", "sensor": "lidar",
                           "seconds": round(self._now - self._silent_since, 2)})
                self._silent_since = None
                self._best = (self._best[0], self._now)  # standing still for it was not being stuck
                self._replan_at = self._now
            return False
        self.base.stop()
        if self._silent_since is None:
            self._silent_since = self._now
            self.emit({"kind": "nav", "robot": self.robot, "event": "sensor silent", "sensor": "lidar",
                       "seconds": round(quiet, 2)})
        if quiet > SILENT_LIMIT:
            self._silent_since = None
            self._fail(f"the lidar has been silent for {SILENT_LIMIT:.0f} s: stopped")
        else:
            self._best = (self._best[0], self._now)
        return True

    def _give_up(self, reason: str, lost_only: bool = False) -> None:
        """Fail the goal for `reason`, unless a recovery is still to be tried: relocalizing (once a goal)
        when the scan fits the map doubtfully here and clearly better elsewhere, else (unless `lost_only`,
        or it has backed off already) backing off."""
        scan = self.lidar.scan()
        # A robot that gives up has stopped, most often boxed in: beams short all round are the crowd.
        fit = self.filter.fit(scan, self.pose(), short_all_round=False)
        if not self._relocalized and fit < DOUBTFUL_FIT and self._may_search():
            lost = reason if fit < LOST_FIT else f"{reason}; its scan fits the map doubtfully ({fit:.2f})"
            # A scan that misfits from the pose it was taken at (crowds all round read as fitting) says
            # the robot is lost, whether or not the search finds a place that fits clearly better: with
            # phantoms or a room the map lacks, none may, and only the turn (undone unless the new pose
            # fits clearly better; asking a person when nothing fits) tells. A doubtful fit must find one.
            if self._relocalize_to_better(scan, lost, fit, anyway=fit < LOST_FIT):
                return
        if self._recovered or lost_only:
            self._fail(reason)
            return
        here = self.pose()
        behind = np.array([[here.x - d * math.cos(here.theta), here.y - d * math.sin(here.theta)]
                           for d in (0.2, 0.4, 0.6)])
        recovery = escape(self._now, bool(np.all(self.costmap.cost_at(behind[:, 0], behind[:, 1]) < INSCRIBED)))
        self._begin_recovery(recovery, reason, fit)

    def _watch_fit(self, scan: LidarScan) -> None:
        """After each correction of the filter under a goal: when MISFITS scans in a row fit the map badly
        from where it believes it is, the robot was carried off (or its odometry lied) and relocalizes
        now, instead of driving on by a wrong pose until the goal fails (a pose that is wrong by a room
        also draws the lidar's walls into the costmap where there are none, so every plan fails)."""
        if self._recovery is not None or self._relocalized:
            return
        fit = self.filter.fit(scan)
        self._misfits = self._misfits + 1 if fit < LOST_FIT else 0
        if self._misfits >= MISFITS and self._may_search():
            self._misfits = 0
            # Misfitting while it drives on is no crowd's doing: the turn tells (undone unless the new pose
            # fits clearly better; asking when nothing fits), even when the search finds nowhere better.
            self._relocalize_to_better(scan, f"its scans stopped fitting the map ({MISFITS} in a row)", fit,
                                       anyway=True)

    def _relocalize_to_better(self, scan: LidarScan, reason: str, fit: float, anyway: bool = False) -> bool:
        """Relocalize (and turn in place to tell the hypotheses apart) when the global search finds a
        place where `scan` fits clearly better than here, or `anyway`; else keep tracking. Whether it
        relocalized."""
        if not anyway and self.filter.better_place(scan, self.pose()) is None:
            self.emit({"kind": "nav", "robot": self.robot, "event": "kept tracking", "reason": reason,
                       "fit": round(fit, 2)})
            return False
        self._tracked = (self.pose(), self.base.odometry().pose)
        self.filter.relocalize(scan)
        self._begin_recovery(relocalize(self._now), reason, fit)
        return True

    def _may_search(self) -> bool:
        """Whether the robot may start a global search for itself now (at most one per SEARCH_GAP); if
        so, the time is taken as the search's."""
        if self._now - self._searched_globally_at < SEARCH_GAP - 1e-9:
            return False
        self._searched_globally_at = self._now
        return True

    def _begin_recovery(self, recovery: Recovery, reason: str, fit: float) -> None:
        self._recovered, self._recovery, self.plan = True, replace(recovery, reason=reason), None
        self._relocalized = self._relocalized or recovery.kind == "relocalize"
        self.emit({"kind": "nav", "robot": self.robot, "event": "recovery", "recovery": recovery.kind,
                   "reason": reason, "fit": round(fit, 2)})

    def _recovering(self) -> None:
        """The recovery's manoeuvre; at its end, a fresh look and a fresh plan."""
        recovery = self._recovery
        assert recovery is not None
        if self._now < recovery.until - 1e-9:
            self.base.set_velocity(recovery.velocity)
            return
        self.base.stop()
        self._recovery = None
        self.costmap.clear_obstacles()
        self._update_costmap()
        self._blocked_since, self._cleared, self._best = None, False, (math.inf, self._now)
        if recovery.kind == "relocalize":
            self._undo_unless_better()
        fit = self.filter.fit(self.lidar.scan(), self.pose())
        self.emit({"kind": "nav", "robot": self.robot, "event": "recovered", "recovery": recovery.kind,
                   "fit": round(fit, 2)})
        if recovery.kind == "relocalize" and fit < LOST_FIT:
            self._fail(f"{LOST}: its scans fit nowhere on the map of floor {self.floor} (after {recovery.reason})")
        elif recovery.kind == "relocalize" and (twin := self._twin()) is not None:
            here, there = self.pose(), self.building.location_at(twin.x, twin.y, self.floor)
            away = math.hypot(twin.x - here.x, twin.y - here.y)
            self._fail(f"{UNSURE}: its scans fit as well in {there}, {away:.0f} m from where it believes it is "
                       f"(after {recovery.reason})")
        elif self.request is not None and self.goal is not None:
            self._replan(first=True)

    def _undo_unless_better(self) -> None:
        """At the end of a relocalization's turn: unless the scan fits the filter's new estimate clearly
        better than the pose it tracked before (carried on by the odometry since), go back to that one.
        The turn's scans may have drawn the particles to a wrong place that suits a crowd better."""
        if self._tracked is None:
            return
        (before, odom_then), odom_now = self._tracked, self.base.odometry().pose
        self._tracked = None
        turn = before.theta - odom_then.theta
        dx, dy = odom_now.x - odom_then.x, odom_now.y - odom_then.y
        c, s = math.cos(turn), math.sin(turn)
        tracked = Pose2D(before.x + c * dx - s * dy, before.y + s * dx + c * dy,
                         wrap_angle(before.theta + odom_now.theta - odom_then.theta), self.floor)
        now, scan = self.pose(), self.lidar.scan()
        if math.hypot(now.x - tracked.x, now.y - tracked.y) < CLUSTER:
            return  # it came back where it was: nothing to undo
        judged, old = self.filter.judged(scan, now), self.filter.fit(scan, tracked)
        new = math.nan if judged is None else self.filter.fit(scan, now)  # nothing of the map seen: no reason
        if new >= old + CLEARLY_BETTER:
            return
        self.localize_at(tracked, UNDO_SPREAD)
        self.emit({"kind": "nav", "robot": self.robot, "event": "relocalization undone",
                   "fit": None if judged is None else round(new, 2), "fit_before": round(old, 2)})

    def _look_in_room(self, scan: LidarScan) -> None:
        """Told which room it is in (`_room`, set by `localize_at`), the robot searched it with a scan that
        fitted nowhere, most often one full of phantoms: its place in the room is a guess until the scans
        are clean. So the room is searched again, a ROOM_LOOK apart, while a scan fits badly from the
        estimate (its places taken only where the scan fits clearly better, in the room, and the planner
        can start: a phantom-filled scan is no reason to move), and once more on the first scan that fits: that
        search's places, weighed by the clean scan with every beam counted, tell the right one from the
        room's half-turned twin (whose fit, leaving out the worst tenth of the beams, those through the
        door, is as good)."""
        if self._room is None or self._now < self._room[1] - 1e-9:
            return
        room, before, odom = self._room[0], self.pose(), self._odom
        if not room(before.x, before.y):  # it has left the room (or never believed it was there)
            self._room = None
            return
        fit = self.filter.fit(scan, before)
        kept = (self.filter.particles.copy(), self.filter.weights.copy())
        self.filter.relocalize(scan, within=room)
        self._odom = self._odom_now  # the particles are where the scan was taken: now
        here = self.pose()
        new, can_be = self.filter.fit(scan, here), self.filter.can_be
        def able(pose: Pose2D) -> bool:
            return can_be is None or can_be(pose.x, pose.y)

        # A pose the planner cannot start from fails every goal at once: any place in the room is better.
        better = new >= fit + CLEARLY_BETTER or not able(before)
        if fit < DOUBTFUL_FIT and not (room(here.x, here.y) and able(here) and better):
            self.filter.particles, self.filter.weights, self._odom = kept[0], kept[1], odom
            here = before
        self._room = None if fit >= DOUBTFUL_FIT else (room, self._now + ROOM_LOOK)
        turned = abs(wrap_angle(here.theta - before.theta))
        if math.hypot(here.x - before.x, here.y - before.y) >= CLUSTER or turned > math.pi / 4:
            self.emit({"kind": "nav", "robot": self.robot, "event": "relocalized in the room", "fit": round(new, 2)})
            self._replan_at = self._now

    def _twin(self) -> Pose2D | None:
        """The best place in another room (or corridor) where the scan fits as well as here: only a place
        with another name is one a person can tell from this one."""
        here = self.pose()
        room = self.building.location_at(here.x, here.y, self.floor)
        return next((p for p in self.filter.alike(self.lidar.scan(), here)
                     if self.building.location_at(p.x, p.y, self.floor) not in (None, room)), None)
