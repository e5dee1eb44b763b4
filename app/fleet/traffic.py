"""Head-on meetings in a resource one robot wide (a narrow corridor or doorway), and who gives way.

Two robots meet head-on when both are in (or entering) the same narrow resource from opposite ends:
neither can pass, and if each waited for the other they would wait forever. The coordinator settles
it with one rule, the same for every meeting, so that exactly one of the two backs off:

  1. the robot whose task has the higher priority goes on;
  2. of equal priorities, the one that has the shorter way back out backs off (the other would
     have to back off further: the fleet loses less time);
  3. of equal ways back too (to 0.1 m), the one whose name sorts later backs off.

A robot that cannot reach the coordinator applies the same rule alone, with what it sees of the
other (`local_give_way`): both robots reach the same answer without a word, since the rule only
needs what both can see, and it says it decided locally. Rule 1 then needs the other's priority,
which it cannot know: locally, priorities are taken as equal.
"""

from __future__ import annotations

from dataclasses import dataclass

SAME_WAY_BACK = 0.1  # metres: ways back out this close count as equal


@dataclass(frozen=True)
class Approach:
    """A robot in or at a narrow resource: which end it came in by, its task's priority, and how far
    it has to back off to leave the resource by that end (metres)."""

    robot: str
    resource: str
    end: str  # the door or location it came in from
    priority: int = 0
    way_back: float = 0.0


@dataclass(frozen=True)
class Resolution:
    """Who goes on, who backs off (to the end it came in by, to wait there), and why."""

    goes: str
    backs_off: str
    reason: str
    local: bool = False  # decided by the robots themselves, without the coordinator


def head_on(a: Approach, b: Approach) -> bool:
    """Whether `a` and `b` meet head-on: two robots in one resource, from opposite ends."""
    return a.robot != b.robot and a.resource == b.resource and a.end != b.end


def resolve(a: Approach, b: Approach, local: bool = False) -> Resolution:
    """Who of two robots meeting head-on backs off (the rule above); raises ValueError if they do not meet."""
    if not head_on(a, b):
        raise ValueError(f"{a.robot} and {b.robot} do not meet head-on in {a.resource}")
    if not local and a.priority != b.priority:
        first, second = (a, b) if a.priority > b.priority else (b, a)
        return Resolution(first.robot, second.robot,
                          f"{first.robot}'s task comes first (priority {first.priority} to {second.priority})")
    if abs(a.way_back - b.way_back) > SAME_WAY_BACK:
        first, second = (a, b) if a.way_back > b.way_back else (b, a)
        return Resolution(first.robot, second.robot,
                          f"{second.robot} backs off less ({second.way_back:.1f} m to {first.way_back:.1f} m)",
                          local)
    first, second = sorted((a, b), key=lambda approach: approach.robot)
    return Resolution(first.robot, second.robot, f"as far to back off: {second.robot}'s name sorts later", local)


def local_give_way(me: Approach, other: Approach) -> Resolution:
    """The rule applied by `me` alone, the coordinator out of reach: priorities unknown, so equal."""
    resolution = resolve(me, other, local=True)
    return Resolution(resolution.goes, resolution.backs_off,
                      f"the coordinator cannot be reached: by the local rule, {resolution.reason}", True)
