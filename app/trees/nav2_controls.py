"""Nav2's control nodes (nav2_behavior_tree/plugins/control and decorator) on py_trees, tick for tick
as their C++ does: RecoveryNode, PipelineSequence, RoundRobin, and the decorators that tick their
child only now and then: RateController (mission clock), DistanceController (distance the robot's
localization says it travelled), SpeedController (a rate that follows the robot's speed) and
GoalUpdatedController (when the blackboard's `goal` changed).

BT.CPP halts only a RUNNING child; a finished one keeps its place (RoundRobin's turn, a decorator's
timer) until its parent starts afresh. `halt` below is that.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import py_trees
from py_trees.common import Status

from app.trees.decorators import start_afresh
from hal.clock import Clock
from hal.interfaces import Pose2D

Behaviour = py_trees.behaviour.Behaviour


def halt(child: Behaviour) -> None:
    """BT.CPP's haltChild: stop it if it is running."""
    if child.status == Status.RUNNING:
        child.stop(Status.INVALID)


class RecoveryNode(py_trees.composites.Composite):
    """Tick the first child; when it fails, tick the second (the recovery) and, if that succeeds, the
    first again, up to `number_of_retries` recoveries. SUCCESS when the first succeeds; FAILURE when
    the recovery fails or the retries are spent (Nav2's RecoveryNode, two children)."""

    def __init__(self, name: str, children: list[Behaviour], number_of_retries: int):
        super().__init__(name, children=children)
        self.number_of_retries = number_of_retries
        self.index, self.retries = 0, 0

    def tick(self) -> Iterator[Behaviour]:
        if self.status != Status.RUNNING:
            start_afresh(self)
            self.index, self.retries = 0, 0
        while self.index < 2 and self.retries <= self.number_of_retries:
            child = self.children[self.index]
            self.current_child = child
            yield from child.tick()
            status = child.status
            if status == Status.RUNNING:
                self.status = Status.RUNNING
                yield self
                return
            if self.index == 0 and status == Status.SUCCESS:
                halt(self.children[1])
                break
            if self.index == 0:
                if self.retries >= self.number_of_retries:
                    break
                self.index = 1
            elif status == Status.SUCCESS:
                halt(child)
                self.retries, self.index = self.retries + 1, 0
            else:
                break
        outcome = Status.SUCCESS if self.index == 0 and self.children[0].status == Status.SUCCESS else Status.FAILURE
        self.index, self.retries = 0, 0
        self.stop(outcome)
        yield self

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            self.index, self.retries = 0, 0


class PipelineSequence(py_trees.composites.Composite):
    """Tick every child from the first each tick, up to the furthest one RUNNING so far: earlier children
    are ticked again while later ones run (Nav2's PipelineSequence). FAILURE of any fails it."""

    def __init__(self, name: str, children: list[Behaviour]):
        super().__init__(name, children=children)
        self.last = 0

    def tick(self) -> Iterator[Behaviour]:
        if self.status != Status.RUNNING:
            start_afresh(self)
            self.last = 0
        for i, child in enumerate(self.children):
            self.current_child = child
            yield from child.tick()
            if child.status == Status.FAILURE:
                break
            if child.status == Status.RUNNING and i >= self.last:
                self.last = i
                self.status = Status.RUNNING
                yield self
                return
        outcome = Status.FAILURE if self.current_child.status == Status.FAILURE else Status.SUCCESS
        for child in self.children:
            halt(child)
        self.last = 0
        self.stop(outcome)
        yield self

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            self.last = 0


class RoundRobin(py_trees.composites.Composite):
    """Tick the children in turn, one per run, starting where the last run left off: SUCCESS with the first
    that succeeds (the next run starts with the one after it). Without `wrap_around` (Nav2's default), once
    the last child has finished, succeeded or not, FAILURE, and the next run starts again at the first:
    each recovery is tried once. With it, on from the first after the last, until each has failed once."""

    def __init__(self, name: str, children: list[Behaviour], wrap_around: bool):
        super().__init__(name, children=children)
        self.wrap_around = wrap_around
        self.index, self.failed = 0, 0

    def tick(self) -> Iterator[Behaviour]:
        n = len(self.children)
        while self.failed < n:
            child = self.children[self.index]
            self.current_child = child
            yield from child.tick()
            status = child.status
            if status == Status.RUNNING:
                self.status = Status.RUNNING
                yield self
                return
            self.index += 1
            if self.index == n and not self.wrap_around:
                break  # Nav2: "exit early if wrap around is disabled and we've reached the end"
            self.index %= n
            if status == Status.SUCCESS:
                self.failed = 0
                for other in self.children:
                    halt(other)
                self.stop(Status.SUCCESS)
                yield self
                return
            self.failed += 1
        self.index, self.failed = 0, 0
        self.stop(Status.FAILURE)
        yield self

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.status == Status.RUNNING:  # halted while running
            self.index, self.failed = 0, 0


