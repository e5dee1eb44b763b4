"""A robot's catalogue: the missions it does for the fleet, by name. A task names a mission of the
catalogue (`delivery`), never a file: what a robot runs, and what code it imports, is its own choice,
made when it starts, not the choice of whoever may submit a task.

The catalogue is the shipped missions (`bwi examples`) and, if the robot is given one (`bwi fleet
robot --missions DIR`), the missions of its own folder (DIR/NAME.yaml; a name there wins over a
shipped one). Each is read once, when the robot starts: its file checked, its `modules:` imported
(the robot's own files). A bid binds the task's params to the entry read then (its building, its
knowledge and goals with the params substituted: app.run.mission.bind_params), reading no mission
file and importing nothing; only the robot the auction picks loads the mission again, to run it.

What goes back over the fleet (bid reasons, reports, the board) says the mission's name and what is
wrong with a param, never a file's path or a stack: `tell` is that text.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from app.run.examples import example_missions
from app.run.mission import Mission, MissionSource, bind_params, load_mission, read_mission
from world.diagnostics import LoadError

# a token with a / in it (a path, absolute or not), or a file name: neither is the fleet's business
_PATHLIKE = re.compile(r"[^\s'\"(),;]*/[^\s'\"(),;]*|[^\s'\"(),;/]+\.(?:ya?ml|py|xml|json|sqlite)\b")


class TaskError(ValueError):
    """A task this robot cannot take, said without paths (the text goes back over the fleet)."""


def tell(text: str) -> str:
    """`text` with every path or file name in it replaced by <file>, cut to one line."""
    return _PATHLIKE.sub("<file>", " ".join(text.split()))[:400]


def problems(exc: LoadError) -> str:
    """What a LoadError says is wrong, without where (file:line:col) and without paths."""
    said = [d.message for d in exc.diagnostics] or [str(exc)]
    return tell("; ".join(dict.fromkeys(said)))


@dataclass
class Catalogue:
    """The missions robot `robot` does, by name, read when it starts."""

    robot: str
    entries: dict[str, MissionSource] = field(default_factory=dict)
    paths: dict[str, Path] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)  # name -> why it is not in the catalogue
    local: dict[str, str] = field(default_factory=dict)  # name -> the same, with the file, line and column

    @classmethod
    def read(cls, robot: str, folder: Path | None = None) -> "Catalogue":
        """The shipped missions and those of `folder` (the robot's own, if given), each read and checked."""
        files = dict(example_missions())
        if folder is not None:
            if not folder.is_dir():
                raise ValueError(f"{folder}: no such folder of missions")
            files.update({p.stem: p for p in sorted(folder.glob("*.yaml"))})
        catalogue = cls(robot)
        for name, path in files.items():
            try:
                source, found = read_mission(path)
                bind_params(source, None, found)  # the file as it stands, with its own params, loads
            except LoadError as exc:
                catalogue.skipped[name] = problems(exc)  # what may go on the network: no paths
                catalogue.local[name] = str(exc)  # for the robot's own operator: where, with the file
                continue
            catalogue.entries[name], catalogue.paths[name] = source, path
        return catalogue

    def names(self) -> list[str]:
        return sorted(self.entries)

    def _entry(self, name: str) -> MissionSource:
        if name not in self.entries:
            raise TaskError(f"no mission {name!r} in {self.robot}'s catalogue")
        return self.entries[name]

    def mission(self, name: str, params: dict[str, Any]) -> Mission:
        """Mission `name` with `params`, bound to the entry read at the start (nothing read, nothing
        imported); raises TaskError."""
        try:
            return bind_params(self._entry(name), params)
        except LoadError as exc:
            raise TaskError(f"mission {name!r}: {problems(exc)}") from None

    def load(self, name: str, params: dict[str, Any]) -> Mission:
        """Mission `name` loaded from its file to be run (by the robot that won its task); raises TaskError."""
        self._entry(name)
        try:
            return load_mission(self.paths[name], params)
        except LoadError as exc:
            raise TaskError(f"mission {name!r} does not load here: {problems(exc)}") from None
