"""What a sweep is, and the runs it expands to.

A sweep is one mission run for every seed in `--seeds` and every combination of the values in
`--grid`, with the same `--set` parameters (and `--person` placements) in all. A grid key is a parameter
of the mission's tree (`rounds`), or `building`, `people` (a people file) or `start` (where the robot starts), as on
`bwi run`. Everything is checked before anything is launched: the seeds, the grid, and the mission
loaded once for each combination, so that a typo costs a second, not a cluster's hour.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from app.run.mission import COMMAND_LINE, load_mission
from world.diagnostics import Diagnostic, LoadError
from world.loader import shipped_buildings
from world.yaml_source import read_scalar

#: Grid keys that are not tree parameters but `bwi run` options, and load_mission's name for each.
OPTION_KEYS = {"building": "building", "people": "people_file", "start": "start"}
MAX_RUNS = 1_000_000  # a grid this large is a typo, not an experiment


@dataclass(frozen=True)
class Sweep:
    """A sweep as the command line gave it: plain data, so it can be stored and compared on --resume."""

    mission: str  # a path, or the name of an example mission
    seeds: list[int]
    grid: dict[str, list[Any]] = field(default_factory=dict)  # key -> values, in the order given
    set: dict[str, Any] = field(default_factory=dict)  # the same parameters for every run
    building: str | None = None
    trace: bool = False  # keep each run's trace
    people: list[str] = field(default_factory=list)  # --person NAME@LOCATION, in every run

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

    @staticmethod
    def from_dict(data: dict[str, Any]) -> Sweep:
        return Sweep(mission=data["mission"], seeds=list(data["seeds"]), grid=dict(data.get("grid", {})),
                     set=dict(data.get("set", {})), building=data.get("building"), trace=bool(data.get("trace")),
                     people=list(data.get("people", [])))


@dataclass(frozen=True)
class Run:
    """One run of a sweep: the mission with these parameters and this seed."""

    index: int  # its place in the sweep's order (grid combinations, then seeds)
    seed: int
    params: dict[str, Any]  # the grid's values for this run

    @property
    def key(self) -> str:
        """A name for its files that depends on what the run is, not where it falls in the order."""
        text = json.dumps({"seed": self.seed, "params": self.params}, sort_keys=True, default=str)
        return f"seed{self.seed}-{hashlib.sha1(text.encode()).hexdigest()[:8]}"


def parse_seeds(text: str) -> list[int]:
    """`1-100`, `7`, or a list of both: `1-5,9,20-22`. Raises LoadError for anything else."""
    seeds: list[int] = []
    for part in text.split(","):
        first, dash, last = part.strip().partition("-")
        try:
            low = int(first)
            high = int(last) if dash else low
        except ValueError:
            raise _problem(f"--seeds: '{part.strip()}' is not a seed or a range like 1-100") from None
        if low < 0:
            raise _problem(f"--seeds: '{part.strip()}': seeds are whole numbers, 0 or more")
        if high < low:
            raise _problem(f"--seeds: the range {low}-{high} runs backwards (did you mean {high}-{low}?)")
        if high - low >= MAX_RUNS:
            raise _problem(f"--seeds: the range {low}-{high} has more than {MAX_RUNS} seeds")
        seeds.extend(range(low, high + 1))
    if len(set(seeds)) != len(seeds):
        raise _problem("--seeds: a seed is given twice")
    return seeds


def parse_grid(pairs: list[str]) -> dict[str, list[Any]]:
    """`--grid key=v1,v2` pairs; each value is read as a YAML scalar, like `--set`'s."""
    grid: dict[str, list[Any]] = {}
    for pair in pairs:
        key, sep, raw = pair.partition("=")
        key = key.strip()
        if not sep or not key or not raw.strip():
            raise _problem(f"--grid expects key=value1,value2,..., got '{pair}'")
        if key == "seed":
            raise _problem("--grid: seeds are given with --seeds, e.g. --seeds 1-20")
        if key in grid:
            raise _problem(f"--grid: '{key}' is given twice")
        values = [read_scalar(v.strip()) for v in raw.split(",")]
        if any(v == "" for v in values):
            raise _problem(f"--grid: '{key}' has an empty value in '{raw}'")
        if len(set(map(str, values))) != len(values):
            raise _problem(f"--grid: '{key}' has a value twice in '{raw}'")
        grid[key] = values
    return grid


def runs(sweep: Sweep) -> list[Run]:
    """Every run of the sweep: each combination of the grid's values, and for each every seed."""
    keys = list(sweep.grid)
    combos = list(itertools.product(*(sweep.grid[k] for k in keys))) or [()]
    if len(combos) * len(sweep.seeds) > MAX_RUNS:
        raise _problem(f"the sweep has {len(combos) * len(sweep.seeds)} runs, more than {MAX_RUNS}")
    out = []
    for combo in combos:
        for seed in sweep.seeds:
            out.append(Run(len(out), seed, dict(zip(keys, combo))))
    return out


def load_arguments(sweep: Sweep, params: dict[str, Any], seed: int | None, base: Path) -> dict[str, Any]:
    """The keyword arguments of `load_mission` for one run, paths made absolute against `base` (the
    folder the sweep was started from, or the worker's copy of it)."""
    from app.run.examples import mission_path

    def absolute(path: str | None) -> str | None:
        return None if path is None else str(base / path)

    given = base / sweep.mission
    named = not (given.exists() or given.suffix in (".yaml", ".yml") or len(Path(sweep.mission).parts) > 1)
    options = {OPTION_KEYS[k]: str(v) for k, v in params.items() if k in OPTION_KEYS}
    overrides = {**sweep.set, **{k: v for k, v in params.items() if k not in OPTION_KEYS}}
    building = options.get("building", sweep.building)  # a shipped building's name stays a name
    return {"path": str(mission_path(sweep.mission)) if named else str(given),
            "overrides": overrides, "seed": seed,
            "building": building if building in shipped_buildings() else absolute(building),
            "people_file": absolute(options.get("people_file")), "start": options.get("start"),
            "people": list(sweep.people)}


def check(sweep: Sweep, base: Path) -> None:
    """Load the mission once for each combination of the grid; raise LoadError with every problem."""
    problems: list[Diagnostic] = []
    seen: set[str] = set()
    said: set[str] = set()
    for run in runs(sweep):
        text = json.dumps(run.params, sort_keys=True, default=str)
        if text in seen:
            continue
        seen.add(text)
        try:
            load_mission(**load_arguments(sweep, run.params, None, base))
        except LoadError as exc:
            where = f" (with {', '.join(f'{k}={v}' for k, v in run.params.items())})" if run.params else ""
            for d in exc.diagnostics:
                if str(d) not in said:  # the same mistake in every combination: once
                    said.add(str(d))
                    problems.append(Diagnostic(d.path, d.line, d.col, d.message + where))
    if problems:
        raise LoadError(problems)


def _problem(message: str) -> LoadError:
    return LoadError([Diagnostic(COMMAND_LINE, 1, 1, message)])