class Throttle(py_trees.decorators.Decorator):
    """A decorator that ticks its child the first time, while it runs, and when `due()`; RUNNING in
    between (Nav2's rate, distance and speed controllers). Starting afresh is `begin()`."""

    def begin(self) -> None:
        raise NotImplementedError

    def due(self) -> bool:
        raise NotImplementedError

    def ticked(self, status: Status) -> None:
        """After the child was ticked (and returned `status`)."""

    def tick(self) -> Iterator[Behaviour]:
        if self.status == Status.INVALID:
            self.begin()
            self.first = True
        if self.first or self.decorated.status == Status.RUNNING or self.due():
            self.first = False
            yield from self.decorated.tick()
            status = self.decorated.status
            self.ticked(status)
            self.status = status
        else:
            self.status = Status.RUNNING
        yield self

    def update(self) -> Status:
        return self.decorated.status


class RateController(Throttle):
    """Tick the child at most `hz` times a second of mission time (the period counted from its last SUCCESS)."""

    def __init__(self, name: str, child: Behaviour, hz: float, clock: Clock):
        super().__init__(name=name, child=child)
        self.period, self.clock, self.start, self.first = 1.0 / hz, clock, 0.0, True

    def begin(self) -> None:
        self.start = self.clock.now()

    def due(self) -> bool:
        return self.clock.now() - self.start >= self.period - 1e-9

    def ticked(self, status: Status) -> None:
        if status == Status.SUCCESS:
            self.start = self.clock.now()


class DistanceController(Throttle):
    """Tick the child each time the robot has travelled `distance` metres (straight line) since its last SUCCESS."""

    def __init__(self, name: str, child: Behaviour, distance: float, pose: Callable[[], Pose2D]):
        super().__init__(name=name, child=child)
        self.distance, self.pose, self.first = distance, pose, True
        self.start: Pose2D | None = None

    def begin(self) -> None:
        self.start = self.pose()

    def due(self) -> bool:
        assert self.start is not None
        return self.start.distance_to(self.pose()) >= self.distance

    def ticked(self, status: Status) -> None:
        if status == Status.SUCCESS:
            self.start = self.pose()


def goal_now() -> tuple[object, object]:
    """The blackboard's `goal` and `goals` (Nav2's getInputOrBlackboard for these controllers)."""
    storage = py_trees.blackboard.Blackboard.storage
    return storage.get("/goal"), storage.get("/goals")


class SpeedController(Throttle):
    """Tick the child at a rate from `min_rate` to `max_rate` as the robot's speed goes from `min_speed`
    to `max_speed`; at `max_rate` again, at once, when the goal changes."""

    def __init__(self, name: str, child: Behaviour, rates: tuple[float, float], speeds: tuple[float, float],
                 clock: Clock, speed: Callable[[], float]):
        super().__init__(name=name, child=child)
        self.rates, self.speeds, self.clock, self.speed = rates, speeds, clock, speed
        self.period, self.start, self.first, self.goal = 1.0 / rates[1], 0.0, True, goal_now()

    def begin(self) -> None:
        self.goal, self.period, self.start = goal_now(), 1.0 / self.rates[1], self.clock.now()

    def due(self) -> bool:
        if goal_now() != self.goal:
            self.goal, self.period, self.start = goal_now(), 1.0 / self.rates[1], self.clock.now()
            return True
        if self.clock.now() - self.start < self.period - 1e-9:
            return False
        (low, high), (slow, fast) = self.rates, self.speeds
        share = (abs(self.speed()) - slow) / (fast - slow) if fast > slow else 1.0
        self.period = 1.0 / (low + (high - low) * min(max(share, 0.0), 1.0))
        self.start = self.clock.now()
        return True


