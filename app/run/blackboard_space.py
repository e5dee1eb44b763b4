"""One run's own blackboard. py_trees keeps its blackboard in class attributes, one per process;
several runners in one process (a fleet's robots) must not see each other's keys. Each runner owns
a `BlackboardSpace` and installs it before it touches the blackboard (building its tree, each tick),
so every py_trees client and every port read or written goes to that runner's keys. Runners in
one process take turns on one thread (a fleet's loop ticks its robots one after another)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from py_trees.blackboard import Blackboard


@dataclass
class BlackboardSpace:
    storage: dict[str, Any] = field(default_factory=dict)
    metadata: dict[str, Any] = field(default_factory=dict)
    clients: dict[Any, str] = field(default_factory=dict)

    def install(self) -> None:
        """Make this the blackboard py_trees reads and writes (until another is installed)."""
        Blackboard.storage, Blackboard.metadata, Blackboard.clients = self.storage, self.metadata, self.clients
        Blackboard.activity_stream = None
