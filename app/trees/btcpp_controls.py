"""BehaviorTree.CPP 4.8's control nodes (src/controls/*.cpp), tick for tick, on py_trees: Sequence,
AsyncSequence, SequenceWithMemory, ReactiveSequence, Fallback, AsyncFallback, ReactiveFallback, Parallel,
ParallelAll, IfThenElse, WhileDoElse and Switch.

They differ from py_trees' composites where BT.CPP does: SKIPPED children (see `skipped`), children reset
to IDLE (INVALID) when BT.CPP resets them (so a child's pre-conditions are tried again), and the "wake-up"
of the asynchronous nodes: after a child that was IDLE succeeds, AsyncSequence, AsyncFallback and
SequenceWithMemory return RUNNING for one tick before the next child (BT.CPP's tickExactlyOnce; its
tickOnce would tick the tree again at once). The builder uses them for trees read from BT.CPP XML and
wherever a child may be SKIPPED.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import py_trees
from py_trees.common import Status

from app.trees.skipped import SKIPPED, completed, idle, reset, settle
from app.trees.wake_up import WakingNode

Behaviour = py_trees.behaviour.Behaviour


class BtControl(WakingNode, py_trees.composites.Composite):
    """A BT.CPP control node: `run` is its tick (a generator that returns the status), halting resets it."""

    def __init__(self, name: str, children: list[Behaviour]):
        super().__init__(name, children=children)
        self.restart()

    def tick(self) -> Iterator[Behaviour]:
        if self.status is not Status.RUNNING:
            for child in self.children:
                settle(child)
        self.status = yield from self.run()
        yield self

    def terminate(self, new_status: Status) -> None:
        if new_status is Status.INVALID:
            self.restart()

    def reset_children(self, start: int = 0) -> None:
        for child in self.children[start:]:
            reset(child)

    def tip(self) -> Behaviour | None:
        running = [c for c in self.children if c.status is Status.RUNNING]
        return running[0].tip() if running else super().tip()


def tick_child(child: Behaviour) -> Iterator[Behaviour]:
    """Tick one child; its status (a generator's return value)."""
    settle(child)
    yield from child.tick()
    return child.status


class Sequence(BtControl):
    """Sequence / AsyncSequence (`asynchronous`) / SequenceWithMemory (`keep_place`), sequence_node.cpp and
    sequence_with_memory_node.cpp; with `fallback` it is Fallback / AsyncFallback (fallback_node.cpp), the
    same loop with SUCCESS and FAILURE swapped."""

    def __init__(self, name: str, children: list[Behaviour], asynchronous: bool = False, keep_place: bool = False,
                 fallback: bool = False):
        self.asynchronous, self.keep_place, self.fallback = asynchronous or keep_place, keep_place, fallback
        super().__init__(name, children)

    def restart(self) -> None:
        if not getattr(self, "keep_place", False) or not hasattr(self, "index"):
            self.index, self.skipped = 0, 0

    def run(self) -> Iterator[Behaviour]:
        go_on, stop = (Status.FAILURE, Status.SUCCESS) if self.fallback else (Status.SUCCESS, Status.FAILURE)
        n = len(self.children)
        if idle(self.status):
            self.skipped = 0
        self.status = Status.RUNNING
        while self.index < n:
            child = self.children[self.index]
            settle(child)
            before = child.status
            status = yield from tick_child(child)
            if status is Status.RUNNING:
                return status
            if status is stop:
                if self.keep_place:
                    self.reset_children(self.index)
                else:
                    self.reset_children()
                    self.index = 0
                return status
            self.index += 1
            if status is SKIPPED:
                self.skipped += 1
            elif self.asynchronous and idle(before) and self.index < n:
                return self.woken()
        all_skipped = self.skipped == n
        self.reset_children()
        self.index, self.skipped = 0, 0
        return SKIPPED if all_skipped else go_on


class Reactive(BtControl):
    """ReactiveSequence, or with `fallback` ReactiveFallback (reactive_sequence.cpp, reactive_fallback.cpp):
    every child from the first on every tick; a RUNNING child halts all the others."""

    def __init__(self, name: str, children: list[Behaviour], fallback: bool = False):
        self.fallback = fallback
        super().__init__(name, children)

    def run(self) -> Iterator[Behaviour]:
        go_on, stop = (Status.FAILURE, Status.SUCCESS) if self.fallback else (Status.SUCCESS, Status.FAILURE)
        all_skipped = True
        self.status = Status.RUNNING
        for index, child in enumerate(self.children):
            status = yield from tick_child(child)
            all_skipped &= status is SKIPPED
            if status is Status.RUNNING:
                for other in self.children:
                    if other is not child:
                        reset(other)
                return status
            if status is stop:
                self.reset_children()
                return status
            if status is SKIPPED:
                reset(child)
        self.reset_children()
        return SKIPPED if all_skipped else go_on


def threshold(count: int, n: int) -> int:
    return max(n + count + 1, 0) if count < 0 else count


class Parallel(BtControl):
    """Parallel (parallel_node.cpp): the unfinished children each tick; SUCCESS at success_count successes
    (with a negative count, skipped children count as successes), FAILURE at failure_count failures or
    when too few are left to succeed; SKIPPED when every child ticked was skipped."""

    def __init__(self, name: str, children: list[Behaviour], success_count: int = -1, failure_count: int = 1):
        self.success_count, self.failure_count = success_count, failure_count
        super().__init__(name, children)

    def restart(self) -> None:
        self.done: set[int] = set()
        self.successes = self.failures = 0

    def run(self) -> Iterator[Behaviour]:
        n = len(self.children)
        need, fatal = threshold(self.success_count, n), threshold(self.failure_count, n)
        self.status = Status.RUNNING
        skipped = 0
        for i, child in enumerate(self.children):
            if i not in self.done:
                status = yield from tick_child(child)
                if status is SKIPPED:
                    skipped += 1
                elif completed(status):
                    self.done.add(i)
                    if status is Status.SUCCESS:
                        self.successes += 1
                    else:
                        self.failures += 1
            if self.successes >= need or (self.success_count < 0 and self.successes + skipped >= need):
                self.restart()
                self.reset_children()
                return Status.SUCCESS
            if n - self.failures < need or self.failures == fatal:
                self.restart()
                self.reset_children()
                return Status.FAILURE
        return SKIPPED if skipped == n else Status.RUNNING


class ParallelAll(BtControl):
    """ParallelAll (parallel_all_node.cpp): every child to the end; FAILURE when at least max_failures failed."""

    def __init__(self, name: str, children: list[Behaviour], max_failures: int = 1):
        self.max_failures = max_failures
        super().__init__(name, children)

    def restart(self) -> None:
        self.done: set[int] = set()
        self.failures = 0

    def run(self) -> Iterator[Behaviour]:
        n = len(self.children)
        fatal = threshold(self.max_failures, n)
        self.status = Status.RUNNING
        skipped = 0
        for i, child in enumerate(self.children):
            if i in self.done:
                continue
            status = yield from tick_child(child)
            if completed(status):
                self.done.add(i)
                self.failures += status is Status.FAILURE
            elif status is SKIPPED:
                skipped += 1
        if skipped == n:
            return SKIPPED
        if skipped + len(self.done) >= n:
            self.reset_children()
            outcome = Status.FAILURE if self.failures >= fatal else Status.SUCCESS
            self.restart()
            return outcome
        return Status.RUNNING


def two_or_three(node: BtControl, bt_class: str) -> None:
    """BT.CPP loads an IfThenElse or WhileDoElse with any number of children; its tick throws unless it has
    2 or 3, before it does anything."""
    if len(node.children) not in (2, 3):
        raise RuntimeError(f"'{node.name}': {bt_class} must have either 2 or 3 children (it has "
                           f"{len(node.children)})")


class IfThenElse(BtControl):
    """IfThenElse (if_then_else_node.cpp): the first child decides, once, between the second and the third
    (without a third, FAILURE)."""

    def restart(self) -> None:
        self.branch = 0

    def run(self) -> Iterator[Behaviour]:
        two_or_three(self, "IfThenElseNode")
        self.status = Status.RUNNING
        if self.branch == 0:
            condition = yield from tick_child(self.children[0])
            if condition is Status.RUNNING:
                return condition
            if condition is Status.SUCCESS:
                self.branch = 1
            elif condition is Status.FAILURE and len(self.children) == 3:
                self.branch = 2
            elif condition is Status.FAILURE:
                return condition
            else:
                raise RuntimeError(f"IfThenElse '{self.name}': its condition was SKIPPED (BT.CPP stops here too)")
        status = yield from tick_child(self.children[self.branch])
        if status is Status.RUNNING:
            return status
        self.reset_children()
        self.branch = 0
        return status


class TryCatch(BtControl):
    """TryCatch (BT.CPP 4.10's try_catch_node.cpp): all children but the last as a sequence (the try block);
    when one fails, the last (the catch) runs to its end and the node FAILs whatever it returned. With
    `catch_on_halt`, halting it in the try block runs the catch once too."""

    def __init__(self, name: str, children: list[Behaviour], catch_on_halt: bool = False):
        self.catch_on_halt = catch_on_halt
        super().__init__(name, children)

    def restart(self) -> None:
        self.index, self.skipped, self.in_catch = 0, 0, False

    def run(self) -> Iterator[Behaviour]:
        if idle(self.status):
            self.skipped, self.in_catch = 0, False
        self.status = Status.RUNNING
        tries = len(self.children) - 1
        while not self.in_catch and self.index < tries:
            status = yield from tick_child(self.children[self.index])
            if status is Status.RUNNING:
                return status
            if status is Status.FAILURE:
                self.reset_children()
                self.index, self.in_catch = 0, True
                break
            self.index += 1
            self.skipped += status is SKIPPED
        if not self.in_catch:
            all_skipped = self.skipped == tries
            self.reset_children()
            self.index, self.skipped = 0, 0
            return SKIPPED if all_skipped else Status.SUCCESS
        caught = yield from tick_child(self.children[-1])
        if caught is Status.RUNNING:
            return caught
        self.reset_children()
        self.index, self.in_catch = 0, False
        return Status.FAILURE

    def terminate(self, new_status: Status) -> None:
        if new_status is Status.INVALID and self.catch_on_halt and not self.in_catch and self.status is Status.RUNNING:
            for child in self.children[:-1]:
                reset(child)
            catch = self.children[-1]
            for _ in catch.tick():  # the cleanup runs once, at the halt, as BT.CPP's does
                pass
            if catch.status is Status.RUNNING:
                reset(catch)
        super().terminate(new_status)


class WhileDoElse(BtControl):
    """WhileDoElse (while_do_else_node.cpp): the first child is ticked every tick and picks the second
    (halting the third) or the third (halting the second)."""

    def run(self) -> Iterator[Behaviour]:
        two_or_three(self, "WhileDoElseNode")
        self.status = Status.RUNNING
        condition = yield from tick_child(self.children[0])
        if condition is Status.RUNNING:
            return condition
        status: Any = None
        if condition is Status.SUCCESS:
            if len(self.children) == 3:
                reset(self.children[2])
            status = yield from tick_child(self.children[1])
        elif condition is Status.FAILURE:
            if len(self.children) == 3:
                reset(self.children[1])
                status = yield from tick_child(self.children[2])
            else:
                status = Status.FAILURE
        if status is Status.RUNNING:
            return status
        self.reset_children()
        if status is None:
            raise RuntimeError(f"WhileDoElse '{self.name}': its condition was SKIPPED")
        return status


class Switch(BtControl):
    """SwitchN (switch_node.h): the child of the first case equal to the variable (as text, or as numbers
    through enum names), else the last child; a change of case halts the running one."""

    def __init__(self, name: str, children: list[Behaviour], variable: Any, cases: list[Any],
                 read: Any = None):
        self.variable, self.cases = variable, cases
        self.read = read or (lambda value: value)  # a wired port's value on this tick
        super().__init__(name, children)

    def restart(self) -> None:
        self.running = -1

    def run(self) -> Iterator[Behaviour]:
        from app.trees.scripts import ENUMS

        match = len(self.cases)
        variable = self.read(self.variable)
        if variable is not None:
            for i, case in enumerate(self.cases):
                if same_case(variable, self.read(case), ENUMS):
                    match = i
                    break
        if self.running not in (-1, match):
            reset(self.children[self.running])
        status = yield from tick_child(self.children[match])
        if status is SKIPPED:
            self.running = -1
        elif status is Status.RUNNING:
            self.running = match
        else:
            self.reset_children()
            self.running = -1
        return status


def same_case(variable: Any, case: Any, enums: dict[str, int]) -> bool:
    """BT.CPP's CheckStringEquality: equal as text, else equal as numbers (an enum name is its number)."""
    def text(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        return str(v)

    v1, v2 = text(variable), text(case)
    if v1 == v2:
        return True

    def number(v: str) -> float | None:
        if v in enums:
            return float(enums[v])
        try:
            return float(v)
        except ValueError:
            return None

    n1, n2 = number(v1), number(v2)
    return n1 is not None and n2 is not None and n1 == n2
