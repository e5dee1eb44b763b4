"""`bwi fleet sim`: several fleet robots in one simulated world, on one simulated clock.

Each robot is an `Agent` with its own MQTT link and credentials, exactly as `bwi fleet robot` (it
bids, runs the missions it wins through the normal runner on its own blackboard, reports, publishes
its state); what differs is that all of them live in one pybullet world, so they see each other in
their lidars and pass each other in corridors. Every tick the world is stepped once for all the
robots (physics, lidars, navigation), then each busy robot's tree is ticked. Orders are taken in
turn, one message per robot, so that every robot answers a call for bids before any answers the
next. A robot left with nothing to do drives back to where it started (its parking spot), so that
it does not stand in a doorway or on the spot the next robot's task leads to (one left in an
elevator's cab on another floor drives out to the landing: the car would wait for it); and it
gives way: an idle robot near a busy one whose way is blocked moves a few metres away from it (inside a
room, deeper in), waits, then parks again; of two busy robots that block each other, the one
whose name sorts later steps aside for a while (`Navigator.give_way`), its task going on. Each
robot decides this from its own pose and the states the others published over MQTT (each robot
hears the others' `state` topics: app.fleet.peers, app.fleet.giving_way), never from the
simulator's truth; every robot publishes its state every STATE_EVERY seconds of the shared clock and
as soon as its way becomes blocked or clear, and before each tick the world waits (up to HEAR_LIMIT
wall seconds) until every robot has heard every state sent, so that what a robot knew at a tick
does not depend on the machine's speed. The clock runs while any robot has work or is parking
(or always, `clock_runs_idle`, for tasks that arrive over time): otherwise when all are parked and
idle the world waits for orders, and simulated time stands still. The robots navigate as fleets
do (`hal.nav.floor_maps.FLEET_NAVIGATION`).

The world goes in rounds with the coordinator (`bwi fleet serve --sim-time`, app.fleet.rounds): a
step ends one when the world waits for orders (it did not tick), when a robot told the coordinator
something besides its state, and every ROUND_EVERY seconds (the coordinator's clock, so its windows,
move on these). Then every robot sends the world's `clock` after its messages, and the world waits
(ROUND_LIMIT wall seconds at most) until the coordinator says it has handled the round, so the
coordinator's windows are simulated seconds and its answers come at the same step at any machine
speed. A coordinator that does not answer in time (one on the wall clock) is not waited for again
until it answers.

Hooks, for what is built on the shared world (a bench's measurements, a reservation table):
`before_tick` and `after_tick` (callables of no argument, run around each tick of the world, the
robots' trees included) and `listeners` (each world event, as the view gets it).
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from app.fleet import contract
from app.fleet.agent import STATE_EVERY, Agent
from app.fleet.catalogue import Catalogue
from app.fleet.give_way_spot import off_doorway
from app.fleet.giving_way import Me, to_make_room_for
from app.fleet.link import Link
from app.fleet.making_room import MakingRoom, standing_by
from app.fleet.peers import Peers
from app.run.mission import start_pose
from app.run.runner import Runner
from app.run.trace import TraceRecorder
from app.view.live import Watched
from hal.clock import Pacer
from hal.interfaces import Pose2D
from hal.nav.costmap import static_costs
from hal.nav.floor_maps import FLEET_NAVIGATION
from hal.request import Request
from hal.sim import SimBackend, SimConfig
from hal.sim.robot import OneRobot
from world.building import Building

log = logging.getLogger("bwi.fleet")
DT = 0.1  # seconds per tick of the shared world: the missions' own rate (10 Hz) must match it
IDLE_WAIT = 0.05  # wall seconds between looks for orders while every robot is idle
APART = 1.0  # metres between the robots' starting spots
PARKED = 0.5  # metres from its starting spot where an idle robot counts as parked
HEAR_LIMIT = 5.0  # wall seconds to wait for the states sent to be heard (a broker that slow is broken)
ROUND_LIMIT = 10.0  # wall seconds to wait for the coordinator to handle a round
ROUND_EVERY = 0.5  # seconds of the world between its rounds with the coordinator, when nothing is said


def spread_out(building: Building, count: int, near: Pose2D | None = None) -> list[Pose2D]:
    """`count` starting poses in free space near `near` (default: where a robot starts, the charger),
    nearest first, at least APART metres from each other and with room around each robot."""
    near = near or start_pose(building)
    grid = building.floors[near.floor].grid
    static = static_costs(grid, FLEET_NAVIGATION.costmap)
    room = FLEET_NAVIGATION.costmap.robot_radius + 0.15
    row, col = grid.cell_of(near.x, near.y)
    region = static.regions[row, col] if 0 <= row < grid.rows and 0 <= col < grid.cols else 0
    rows, cols = np.nonzero((static.distance >= room) & ((static.regions == region) if region else True))
    xs, ys = grid.origin[0] + (cols + 0.5) * grid.resolution, grid.origin[1] + (rows + 0.5) * grid.resolution
    order = np.argsort(np.hypot(xs - near.x, ys - near.y), kind="stable")
    spots: list[Pose2D] = []
    # The spots by square of side APART: one nearer than APART to a place is in its square or a next one,
    # so a place is checked against a few spots, not all (asked for too many, it tried each free cell).
    squares: dict[tuple[int, int], list[Pose2D]] = {}
    for i in order:
        x, y = float(xs[i]), float(ys[i])
        sx, sy = math.floor(x / APART), math.floor(y / APART)
        if all(math.hypot(x - s.x, y - s.y) >= APART for dx in (-1, 0, 1) for dy in (-1, 0, 1)
               for s in squares.get((sx + dx, sy + dy), ())):
            spots.append(Pose2D(x, y, near.theta, near.floor))
            squares.setdefault((sx, sy), []).append(spots[-1])
            if len(spots) == count:
                return spots
    raise ValueError(f"no room for {count} robots near ({near.x:.1f}, {near.y:.1f}) on floor {near.floor}")


class FleetSim:
    """The robots `names` in one world of `building`, each connected to the broker as itself; in rounds with
    the coordinator (`rounds`), unless the caller's own coordinator keeps the world's time (a bench's)."""

    def __init__(self, building: Building, names: list[str], broker: str, passwords: dict[str, str],
                 seed: int = 0, pace: float = 0.0, clock_runs_idle: bool = False, rounds: bool = True):
        missing = [n for n in names if n not in passwords]
        if missing:
            raise ValueError(f"no credentials for {', '.join(missing)} (bwi fleet up --robots ... names them)")
        starts = spread_out(building, len(names))
        self._passing: dict | None = None  # the world's event being handed to the missions
        self.backend = SimBackend(building, list(zip(names, starts)), seed, self._event,
                                  SimConfig(navigation=FLEET_NAVIGATION))
        self.pacer = Pacer(pace) if pace > 0 else None
        self.now, self.ticks = 0.0, 0
        self.seed = seed
        self.recorder: TraceRecorder | None = None  # what a page is fed from, once `watched()`
        self.agents: dict[str, Agent] = {}
        self.robots = {robot.name: robot for robot in self.backend.robots}
        self.homes = dict(zip(names, starts))
        self.parking: dict[str, Request] = {}
        self.making_room = MakingRoom(self.backend.world.building, log=None)  # who gave way, till when: not parking
        self._doing: dict[str, str | None] = {}  # robot -> the task it was doing at the last tick
        self.clock_runs_idle = clock_runs_idle
        self.peers = {name: Peers(name) for name in names}  # what each robot heard of the others
        self._stated: dict[str, tuple[int, float, bool]] = {}  # robot -> (states sent, when, blocked) at the last
        self.before_tick: list[Callable[[], None]] = []
        self.after_tick: list[Callable[[], None]] = []
        self.listeners: list[Callable[[dict], None]] = []
        self._arrived = threading.Event()  # a message came on some robot's link (hear_states waits on it)
        self.rounds, self.round = rounds, 0  # whether it goes in rounds with the coordinator; how many so far
        self._told, self._round_at = 0, -math.inf  # at the last round: messages for the coordinator, the time
        self._answered: dict[str, int] = {}  # robot -> the last round the coordinator said it handled (on its link)
        self._coordinated: bool | None = None  # whether the coordinator keeps the world's time (None: not known)
        catalogue = Catalogue.read(names[0])  # the shipped missions, read once for all the robots
        for name, start in zip(names, starts):
            hears = [contract.topic("task", name), f"{contract.PREFIX}/+/state",  # the others' states (ACL)
                     contract.topic("round")]
            link = Link(broker, name, passwords[name], hears, Agent.will(name))
            link.arrived = self._arrived  # one event for all the links: set by whichever hears first
            link.connect()
            self.agents[name] = Agent(name, link, start, robot=lambda n=name: OneRobot(self.backend, n), dt=DT,
                                      started=lambda runner, n=name: self._started(n, runner),
                                      catalogue=replace(catalogue, robot=name),
                                      blocked=lambda n=name: self.robots[n].navigator.blocked)

    def watched(self) -> Watched:
        """The whole world for the web view: a trace of it (every robot's pose, path and scan, the doors,
        the people, the world's events, and each robot's mission: its tree, its nodes' statuses and its
        events) written tick by tick, in memory only."""
        self.recorder = TraceRecorder([], keep=False, storage={})
        self.recorder.header([], mission="fleet", seed=self.seed, rate=1 / DT, hal="sim",
                             building=self.backend.world.building.name, robots=list(self.agents), doors_from="world",
                             robot_trees=True)
        return Watched(self.recorder, self.backend.world.building, list(self.backend.robots), None,
                       lambda: self.ticks, lambda: ("stopped", "the fleet's simulation was stopped"))

    def _record(self) -> None:
        robots = self.backend.robots
        doors = {name: "open" if is_open else "closed" for name, is_open in self.backend.world.door_open.items()}
        assert self.recorder is not None
        self.recorder.record(self.ticks, round(self.now, 6), {r.name: r.navigator.pose() for r in robots},
                             {r.name: r.navigator.path() for r in robots}, doors, self.backend.people())

    def _event(self, event: dict) -> None:
        """The world's events to the runs they concern: a robot's to its mission, the rest to all."""
        if self.recorder is not None:
            self.recorder.event(event)
        for listener in self.listeners:
            listener(event)
        robot = event.get("robot")
        self._passing = event
        try:
            for name, agent in self.agents.items():
                if agent.runner is not None and robot in (None, name):
                    agent.runner.emit(event)
        finally:
            self._passing = None

    def _started(self, robot: str, runner: Runner) -> None:
        """A robot's mission begins: said at once (it may end in the tick it began), and the view records
        its tree and its events (the robot's name on each)."""
        self._say_task(robot, self.agents[robot])
        if self.recorder is None:
            return
        self.recorder.track(robot, runner.tree_description(), runner.built.nodes)
        runner.watch(lambda event: self._mission_event(robot, event))

    def _mission_event(self, robot: str, event: dict) -> None:
        if self.recorder is not None and event is not self._passing:  # the world's own are recorded already
            self.recorder.event(event if event.get("robot") else {**event, "robot": robot})

    def step(self) -> bool:
        """Take in orders and states; if any robot has work or is parking (or the clock runs idle), one
        tick of the world and of every busy robot's tree. Whether the world ticked."""
        self.take_messages()
        self.hear_states()
        self._give_way()
        self._park()
        if not self.clock_runs_idle and not self.parking and not any(agent.busy for agent in self.agents.values()):
            self.end_round(ticked=False)
            return False
        for hook in self.before_tick:
            hook()
        self.backend.step(DT)
        self.now += DT
        self.ticks += 1
        for name, agent in self.agents.items():
            agent.advance()
            self._say_task(name, agent)
        self._publish_states()
        for hook in self.after_tick:
            hook()
        if self.recorder is not None:
            self._record()
        self.end_round(ticked=True)
        if self.pacer is not None:
            self.pacer.wait(self.now)
        return True

    def end_round(self, ticked: bool) -> None:
        """If this step ends a round: each robot's clock (after all it sent), then, while the coordinator
        keeps the world's time, wait until it says it handled the round; what it answered comes before
        that, on each link."""
        told = sum(count for agent in self.agents.values() for topic, count in agent.link.sent.items()
                   if topic.rsplit("/", 1)[-1] not in ("state", "clock"))
        if not self.rounds or ticked and told == self._told and self.now - self._round_at < ROUND_EVERY - 1e-9:
            return
        self._told, self._round_at = told, self.now
        number, world = self.round, list(self.agents)
        for name, agent in self.agents.items():
            agent.link.publish(contract.topic("clock", name), contract.write(
                "clock", robot=name, round=number, time=round(self.now, 6), world=world))
        self.round += 1
        deadline = time.monotonic() + ROUND_LIMIT
        while self._coordinated is not False:
            self._arrived.clear()  # before taking: what comes after is seen by the wait below
            self.take_messages()
            if all(self._answered.get(name, -1) >= number for name in self.agents):
                self._coordinated = True
                return
            if not self._arrived.wait(max(0.0, deadline - time.monotonic())):
                log.warning("the coordinator did not answer the world's round %d within %.0f s (is it bwi fleet "
                            "serve --sim-time?): the world goes on without waiting for it", number, ROUND_LIMIT)
                self._coordinated = False

    def take_messages(self, wait: float | None = None) -> bool:
        """Every message that came for the robots: the others' states to what each robot knows of them,
        orders to its agent (waiting up to `wait` wall seconds for a first one). Whether any came."""
        heard, any_heard = True, False
        while heard:
            heard = False
            for name, agent in self.agents.items():
                message = agent.link.take(wait)
                wait = None
                if message is None:
                    continue
                if message.kind == "state":
                    self.peers[name].heard(message.body, self.now)
                elif message.kind == "round":
                    self._answered[name] = message.body["round"]
                    if self._coordinated is False:  # it answers again: it is waited for again
                        self._coordinated = None
                else:
                    agent.heard(message)
                heard = any_heard = True
        return any_heard

    def hear_states(self) -> None:
        """Wait until every robot has heard every state the others sent (HEAR_LIMIT at most). It sleeps
        until a message comes (the links share one event, set by paho's threads), so the wait is one
        broker round trip, not a poll."""
        deadline = time.monotonic() + HEAR_LIMIT
        while True:
            self._arrived.clear()  # before taking: what comes after is seen by the wait below
            self.take_messages()
            if not self._unheard():
                return
            if not self._arrived.wait(max(0.0, deadline - time.monotonic())):
                log.warning("states sent were not all heard within %.0f s: going on without them", HEAR_LIMIT)
                return

    def _unheard(self) -> bool:
        """Whether some robot has not yet heard a state another sent."""
        return any(self.peers[name].heard_count[other] < sender.states_sent
                   for name in self.agents for other, sender in self.agents.items() if other != name)

    def _publish_states(self) -> None:
        """Each robot's state every STATE_EVERY seconds of the shared clock, busy or not, and at once when
        its way becomes blocked or clear (the others give way from these)."""
        for name, agent in self.agents.items():
            blocked = self.robots[name].navigator.blocked
            sent, at, said = self._stated.get(name, (-1, -math.inf, False))
            if agent.states_sent != sent:  # it published this tick (its mission's own state)
                sent, at, said = agent.states_sent, self.now, blocked
            if self.now - at >= STATE_EVERY - 1e-9 or blocked != said:
                agent.publish_state()
                sent, at, said = agent.states_sent, self.now, blocked
            self._stated[name] = (sent, at, said)

    def _say_task(self, name: str, agent: Agent) -> None:
        """An event when a robot starts a task or ends one (for the page's log; the board has the rest)."""
        doing = agent.job.task if agent.job is not None else None
        before = self._doing.get(name)
        if doing != before:
            if before is not None:
                self.backend.world.emit({"kind": "fleet", "robot": name, "event": "ended task", "task": before})
            if doing is not None:
                self.backend.world.emit({"kind": "fleet", "robot": name, "event": "started task", "task": doing})
            self._doing[name] = doing

    def _park(self) -> None:
        """Send robots that have just become idle home (on another floor: out of any door's way); note
        where parking ones are, for their bids."""
        for name, agent in self.agents.items():
            navigator = self.robots[name].navigator
            request = self.parking.get(name)
            if agent.busy:
                self.parking.pop(name, None)  # its mission's navigation has taken over
                continue
            if request is not None:
                agent.pose = navigator.pose()
                if not request.pending:
                    del self.parking[name]
                    agent.publish_state()
                continue
            if self.making_room.away(name, self.now):
                continue  # it gave way: it waits where it went
            home, here = self.homes[name], navigator.pose()
            if agent.runner is not None:
                continue
            # a mission ended in a cab (the car would wait for it forever), or on another floor (it waits there)
            spot = self._lobby_out_of(here) or (home if here.floor == home.floor else off_doorway(
                self.backend.world.building, here, standing_by(self.peers[name], "", here.floor)))
            if spot is not None and math.hypot(here.x - spot.x, here.y - spot.y) > PARKED:
                self.parking[name] = navigator.go_to(spot)

    def _lobby_out_of(self, here: Pose2D) -> Pose2D | None:
        """Where an idle robot in an elevator's cab (at `here`) goes: the landing outside its door on this
        floor (None when it is in no cab). Left in the cab or its doorway, it holds the car (hal.sim.elevators)."""
        b = self.backend.world.building
        at = b.location_at(here.x, here.y, here.floor)
        for elevator in b.elevators.values():
            stop = elevator.stops.get(here.floor)
            if stop is None or at != stop.location:
                continue
            door = b.doors[stop.door]
            landing = next((side for side in door.approach if side != stop.location), None)
            if landing is not None:
                p = door.approach[landing]
                return Pose2D(p.x, p.y, p.theta, here.floor)
        return None

    def _give_way(self) -> None:
        """Each robot that should make room for another, by what it heard of it, moves away from it; a busy
        one blocked by a person steps aside for them (MakingRoom.for_people)."""
        for name, agent in self.agents.items():
            navigator = self.robots[name].navigator
            me = Me(name, navigator.pose(), agent.busy, navigator.blocked, self.making_room.away(name, self.now),
                    standing=agent.busy and navigator.goal is None)
            for seen in to_make_room_for(me, self.peers[name], self.now, self.making_room.in_cab):
                step = self.making_room.steps_aside(name, navigator, agent.busy, seen.robot, seen.pose, self.now,
                                                    "local", taken=standing_by(self.peers[name], seen.robot,
                                                                               me.pose.floor))
                if step is not None:
                    if step.drive is not None:
                        self.parking[name] = step.drive
                    self.backend.world.emit({"kind": "fleet", "robot": name, "event": "gives way", "to": seen.robot})
                    break
            else:
                if self.making_room.for_people(name, navigator, agent.busy, self.peers[name], self.now) is not None:
                    self.backend.world.emit({"kind": "fleet", "robot": name, "event": "gives way", "to": "a person"})

    def run(self, stop: threading.Event, after_tick: Callable[[], None] = lambda: None) -> None:
        """Until `stop` is set; `after_tick` after each tick of the world (the view's)."""
        for agent in self.agents.values():
            agent.come_online()
        try:
            while not stop.is_set():
                if self.step():
                    after_tick()
                else:
                    time.sleep(IDLE_WAIT)  # waiting for orders from the network, not for simulated time
        finally:
            self.close()

    def close(self) -> None:
        for agent in self.agents.values():
            agent.leave("the fleet's simulation was stopped")
        self.backend.close()
