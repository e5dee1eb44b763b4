"""What every robot on a floor reads and none writes, made once per map and shared.

A fleet of 100 robots on GDC floor 3 would otherwise hold 100 copies of the same static costs,
planning graph and likelihood field (tens of megabytes each) and spend seconds building each.
Entries are found by the map's content (a grid changed in place is a new map) and live as long
as some robot holds them.
"""

from __future__ import annotations

import threading
import weakref
import zlib
from collections.abc import Callable
from typing import Hashable, TypeVar

from world.occupancy import OccupancyGrid

T = TypeVar("T")
made_once = threading.RLock()  # held while a shared thing is made: robots may step in threads
_made: weakref.WeakValueDictionary = weakref.WeakValueDictionary()


def fingerprint(grid: OccupancyGrid) -> tuple:
    """The map's identity by content: its cells' checksum, shape, resolution and origin."""
    return (zlib.crc32(grid.cells.tobytes()), grid.cells.shape, grid.resolution, tuple(grid.origin))


def per_map(grid: OccupancyGrid, what: Hashable, make: Callable[[], T]) -> T:
    """The one `what` of this map, made by `make()` the first time it is asked for.
    `make` must return an object that can be weakly referenced (a class instance)."""
    key = (fingerprint(grid), what)
    with made_once:
        found = _made.get(key)
        if found is None:
            found = make()
            _made[key] = found
    return found
