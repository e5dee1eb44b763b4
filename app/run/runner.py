"""The tick loop: advance the clock, step the HAL, tick the tree, record the trace. Repeat.

One run of one mission. The loop stops when the root is no longer RUNNING or a limit is hit.
Whatever happens inside a tick (an exception, Ctrl-C), the robot is stopped before the
error goes any further.

Ctrl-C is a stop request (world/stop.py, set by the CLI's signal handler: app/cli/interrupt.py), not an
exception: work inside the tick notices it where it can stop (a clingo solve is cancelled, a dialog
policy solve gives up), and at the end of that tick the robot is stopped, the mission aborts
"interrupted", the tick is recorded and `run()` raises `Interrupted`.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import IO, Any

import numpy as np
import py_trees
from py_trees.common import Status

from app.run.blackboard_space import BlackboardSpace
from app.run.journal import Journal
from app.run.lifecycle import Lifecycle
from app.run.mission import Mission, building_of
from app.run.summary import Summary
from app.run.trace import Trace, TraceRecorder
from app.trees.builder import Built, build
from app.trees.skipped import SKIPPED
from hal.backends import BACKENDS
from hal.clock import Clock, SimClock
from hal.interfaces import Backend, Navigator, Pose2D, Robot
from perception.doors import see_doors
from skills.context import Context, Progress
from world.arrival import arrivals
from world.building import Building
from world.diagnostics import Diagnostic
from world.facts import atom, term, things
from world.knowledge import KnowledgeBase
from world.planner import Planner
from world.stop import StopRequest
from world.storage import data_dir

NEAR = 0.5  # metres: a robot starting this close to an object (the charger) knows it is near it
PLANNER_CONFLICTS = 200_000  # per planner call; the shipped missions need at most ~6000 (mail collection)


@dataclass
class RunResult:
    """How a run ended: lifecycle state, why, at which tick and time, and its trace if kept."""

    outcome: str
    reason: str
    ticks: int
    time: float
    trace: Trace | None

    @property
    def exit_code(self) -> int:
        return {"succeeded": 0, "partial": 3}.get(self.outcome, 1)


def knowledge_at(mission: Mission, building: Building, pose: Pose2D) -> KnowledgeBase:
    """What a robot at `pose` believes when the mission starts: the building, what the mission tells
    it, where it is, and the object it is near (the charger), if any."""
    here = building.nearest_location(pose)
    near = [t.name for t in things(building) if t.floor == pose.floor
            and math.hypot(t.pose.x - pose.x, t.pose.y - pose.y) <= NEAR]
    return mission.knowledge.knowledge_base(building, here, near[0] if near else None)


def out_of_reach(building: Building, navigator: Navigator) -> list[tuple[str, str]]:
    """(door, side) of every door but an elevator's whose approach point on that side the robot's
    navigation cannot drive to: told to the planner, so that it plans no way its navigation refuses."""
    elevator_doors = building.elevator_doors()
    return [(door.name, side) for door in building.doors.values() if door.name not in elevator_doors
            for side, at in sorted(door.approach.items()) if not navigator.can_reach(door.floor, at.x, at.y)]


class MissionAborted(Exception):
    """An exception inside a tick stopped the mission (the robot was stopped first)."""

    def __init__(self, result: RunResult, cause: BaseException):
        self.result = result
        self.cause = cause
        super().__init__(f"mission aborted at tick {result.ticks}: {type(cause).__name__}: {cause}")


class Interrupted(KeyboardInterrupt):
    """The run was stopped on request (Ctrl-C): the robot stopped, the mission aborted, the trace complete."""

    def __init__(self, result: RunResult):
        self.result = result
        super().__init__(f"interrupted at tick {result.ticks}")


def caused_by_interrupt(exc: BaseException) -> bool:
    """Whether `exc` is, or was raised because of, a KeyboardInterrupt (one that surfaced inside compiled
    code comes back as another error, e.g. numba's SystemError, with the interrupt as its cause)."""
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__  # type: ignore[assignment]
    return False


class Runner:
    """Runs one mission. `run()` ticks to the end; `tick()` advances one tick (tests, tools)."""

    def __init__(self, mission: Mission, trace_stream: IO[str] | None = None, keep_trace: bool = True,
                 trace: bool = True, clock: Clock | None = None, blackboard: dict[str, Any] | None = None,
                 gui: bool = False, timings: bool = False, data: Path | None = None,
                 progress: Progress | None = None, backend: Backend | None = None,
                 journal: Path | None = None, resume: Journal | None = None, stop: StopRequest | None = None,
                 btcpp: bool | None = None):
        """`stop`: a request that ends the run at the end of the tick it comes in (the CLI's Ctrl-C); `btcpp`:
        every control node ticks as BehaviorTree.CPP 4.8's (app/trees/build_btcpp.py), not py_trees'; by
        default a tree read from BT.CPP XML does (it was written for BT.CPP), a YAML tree does not."""
        self.stop = stop or StopRequest()
        self.blackboard_space = BlackboardSpace()  # this run's keys only, whatever else runs in the process
        self.blackboard_space.install()
        if resume is not None:  # where the robots were, and the faults still to come (app/run/journal.py)
            mission = replace(mission, robots=[replace(r, start=resume.pose(r.name) or r.start, placed="")
                                               for r in mission.robots],
                              world={**mission.world, "faults": resume.faults_still_to_come(
                                  mission.world.get("faults", []))})
        self.mission = mission
        self.recorder: TraceRecorder | None = None
        self._early: list[dict] = []  # events from before the trace exists (the backend starting up)
        self._tracing = trace
        self.summary = Summary()
        self._watchers: list[Callable[[dict], None]] = [self.summary.event]
        self.clock = clock or SimClock()
        self.context = Context(clock=self.clock, rng=np.random.default_rng(mission.seed), emit=self.emit,
                               data=data_dir(data), progress=progress or (lambda task, done, total: None),
                               stop=self.stop)
        building = building_of(mission)
        # `backend`: robots already running (a fleet's shared world); else the mission's hal: makes them.
        self.backend: Backend = backend or BACKENDS[mission.hal](
            building, [(r.name, r.start) for r in mission.robots], mission.seed, self.emit, gui, mission.world,
            mission.hal_options)
        if clock is None and hasattr(self.backend, "clock"):  # a real robot's time: wall or /clock
            self.clock = self.context.clock = self.backend.clock
        self.robots: list[Robot] = list(self.backend.robots)
        self._due: list[tuple[float, int, Callable[[], None]]] = []  # (when, order, action): schedule()
        self._order = itertools.count()
        for robot in self.robots:
            see_doors(robot, building)
        if mission.world.get("speech"):
            self._speak_and_listen(building)
        self.context.robot = self.robots[0] if self.robots else None
        self.context.building = building
        self._door_fluents = [(name, atom("open", term(name))) for name in sorted(building.doors)]
        self.context.actions = dict(mission.actions)
        self._know(mission, building, timings)
        self._journal_path = journal
        self.journal: Journal | None = None
        if journal is not None or resume is not None:
            self.journal = resume or Journal(str(Path(mission.file).resolve()), mission.seed, dict(mission.params),
                                             mission.building)
            if resume is not None:
                resume.resumed += 1
                resume.restore(self.context.knowledge, self.summary)
            self.context.checkpoint = self.checkpoint
        if btcpp is None:
            btcpp = mission.tree.file.partition("#")[0].endswith(".xml")
        self.built: Built = build(mission.tree.root, self.context, btcpp=btcpp)
        for key, value in (blackboard or {}).items():
            py_trees.blackboard.Blackboard.set(key if key.startswith("/") else "/" + key, value)
        self.root = self.built.root
        self.recorder = (TraceRecorder(self.built.nodes, trace_stream, keep_trace, self.blackboard_space.storage)
                         if trace else None)
        for robot in mission.robots:
            if robot.placed:
                self._early.append({"kind": "start", "robot": robot.name, "why": robot.placed})
        for event in self._early:
            self.emit(event)
        self._early.clear()
        self.lifecycle = Lifecycle(self.emit)
        self.ticks = 0
        self.lifecycle.start()
        if self.recorder is not None:
            self.recorder.header(
                self.tree_description(),
                mission=mission.name, seed=mission.seed, rate=mission.rate, hal=mission.hal,
                building=mission.building,
                robots=[r.name for r in mission.robots],
            )

    def _know(self, mission: Mission, building: Building, timings: bool) -> None:
        """The first robot's knowledge base and planner, from where it starts and what the mission tells it."""
        if not mission.robots:
            return
        start = mission.robots[0].start
        assert start is not None  # the mission loader places every robot
        self.context.knowledge = knowledge_at(mission, building, start)
        # On simulated time the planner's budget is solver conflicts, not wall time, so that a slow machine
        # gives the same plans (and the same trace); on a real robot a plan must come in time.
        conflicts = PLANNER_CONFLICTS if isinstance(self.clock, SimClock) else None
        navigator = self.robots[0].navigator
        self.context.planner = Planner(building, self.context.knowledge, emit=self.emit, timings=timings,
                                       conflicts=conflicts, out_of_reach=out_of_reach(building, navigator),
                                       arrivals=arrivals(building, navigator.can_reach), stop=self.stop)

    def unknown_names(self) -> list[Diagnostic]:
        """Goals written in the tree that name nothing in the building or the knowledge base, found
        before the first tick (so that a misspelt name is bad input, not a failed mission)."""
        planner = self.context.planner
        if planner is None:
            return []
        problems = []
        for spec in self.mission.tree.root.walk():
            goal = spec.args.get("goal")
            if isinstance(goal, str) and goal and (why := planner.unknown_names(goal)):
                problems.append(Diagnostic(spec.source.file, spec.source.line, spec.source.col,
                                           f"'{spec.kind}' {spec.path}: {why}"))
        return problems

    def tree_description(self) -> list[tuple[str, str, dict[str, Any]]]:
        """The tree's nodes as a trace describes them: (path, kind, the arguments written in the tree)."""
        return [(p, self.built.specs[p].kind, self.built.specs[p].args) for p, _ in self.built.nodes]

    def watch(self, callback: Callable[[dict], None]) -> None:
        """Have `callback` see every event of the run as it happens (a display, a log)."""
        self._watchers.append(callback)

    def _speak_and_listen(self, building: Building) -> None:
        """The whole audio loop (--speech): Festival speaks, pocketsphinx listens to what people answer."""
        from dialog.people_db import load_people
        from dialog.voice import speech_voice_for

        items = list(load_people().items)
        for robot in self.robots:
            robot.voice = speech_voice_for(robot.voice, building, items, self.schedule, self.emit)

    def schedule(self, delay: float, action: Callable[[], None]) -> None:
        """Run `action` on the first tick at least `delay` seconds of mission time from now."""
        heapq.heappush(self._due, (self.clock.now() + delay, next(self._order), action))

    def _run_due(self) -> None:
        now = self.clock.now()
        while self._due and self._due[0][0] <= now + 1e-9:
            heapq.heappop(self._due)[2]()

    def emit(self, event: dict) -> None:
        """Record an event of this run (from the HAL, the skills, the knowledge base): summary, trace."""
        for watcher in self._watchers:
            watcher(event)
        if self.recorder is not None:
            self.recorder.event(event)
        elif self._tracing:
            self._early.append(event)

    def stop_robots(self) -> None:
        for robot in self.robots:
            robot.stop()

    def tick(self) -> Status:
        """One tick: clock, HAL, tree, end-of-run check, trace. Stops the robots if anything raises."""
        if self.lifecycle.finished:
            raise RuntimeError(f"the mission has already {self.lifecycle.state}")
        dt = self.mission.dt
        self.blackboard_space.install()
        try:
            self.ticks += 1
            self.clock.advance(dt)
            self.backend.step(dt)
            self._run_due()
            if self.robots:
                self.summary.moved(self.robots[0].base.odometry().pose)
                if self.robots[0].navigator is not None:
                    self.summary.at(self.robots[0].navigator.pose())
            if self.lifecycle.state == "running" and not self.stop.requested:
                self.root.tick_once()
                if not self.stop.requested:  # a stop that came during the tree's tick outranks its status
                    self._conclude(self.root.status)
                if self.lifecycle.finished:
                    self.checkpoint()
            if self.stop.requested and not self.lifecycle.finished:
                self._halt()
                self.lifecycle.abort(reason=self.stop.why)
        except BaseException as exc:
            self._halt()
            interrupted = self.stop.requested or caused_by_interrupt(exc)
            self.lifecycle.abort(reason=(self.stop.why or "interrupted") if interrupted
                                 else f"{type(exc).__name__}: {exc}")
            self._record()
            if interrupted:
                raise Interrupted(self.result()) from exc
            raise
        self._record()
        return self.root.status

    def pause(self) -> None:
        """Hold the mission: the robots stop, time goes on, the tree is not ticked."""
        self.stop_robots()
        self.lifecycle.pause()

    def resume(self) -> None:
        self.lifecycle.resume()

    def _conclude(self, status: Status) -> None:
        limits = self.mission.limits
        if status == Status.SUCCESS:
            self.stop_robots()
            if self.context.shortfalls:
                self.lifecycle.succeed_partly(reason="; ".join(self.context.shortfalls))
            else:
                self.lifecycle.succeed()
        elif status == Status.FAILURE:
            self.stop_robots()
            self.lifecycle.fail(reason=self._why_failed())
        elif status is SKIPPED:  # BT.CPP's tick ends too: the root's pre-conditions said not to run it
            self.stop_robots()
            self.lifecycle.fail(reason="the tree's root was SKIPPED: nothing was done")
        elif self.ticks >= limits.ticks or self.clock.now() >= limits.seconds - 1e-9:
            self._halt()
            which = "ticks" if self.ticks >= limits.ticks else "seconds"
            self.lifecycle.fail(reason=f"limit reached: {which}")

    def checkpoint(self) -> None:
        """Write the journal, if this run keeps one: what it knows now, atomically (app/run/journal.py)."""
        if self.journal is None or self._journal_path is None:
            return
        world = getattr(self.backend, "world", None)
        poses = dict(world.robot_poses) if world is not None else {
            r.name: r.navigator.pose() for r in self.robots if r.navigator is not None}
        self.journal.record(self.clock.now(), self.context.knowledge, poses, self.summary)
        if self.lifecycle.finished:
            self.journal.outcome = self.lifecycle.state
        self.journal.save(self._journal_path)

    def _why_failed(self) -> str:
        """'tree failed', with the reason the deepest failed node gave, if any."""
        reasons = [node.feedback_message for _, node in self.built.nodes
                   if node.status == Status.FAILURE and node.feedback_message]
        return f"tree failed: {reasons[-1]}" if reasons else "tree failed"

    def _halt(self) -> None:
        """Stop the robots first, then whatever the tree still has running."""
        self.stop_robots()
        self.blackboard_space.install()  # the nodes stopping may write their ports: to this run's keys
        try:
            if self.root.status == Status.RUNNING:
                self.root.stop(Status.INVALID)
        finally:
            self.stop_robots()

    def _record(self) -> None:
        if self.recorder is not None:
            moving = [robot for robot in self.robots if robot.navigator is not None]
            self.recorder.record(self.ticks, self.clock.now(), {r.name: r.navigator.pose() for r in moving},
                                 {r.name: r.navigator.path() for r in moving}, self._believed_doors(),
                                 self.backend.people())

    def _believed_doors(self) -> dict[str, str]:
        """Each door open or closed as the first robot's knowledge base has it."""
        knowledge = self.context.knowledge
        if knowledge is None:
            return {}
        return {door: "open" if fluent in knowledge.state else "closed" for door, fluent in self._door_fluents}

    def run(self, after_tick: Callable[[], None] | None = None) -> RunResult:
        """Tick until the root finishes or a limit is hit (calling `after_tick` after each, e.g. to show
        progress). Raises MissionAborted on an exception, Interrupted on a stop request (or Ctrl-C)."""
        try:
            while not self.lifecycle.finished:
                self.tick()
                if after_tick is not None:
                    after_tick()
            if self.stop.requested and self.lifecycle.state == "aborted":
                raise Interrupted(self.result())
        except Interrupted:
            raise
        except KeyboardInterrupt:  # raised between ticks (a second Ctrl-C): one more tick records the abort
            self.stop.request()
            if not self.lifecycle.finished:
                self.tick()
            raise Interrupted(self.result()) from None
        except Exception as exc:
            raise MissionAborted(self.result(), exc) from exc
        finally:
            self.backend.close()
        return self.result()

    def report(self, result: RunResult, wall_seconds: float) -> dict[str, Any]:
        """What the run did as one JSON document: `bwi run --summary json`, and a sweep's row."""
        return {"mission": self.mission.name, "outcome": result.outcome, "reason": result.reason,
                "ticks": result.ticks, **self.summary.as_dict(result.time, wall_seconds)}

    def result(self) -> RunResult:
        trace = Trace(self.recorder.records) if self.recorder is not None and self.recorder.records else None
        return RunResult(self.lifecycle.state, self.lifecycle.reason, self.ticks, self.clock.now(), trace)
