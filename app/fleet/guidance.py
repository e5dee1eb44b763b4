"""Which robots stand where to guide a visitor (Khandelwal et al. 2015, "Multi-robot human guidance
using topological graphs"): the visitor's way on the floor's walkways (world.walkways), its decision
points, and the robots sent to stand at some of them, each showing the way on.

The objective is the paper's: expected visitor seconds to the goal + `weight` x robot seconds
diverted from their tasks. The planner does not know the visitor's own pace or how easily they go
wrong: it assumes a nominal visitor (VISITOR_SPEED; a wrong turn with probability P_WRONG_SHOWN where
a robot shows the way, P_WRONG_ALONE where none does, after ASK_SECONDS asking or reading signs).

- At a decision point with nobody there the visitor loses ASK_SECONDS, and for each wrong turn
  (P_WRONG_ALONE/(1 - P_WRONG_ALONE) expected) its detour (into a wrong way on and back, averaged
  over them) and asking again; with a robot there, P_WRONG_SHOWN/(1 - P_WRONG_SHOWN) detours. A
  robot there saves the difference. (The nominal chances are the middle of the simulated visitors'.)
- It costs its travel there, its wait for the visitor, LINGER seconds, and its way back to its task.
- A robot that cannot be there (within NEAR metres of the point) before the visitor (at the nominal
  pace) is no use there. A visitor
  who has just asked (at the entrance) may be asked to wait a while (HOLDS) for robots to get to
  their points: the wait counts in the visitor's time, and the cheapest plan of all the waits wins.
- Assignment is greedy (the paper's problem is an MDP; greedy is our simplification): of every pair
  (robot, decision point) the one with the largest gain (seconds saved - weight x seconds diverted),
  while any gain is positive; a robot stands at one point at most; of equal gains, fewer diverted
  seconds first, then names. Re-planning after a wrong turn is the same from where the visitor is.
- `escort`: one robot walks with the visitor, at the slower of their paces (no wrong turns): the
  robot with the least visitor seconds + weight x diverted seconds, fetching the visitor first.
  `best` takes the cheaper of standing robots and an escort, by the same objective.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from world.facts import NOMINAL_SPEED
from world.walkways import Point, Walkways

ROBOT_SPEED = NOMINAL_SPEED  # m/s, as the planner's own costs count a robot's driving
VISITOR_SPEED = 1.1  # m/s, a nominal walking pace
P_WRONG_SHOWN = 0.15  # a nominal visitor's chance of a wrong turn where a robot shows the way
P_WRONG_ALONE = 0.5  # ... where nobody does
ASK_SECONDS = 15.0  # seconds a visitor stops to ask or read the signs where nobody shows the way
LINGER = 20.0  # seconds a robot stays after the visitor has passed (back from a wrong turn, it shows them again)
HOLDS = (0.0, 15.0, 30.0, 45.0, 60.0, 90.0)  # seconds a visitor who has just asked may be asked to wait
NEAR = 3.0  # metres: a robot this near the visitor at its point shows them the way (it need not stand on it)
WEIGHT = 0.25  # visitor seconds a robot's second diverted is worth (the paper's trade-off)


@dataclass(frozen=True)
class Robot:
    """A robot the planner may send: where it is (location, point) and where its task is (`home`)."""

    name: str
    at: str
    point: Point
    home: str


@dataclass(frozen=True)
class Stand:
    """A robot sent to stand at decision point `at`, where the visitor comes in from `entered_from`,
    to show them on to `toward`; the planner's estimates (seconds from the plan)."""

    robot: str
    at: str
    entered_from: str | None
    toward: str
    point: Point
    arrive: float
    visitor_eta: float
    diverted: float
    saves: float


@dataclass(frozen=True)
class Plan:
    """The way from where the visitor is, its decision points, who stands where (or who escorts)."""

    goal: str
    way: list[str]
    decisions: list[str]
    stands: list[Stand]
    escort: str | None
    visitor_time: float  # estimated seconds to the goal
    diverted: float  # estimated robot seconds diverted
    hold: float = 0.0  # seconds the visitor is asked to wait where they are first (a robot is on its way)

    def cost(self, weight: float = WEIGHT) -> float:
        return self.visitor_time + weight * self.diverted

    def stand_of(self, robot: str) -> Stand | None:
        return next((s for s in self.stands if s.robot == robot), None)


