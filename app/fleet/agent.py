"""One robot of the fleet (`bwi fleet robot --name r1`): it bids for the tasks it is called for (each
a mission of its catalogue, by name: app.fleet.catalogue), runs the missions it is given through the
normal runner, one after another, from where the last one left it, reports each task running, done
or failed (the reasons without paths), and publishes its state, and what its missions saw of a
visitor they guide (skills/guiding.py: the contract's `visitor`).

A task's mission runs in the agent's own simulated world (each mission a fresh world of its
building with the robot where it stopped, and its doors as the last mission left them), ticked as
fast as it can or at `pace` times real time. Orders are read between ticks, so an abort takes
effect at once (the robot is stopped, the task reported failed). An agent killed mid-task says
nothing more: its last will marks it offline and the coordinator gives its task to another robot.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from app.fleet import contract
from app.fleet.bidding import Estimate, goals_of, plan_cost, pose_of, task_cost
from app.fleet.catalogue import Catalogue, TaskError, tell
from app.fleet.contract import Message
from app.fleet.gate import Gate
from app.fleet.link import Link, Will
from app.fleet.passage import Passage
from app.run.mission import RobotSpec, building_of
from app.run.runner import Runner
from hal.clock import Pacer
from hal.interfaces import Backend, Pose2D
from world.resources import Resource, shared_resources

STATE_EVERY = 1.0  # seconds of mission time between the states a busy robot publishes


@dataclass
class Job:
    task: str
    mission: str
    params: dict[str, Any]


class Agent:
    def __init__(self, name: str, link: Link, start: Pose2D, pace: float = 0.0,
                 robot: Callable[[], Backend] | None = None, dt: float | None = None,
                 started: Callable[[Runner], None] = lambda runner: None, catalogue: Catalogue | None = None,
                 blocked: Callable[[], bool] = lambda: False, traffic: bool = False):
        """`robot`: the robot's backend for each mission when it lives in a world shared with others
        (`bwi fleet sim`), whose tick is `dt`; without it each mission makes its own world. `started`
        sees each mission's runner before its first tick (the shared world's view). `catalogue`: the
        missions it does (default: the shipped ones), read before it takes a task. `blocked`: whether
        its way is blocked now (said in its state, for the robots that share its world). `traffic`: its
        plans reserve the shared resources on their way with the coordinator (app.fleet.gate), and
        wait their turn."""
        self.name, self.link, self.pose, self.pace, self.blocked = name, link, start, pace, blocked
        self.states_sent = 0  # states published so far (a shared world waits until the others heard them)
        self.catalogue = catalogue if catalogue is not None else Catalogue.read(name)
        self.robot, self.dt, self.started = robot, dt, started
        self.jobs: deque[Job] = deque()  # assigned, not started
        self.job: Job | None = None
        self.runner: Runner | None = None
        self.elapsed = 0.0  # mission time of the tasks finished, so that the state's time keeps going
        self._stated = -STATE_EVERY
        self._pacer: Pacer | None = None
        self.passage = Passage(name, self.link.publish, self.time)  # its turns at shared resources
        self.traffic = traffic
        self._resources: dict[str, dict[str, Resource]] = {}
        # A world of its own: the doors as the last mission left them, elevators' aside (their cabs start
        # afresh). A door opened to let the robot in is still open when it leaves: closed again behind a
        # robot standing half a metre from it, it made the next mission's start unlike any building's.
        self._doors: dict[str, bool] = {}

    def time(self) -> float:
        """The robot's time: its missions' clocks, one after another."""
        return self.elapsed + (self.runner.clock.now() if self.runner is not None else 0.0)

    @staticmethod
    def listens(name: str) -> list[str]:
        """What a robot subscribes to: its orders and the answers to its reservations."""
        return [contract.topic("task", name), contract.topic("reservation", name)]

    @staticmethod
    def will(name: str) -> Will:
        return Will(contract.topic("connection", name), contract.write("connection", robot=name, state="offline"))

    # -- the loop --------------------------------------------------------------------------------

    def run(self, stop: threading.Event) -> None:
        self.come_online()
        while not stop.is_set():
            self.step(wait=0.1 if self.runner is None else None)

    def come_online(self) -> None:
        self.link.publish(contract.topic("connection", self.name),
                          contract.write("connection", robot=self.name, state="online"), retain=True)
        self.publish_state()

    def leave(self, why: str) -> None:
        """Fail the task under way (`why`), say the robot is offline, and close the link."""
        if self.runner is not None:
            self._end("failed", why)
        self.link.publish(contract.topic("connection", self.name),
                          contract.write("connection", robot=self.name, state="offline"), retain=True)
        self.link.close()  # once what it sent is acknowledged

    def step(self, wait: float | None = None) -> None:
        """Take in the orders that came, then one tick of the mission under way (or start the next)."""
        self.take_orders(wait)
        self.advance()

    def take_orders(self, wait: float | None = None) -> None:
        """Answer the messages that came (waiting up to `wait` seconds for the first)."""
        while (message := self.link.take(wait)) is not None:
            self.heard(message)
            wait = None

    def advance(self) -> None:
        """One tick of the mission under way, or start the next one."""
        if self.runner is None and self.jobs:
            self._start(self.jobs.popleft())
        if self.runner is not None:
            self._tick()

    @property
    def busy(self) -> bool:
        return self.runner is not None or bool(self.jobs)

    def heard(self, message: Message) -> None:
        if self.passage.heard(message) or message.kind != "task":
            return
        body = message.body
        order, task = body["order"], body["task"]
        if order == "call":
            estimate = self.estimate(body.get("mission", ""), body.get("params", {}))
            self.link.publish(contract.topic("bid", self.name),
                              contract.write("bid", robot=self.name, task=task, cost=estimate.cost,
                                             ahead=estimate.ahead if estimate.cost is not None else None,
                                             reason=estimate.reason or None))
        elif order == "assign":
            if task not in [j.task for j in self.jobs] and (self.job is None or self.job.task != task):
                self.jobs.append(Job(task, body.get("mission", ""), body.get("params", {})))
        elif order == "abort":
            self.jobs = deque(j for j in self.jobs if j.task != task)
            if self.job is not None and self.job.task == task:
                self._end("failed", body.get("reason") or "aborted by the coordinator")

    # -- bids ------------------------------------------------------------------------------------

    def estimate(self, mission: str, params: dict[str, Any]) -> Estimate:
        """The bid: from here when idle; else the cost to finish (and of what is queued) first."""
        pose, before = self.pose, 0.0
        pending = ([self.job] if self.job is not None else []) + list(self.jobs)
        for job in pending:
            ahead = self._cost_to_finish(job) if job is self.job else task_cost(self.catalogue, job.mission,
                                                                                   job.params, pose)
            if ahead.cost is None:
                break
            before += ahead.cost
            if ahead.ends is not None:
                pose = pose_of(building_of(self.catalogue.mission(job.mission, job.params)), ahead.ends)
        new = task_cost(self.catalogue, mission, params, pose)
        if new.cost is None:
            return new
        return Estimate(round(before + new.cost, 2), f"{before:.1f} s of work first" if before else "", new.ends,
                        round(before, 2))

    def _cost_to_finish(self, job: Job) -> Estimate:
        runner = self.runner
        if runner is None or runner.context.knowledge is None or runner.context.building is None:
            return task_cost(self.catalogue, job.mission, job.params, self.pose)
        return plan_cost(runner.context.building, runner.context.knowledge, goals_of(runner.mission))

    # -- missions --------------------------------------------------------------------------------

    def _start(self, job: Job) -> None:
        try:
            mission = self.catalogue.load(job.mission, job.params)  # only the robot given the task loads it
        except TaskError as exc:
            self._report(job.task, "failed", str(exc))
            return
        if self.dt is not None and abs(mission.dt - self.dt) > 1e-9:
            self._report(job.task, "failed", f"the mission ticks at {mission.rate:g} Hz and this robot's shared "
                                             f"world at {1 / self.dt:g} Hz")
            return
        mission.robots = [replace(mission.robots[0], name=self.name, start=self.pose) if mission.robots
                          else RobotSpec(self.name, self.pose)]
        if self.robot is None and self._doors:  # what the mission file says of a door comes first
            mission.world = {**mission.world, "doors": {**self._doors, **mission.world.get("doors", {})}}
        self.job, self.runner = job, Runner(mission, trace=False, backend=self.robot() if self.robot else None)
        building = self.runner.context.building
        if self.traffic and building is not None:
            priority = job.params.get("priority", 0)
            if building.name not in self._resources:  # measured once per building: corridors on the grid
                self._resources[building.name] = shared_resources(building)
            self.passage.emit = self.runner.emit
            self.runner.context.traffic = Gate(building, self.passage, self._resources[building.name],
                                               priority=int(priority) if isinstance(priority, (int, float)) else 0,
                                               task=job.task, emit=self.runner.emit,
                                               where=self.runner.robots[0].navigator.pose)
        self.runner.watch(self._saw)
        self.started(self.runner)
        self._pacer = Pacer(self.pace) if self.pace > 0 else None
        self._report(job.task, "running")
        self.publish_state()

    def _tick(self) -> None:
        runner = self.runner
        assert runner is not None
        try:
            runner.tick()
        except Exception as exc:  # the runner stopped the robot first
            self._end("failed", tell(f"{type(exc).__name__}: {exc}"))
            return
        if self._pacer is not None:
            self._pacer.wait(runner.clock.now())
        if runner.lifecycle.finished:
            result = runner.result()
            outcome = "done" if result.outcome == "succeeded" else "failed"
            self._end(outcome, "" if outcome == "done" else f"{result.outcome}: {result.reason}")
        elif runner.clock.now() - self._stated >= STATE_EVERY:
            self.publish_state()

    def _end(self, status: str, reason: str) -> None:
        runner, job = self.runner, self.job
        assert runner is not None and job is not None
        if not runner.lifecycle.finished:
            runner.stop_robots()
            runner.lifecycle.abort(reason=reason)
        if runner.robots and runner.robots[0].navigator is not None:
            self.pose = runner.robots[0].navigator.pose()
        world, building = getattr(runner.backend, "world", None), runner.context.building
        if self.robot is None and world is not None and building is not None:
            lifts = building.elevator_doors()
            self._doors = {door: is_open for door, is_open in world.door_open.items() if door not in lifts}
        self.elapsed += runner.clock.now()
        summary = {"ticks": runner.ticks, "time": round(runner.clock.now(), 1), "outcome": runner.lifecycle.state}
        runner.backend.close()
        for resource in list(self.passage.turns):  # the task is over: its turns are nobody's
            self.passage.release(resource)
        self.runner, self.job, self._stated = None, None, -STATE_EVERY
        self._report(job.task, status, reason, summary)
        self.publish_state()

    def _saw(self, event: dict) -> None:
        """What the mission saw of a visitor it guides (skills/guiding.py), told to the coordinator."""
        if event.get("kind") == "visitor" and event.get("visitor"):
            fields = {k: event[k] for k in ("visitor", "at", "event", "went") if k in event}
            self.link.publish(contract.topic("visitor", self.name), contract.write("visitor", robot=self.name,
                                                                                   **fields))

    def _report(self, task: str, status: str, reason: str = "", summary: dict | None = None) -> None:
        self.link.publish(contract.topic("report", self.name),
                          contract.write("report", robot=self.name, task=task, status=status, reason=reason or None,
                                         summary=summary))

    def publish_state(self) -> None:
        runner = self.runner
        pose, node, now = self.pose, None, self.elapsed
        if runner is not None:
            if runner.robots and runner.robots[0].navigator is not None:
                pose = runner.robots[0].navigator.pose()
            running = [path for path, n in runner.built.nodes if n.status.name == "RUNNING"]
            node = running[-1] if running else None
            now += runner.clock.now()
            self._stated = runner.clock.now()
        battery = runner.robots[0].battery.level() if runner is not None and runner.robots else None
        self.link.publish(contract.topic("state", self.name), contract.write(
            "state", robot=self.name, time=round(now, 2),
            pose={"x": round(pose.x, 3), "y": round(pose.y, 3), "theta": round(pose.theta, 3), "floor": pose.floor},
            battery=None if battery is None else max(0.0, min(1.0, float(battery) / 100)), busy=self.job is not None,
            task=self.job.task if self.job else None, node=node, blocked=self.blocked()), retain=True)
        self.states_sent += 1


def serve_robot(name: str, broker: str, password: str, start: Pose2D, stop: threading.Event,
                pace: float = 0.0, catalogue: Catalogue | None = None) -> None:
    """Be robot `name` of the fleet until `stop` is set, doing the missions of `catalogue` (default:
    the shipped ones). Raises LinkError when the broker refuses."""
    catalogue = catalogue if catalogue is not None else Catalogue.read(name)  # before it hears of any task
    link = Link(broker, name, password, Agent.listens(name), Agent.will(name)).connect()
    agent = Agent(name, link, start, pace, catalogue=catalogue)
    try:
        agent.run(stop)
    finally:
        agent.leave("the robot's agent was stopped")
