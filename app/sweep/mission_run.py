"""One run of a sweep, as a worker carries it out: the mission `bwi run` would run with these
parameters and this seed, with its own blackboard, clock and simulation (the Runner's), and an
empty folder for learned data, so that no run learns from another and the order does not matter.

It returns plain data, since the worker may be on another machine: the summary that
`bwi run --summary json` prints, and the trace as JSON Lines when asked.
"""

from __future__ import annotations

import io
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from app.run.mission import load_mission
from app.run.runner import Runner
from app.sweep.plan import Sweep, load_arguments
from world.diagnostics import LoadError


@dataclass(frozen=True)
class RunTask:
    sweep: Sweep
    seed: int
    params: dict[str, Any]
    base: str | None  # the folder paths are relative to; None: the worker's own (a copy shipped to it)


def run_mission(task: RunTask) -> dict[str, Any]:
    """Carry out one run; raises whatever the run raised (the pool tries it once more)."""
    base = Path(task.base) if task.base is not None else Path.cwd()
    mission = load_mission(**load_arguments(task.sweep, task.params, task.seed, base))
    stream = io.StringIO() if task.sweep.trace else None
    with tempfile.TemporaryDirectory(prefix="bwi-run-") as data:
        runner = Runner(mission, trace_stream=stream, keep_trace=False, trace=stream is not None, data=Path(data))
        if problems := runner.unknown_names():
            runner.backend.close()
            raise LoadError(problems)
        started = time.perf_counter()
        result = runner.run()
        wall = time.perf_counter() - started
    return {"summary": runner.report(result, wall), "trace": stream.getvalue() if stream is not None else None}