def travel(walkways: Walkways, start: str, point: Point, to: str, to_point: Point) -> float:
    """Metres from `point` in location `start` to `to_point` in location `to`, along the walkways."""
    if start == to:
        return math.dist(point, to_point)
    way = walkways.way(start, to)
    links = [walkways.link(a, b) for a, b in zip(way, way[1:])]
    pts = [point, *links, to_point]
    return sum(math.dist(a, b) for a, b in zip(pts, pts[1:]))


def detour(walkways: Walkways, at: str, entered_from: str | None, toward: str) -> float:
    """Visitor seconds a wrong turn at `at` costs: into a wrong way on and back, averaged over them."""
    came = walkways.link(at, entered_from) if entered_from else walkways.centres[at]
    wrong = [n for n in walkways.ways_on(at) if n not in (toward, entered_from)]
    if not wrong:
        return 0.0
    metres = [2 * (math.dist(came, walkways.link(at, n)) + math.dist(walkways.link(n, at), walkways.centres[n]))
              for n in wrong]
    return sum(metres) / len(metres) / VISITOR_SPEED


def alone(walkways: Walkways, at: str, entered_from: str | None, toward: str) -> float:
    """Expected visitor seconds lost at decision point `at` with nobody there: they ask, and each wrong
    turn (P_WRONG_ALONE, again and again) costs its detour and asking again where they went."""
    turns = P_WRONG_ALONE / (1 - P_WRONG_ALONE)  # expected wrong turns before the right one
    return ASK_SECONDS + turns * (detour(walkways, at, entered_from, toward) + ASK_SECONDS)


def shown(walkways: Walkways, at: str, entered_from: str | None, toward: str) -> float:
    """Expected visitor seconds lost at `at` with a robot showing the way (it shows them again)."""
    return P_WRONG_SHOWN / (1 - P_WRONG_SHOWN) * detour(walkways, at, entered_from, toward)


def _etas(walkways: Walkways, way: list[str], came_from: str | None) -> list[float]:
    """Nominal seconds until the visitor comes into each location of `way` (0 for where it is)."""
    pts = walkways.points(way, came_from)  # pts[k]: where the visitor comes into way[k] (k >= 1)
    out, metres = [0.0], 0.0
    for k in range(1, len(way)):
        metres += math.dist(pts[k - 1], pts[k])
        out.append(metres / VISITOR_SPEED)
    return out


def plan(walkways: Walkways, at: str, came_from: str | None, goal: str, robots: list[Robot],
         weight: float = WEIGHT, holds: tuple[float, ...] = (0.0,)) -> Plan:
    """Robots to stand at the decision points of the visitor's way from `at` (entered from
    `came_from`) to `goal`, chosen greedily (see above), for each wait of `holds` the visitor may be
    asked to wait where they are; the cheapest plan."""
    options = [_plan(walkways, at, came_from, goal, robots, weight, hold) for hold in holds]
    return min(options, key=lambda p: (round(p.cost(weight), 6), p.hold))


def _plan(walkways: Walkways, at: str, came_from: str | None, goal: str, robots: list[Robot],
          weight: float, hold: float) -> Plan:
    way = walkways.way(at, goal, came_from)
    decisions = walkways.decision_points(way)
    etas = [hold + eta for eta in _etas(walkways, way, came_from)]
    walk = hold + walkways.length(way, came_from) / VISITOR_SPEED
    candidates: list[tuple[float, float, str, int, Stand]] = []
    for d in decisions:
        i = way.index(d)
        entered = came_from if i == 0 else way[i - 1]
        point = walkways.link(d, entered) if entered else walkways.centres[d]
        saves = alone(walkways, d, entered, way[i + 1]) - shown(walkways, d, entered, way[i + 1])
        for robot in robots:
            there = max(0.0, travel(walkways, robot.at, robot.point, d, point) - NEAR) / ROBOT_SPEED
            if there > etas[i]:
                continue  # it would come after the visitor has passed
            back = travel(walkways, d, point, robot.home, walkways.centres[robot.home]) / ROBOT_SPEED
            diverted = there + (etas[i] - there) + LINGER + back
            stand = Stand(robot.name, d, entered, way[i + 1], point, round(there, 2), round(etas[i], 2),
                          round(diverted, 2), round(saves, 2))
            candidates.append((saves - weight * diverted, diverted, robot.name, i, stand))
    stands: list[Stand] = []
    used_robots: set[str] = set()
    used_points: set[str] = set()
    for gain, _, name, _, stand in sorted(candidates, key=lambda c: (-c[0], c[1], c[2], c[3])):
        if gain <= 0:
            break
        if name in used_robots or stand.at in used_points:
            continue
        stands.append(stand)
        used_robots.add(name)
        used_points.add(stand.at)
    stands.sort(key=lambda s: way.index(s.at))
    guided = {s.at for s in stands}
    expected = walk + sum(alone(walkways, d, *_around(way, d, came_from)) for d in decisions if d not in guided) \
        + sum(shown(walkways, s.at, s.entered_from, s.toward) for s in stands)
    return Plan(goal, way, decisions, stands, None, round(expected, 2), round(sum(s.diverted for s in stands), 2),
                hold)


