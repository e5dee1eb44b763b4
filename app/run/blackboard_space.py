"""One run's own blackboard. py_trees keeps its blackboard in class attributes, one per process;
several runners in one process (a fleet's robots) must not see each other's keys. Each runner owns
a `BlackboardSpace` and installs it before it touches the blackboard (building its tree, each tick),
so every py_trees client and every port read or written goes to that runner's keys. Runners in
one process take turns on one thread (a fleet's loop ticks its robots one after another).

Its storage counts the writes of each key (`StampedStorage`), as BT.CPP's blackboard counts them in
each entry's `sequence_id`, for the nodes that act on whether a value was written since they last
looked (BT.CPP's WasEntryUpdated, SkipUnlessUpdated, WaitValueUpdate)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from py_trees.blackboard import Blackboard


class StampedStorage(dict):
    """The blackboard's keys and values, and how many times each key was written since it was created:
    every write counts, even of the value it had (BT.CPP's `Blackboard::set` does the same); a key removed
    starts again from nothing when it is written again (a new entry in BT.CPP)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__()
        self.stamps: dict[str, int] = {}
        self.update(*args, **kwargs)

    def stamp(self, key: str) -> int:
        """How many times `key` was written (0: never, or it is not there)."""
        return self.stamps.get(key, 0)

    def __setitem__(self, key: str, value: Any) -> None:
        super().__setitem__(key, value)
        self.stamps[key] = self.stamps.get(key, 0) + 1

    def __delitem__(self, key: str) -> None:
        super().__delitem__(key)
        self.stamps.pop(key, None)

    def pop(self, key: str, *default: Any) -> Any:
        self.stamps.pop(key, None)
        return super().pop(key, *default)

    def popitem(self) -> tuple[str, Any]:
        key, value = super().popitem()
        self.stamps.pop(key, None)
        return key, value

    def clear(self) -> None:
        super().clear()
        self.stamps.clear()

    def update(self, *args: Any, **kwargs: Any) -> None:
        for key, value in dict(*args, **kwargs).items():
            self[key] = value

    def __ior__(self, other: Any) -> StampedStorage:
        self.update(other)
        return self

    def setdefault(self, key: str, default: Any = None) -> Any:
        if key not in self:
            self[key] = default
        return self[key]

    def __reduce__(self) -> tuple:
        return _restored, (dict(self), dict(self.stamps))


def _restored(values: dict[str, Any], stamps: dict[str, int]) -> StampedStorage:
    """A copied or unpickled storage, with its counts (pickle would set the items before the counts exist)."""
    storage = StampedStorage(values)
    storage.stamps = stamps
    return storage


@dataclass
class BlackboardSpace:
    storage: StampedStorage = field(default_factory=StampedStorage)
    metadata: dict[str, Any] = field(default_factory=dict)
    clients: dict[Any, str] = field(default_factory=dict)

    def install(self) -> None:
        """Make this the blackboard py_trees reads and writes (until another is installed)."""
        Blackboard.storage, Blackboard.metadata, Blackboard.clients = self.storage, self.metadata, self.clients
        Blackboard.activity_stream = None