class GoalUpdatedController(Throttle):
    """Tick the child the first time, while it runs, and when the blackboard's `goal` (or `goals`) changed."""

    def __init__(self, name: str, child: Behaviour):
        super().__init__(name=name, child=child)
        self.first, self.goal = True, goal_now()

    def begin(self) -> None:
        self.goal = goal_now()

    def due(self) -> bool:
        if goal_now() == self.goal:
            return False
        self.goal = goal_now()
        return True


class GoalUpdater(py_trees.decorators.Decorator):
    """Write the goal to tick the child with, then tick it (Nav2's GoalUpdater). Nav2 takes a newer goal
    from a ROS topic; here no one sends one, so `output_goal` is `input_goal` (and goals alike)."""

    def __init__(self, name: str, child: Behaviour, copies: list[tuple[str, str]]):
        super().__init__(name=name, child=child)
        self.copies = copies  # (from key, to key)

    def tick(self) -> Iterator[Behaviour]:
        storage = py_trees.blackboard.Blackboard.storage
        for source, target in self.copies:
            if source in storage:
                storage[target] = storage[source]
        yield from super().tick()

    def update(self) -> Status:
        return self.decorated.status


class PathLongerOnApproach(py_trees.decorators.Decorator):
    """Tick the child only when, near the goal (the old path shorter than `prox_len`), a new path to the
    same goal is more than `length_factor` times longer than the old; SUCCESS otherwise (Nav2's)."""

    def __init__(self, name: str, child: Behaviour, key: str, prox_len: float, length_factor: float):
        super().__init__(name=name, child=child)
        self.key, self.prox_len, self.length_factor = key, prox_len, length_factor
        self.old: object = None
        self.first = True

    def tick(self) -> Iterator[Behaviour]:
        new = py_trees.blackboard.Blackboard.storage.get(self.key)
        old = self.old
        if not self.first and not (_points(old) and _points(new) and _points(old)[-1] == _points(new)[-1]):
            self.first = True
        if (new != old and not self.first and _length(old) < self.prox_len
                and _length(new) > self.length_factor * _length(old)):
            yield from self.decorated.tick()
            self.status = self.decorated.status
            if self.status != Status.RUNNING:
                self.old = new
                halt(self.decorated)
            yield self
            return
        self.old, self.first = new, False
        halt(self.decorated)
        self.status = Status.SUCCESS
        yield self

    def update(self) -> Status:
        return self.status


def _points(path: object) -> tuple:
    return getattr(path, "points", ())


def _length(path: object) -> float:
    return path.length() if hasattr(path, "length") else 0.0  # type: ignore[union-attr]


def speed_of(context: object) -> Callable[[], float]:
    return lambda: context.require_robot("speed_controller").base.odometry().velocity.linear  # type: ignore[attr-defined]


def pose_of(context: object) -> Callable[[], Pose2D]:
    def pose() -> Pose2D:
        navigator = context.require_robot("distance_controller").navigator  # type: ignore[attr-defined]
        return navigator.pose() if navigator is not None else Pose2D()
    return pose



def build(kind: str, name: str, kids: list[Behaviour], args: dict, context: object) -> Behaviour:
    """The py_trees node of one of Nav2's controls (app/trees/nav2_nodes.py names them and their args)."""
    clock: Clock = context.clock  # type: ignore[attr-defined]
    if kind == "recovery_node":
        return RecoveryNode(name, kids, args["number_of_retries"])
    if kind == "pipeline":
        return PipelineSequence(name, kids)
    if kind == "round_robin":
        return RoundRobin(name, kids, args["wrap_around"])
    if kind == "rate_controller":
        return RateController(name, kids[0], args["hz"], clock)
    if kind == "distance_controller":
        return DistanceController(name, kids[0], args["distance"], pose_of(context))
    if kind == "speed_controller":
        return SpeedController(name, kids[0], (args["min_rate"], args["max_rate"]),
                               (args["min_speed"], args["max_speed"]), clock, speed_of(context))
    if kind == "goal_updater":
        copies = [(args[f"input_{w}"].key, args[f"output_{w}"].key) for w in ("goal", "goals")
                  if args.get(f"input_{w}") is not None and args.get(f"output_{w}") is not None]
        return GoalUpdater(name, kids[0], copies)
    if kind == "path_longer_on_approach":
        return PathLongerOnApproach(name, kids[0], args["path"].key, args["prox_len"], args["length_factor"])
    assert kind == "goal_updated_controller", kind
    return GoalUpdatedController(name, kids[0])