def _around(way: list[str], d: str, came_from: str | None) -> tuple[str | None, str]:
    i = way.index(d)
    return (came_from if i == 0 else way[i - 1]), way[i + 1]


def plan_escort(walkways: Walkways, at: str, came_from: str | None, goal: str, robots: list[Robot],
                weight: float = WEIGHT) -> Plan:
    """One robot to fetch the visitor and walk with them to `goal` (the cheapest by the objective)."""
    if not robots:
        raise ValueError("no robot to escort the visitor")
    way = walkways.way(at, goal, came_from)
    here = walkways.link(at, came_from) if came_from else walkways.centres[at]
    walk = walkways.length(way, came_from) / min(VISITOR_SPEED, ROBOT_SPEED)
    best: Plan | None = None
    for robot in sorted(robots, key=lambda r: r.name):
        fetch = travel(walkways, robot.at, robot.point, at, here) / ROBOT_SPEED
        back = walkways.length(walkways.way(goal, robot.home)) / ROBOT_SPEED if goal != robot.home else 0.0
        option = Plan(goal, way, walkways.decision_points(way), [], robot.name, round(fetch + walk, 2),
                      round(fetch + walk + back, 2))
        if best is None or option.cost(weight) < best.cost(weight) - 1e-9:
            best = option
    assert best is not None
    return best


def best(walkways: Walkways, at: str, goal: str, robots: list[Robot], weight: float = WEIGHT) -> Plan:
    """For a visitor asking at `at`: robots standing along the way (the visitor may wait, HOLDS) or one
    escorting them, whichever costs less by the objective (as the planner estimates both)."""
    standing = plan(walkways, at, None, goal, robots, weight, HOLDS)
    if not robots:
        return standing
    escorted = plan_escort(walkways, at, None, goal, robots, weight)
    return escorted if escorted.cost(weight) < standing.cost(weight) else standing


ARROWS = {"straight on": "↑", "left": "←", "right": "→", "back": "↓"}


def direction(walkways: Walkways, at: str, entered_from: str | None, toward: str) -> str:
    """Which way `toward` is for someone who came into `at` from `entered_from`: straight on, left,
    right or back (the map's y axis points up: left is counterclockwise)."""
    to = walkways.link(at, toward)
    if entered_from is None:
        came = walkways.centres[at]
        heading = None
    else:
        came = walkways.link(at, entered_from)
        before = walkways.centres[entered_from]
        heading = math.atan2(came[1] - before[1], came[0] - before[0])
    bearing = math.atan2(to[1] - came[1], to[0] - came[0])
    if heading is None:
        return "straight on"
    turn = (bearing - heading + math.pi) % (2 * math.pi) - math.pi
    if abs(turn) <= math.pi / 4:
        return "straight on"
    if abs(turn) >= 3 * math.pi / 4:
        return "back"
    return "left" if turn > 0 else "right"


def words(walkways: Walkways, stand: Stand, goal: str) -> tuple[str, str]:
    """What the robot at `stand` shows (an arrow and the words) and says to the visitor."""
    way = direction(walkways, stand.at, stand.entered_from, stand.toward)
    said = f"{goal}: {way}, through {stand.toward}" if stand.toward != goal else f"{goal} is {way}"
    return f"{ARROWS[way]} {said}", said
