"""Helpers for tick-by-tick tests of trees and missions (pytest or any other runner).

    from app.testing import run_tree
    trace = run_tree('''
    root:
      sequence:
        - scripted: {statuses: [running, success]}
        - succeed:
    ''', ticks=2)
    assert trace.history("sequence") == ["RUNNING", "SUCCESS"]

Runs use the simulation backend and the simulated clock, so a test never waits on the wall
clock and gives the same trace on every machine.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from app.run.mission import DEFAULT_BUILDING, Limits, Mission, RobotSpec, load_mission, start_pose
from app.run.runner import Runner, RunResult
from app.run.trace import Trace
from app.trees.loader import load_tree, load_tree_text
from hal.interfaces import Pose2D
from world.loader import load_building


def _is_path(source: str | Path) -> bool:
    return isinstance(source, Path) or "\n" not in source


def tree_mission(source: str | Path, params: dict[str, Any] | None = None, *, rate: float = 10.0,
                 seed: int = 0, robot: bool = True, start: Pose2D | None = None,
                 limits: Limits | None = None, building: str = DEFAULT_BUILDING) -> Mission:
    """Wrap a tree (a file path, or YAML text) in a mission on the simulation backend."""
    tree = load_tree(source, params) if _is_path(source) else load_tree_text(str(source), "<test>", params)
    robots = [RobotSpec("bwibot", start or start_pose(load_building(building)))] if robot else []
    return Mission(name=tree.name, file=str(source) if _is_path(source) else "<test>", tree=tree,
                   params=dict(params or {}), building=building, robots=robots, seed=seed, rate=rate,
                   limits=limits or Limits())


def _drive(runner: Runner, ticks: int | None) -> RunResult:
    if ticks is None:
        return runner.run()
    while runner.ticks < ticks and not runner.lifecycle.finished:
        runner.tick()
    return runner.result()


def run_tree(source: str | Path, ticks: int | None = None, *, params: dict[str, Any] | None = None,
             blackboard: dict[str, Any] | None = None, btcpp: bool | None = None, **mission: Any) -> Trace:
    """Tick a tree `ticks` times (or to the end) and return its trace; with `btcpp`, every control node
    ticks as BehaviorTree.CPP 4.8's (by default: when the tree is read from XML)."""
    runner = Runner(tree_mission(source, params, **mission), blackboard=blackboard, btcpp=btcpp)
    result = _drive(runner, ticks)
    assert result.trace is not None
    return result.trace


def run_mission(path: str | Path, ticks: int | None = None, *, overrides: dict[str, Any] | None = None,
                seed: int | None = None, building: str | None = None) -> RunResult:
    """Load a mission file and tick it `ticks` times (or to the end); the result holds the trace."""
    runner = Runner(load_mission(path, overrides, building, seed))
    return _drive(runner, ticks)
