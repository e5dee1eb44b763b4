"""Ctrl-C during a run, as a stop request: the signal handler the CLI installs for the run.

The first Ctrl-C (SIGINT) only sets the run's `StopRequest` (world/stop.py): nothing is raised
where Python happens to be, which is often inside numba's dispatcher or a clingo callback, where
an exception cannot pass (see world/stop.py). The tick loop honours the request at the end of the
tick, so the robot is stopped, the mission aborted and the trace complete every time.

A second Ctrl-C, while the first is still being honoured, is a hard interrupt: it raises
KeyboardInterrupt at once, for a run that does not come back (a C call that never returns, a
robot's network gone). The runner still stops the robot on its way out and the CLI exits 130;
what it interrupted may not be able to pass it on cleanly, which is the price of insisting.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType

from world.stop import StopRequest


def ctrl_c_requests(stop: StopRequest) -> Callable[[], None]:
    """From now on Ctrl-C requests `stop` (a second one raises KeyboardInterrupt). Returns what puts
    the handler that was there before back. Outside the main thread (where Python runs signal
    handlers, and where alone it lets them be set) it changes nothing."""
    if threading.current_thread() is not threading.main_thread():
        return lambda: None

    def handler(signum: int, frame: FrameType | None) -> None:
        if stop.requested:
            raise KeyboardInterrupt
        stop.request()

    previous = signal.signal(signal.SIGINT, handler)
    return lambda: signal.signal(signal.SIGINT, previous)


@contextmanager
def ctrl_c_requesting(stop: StopRequest) -> Iterator[StopRequest]:
    """`ctrl_c_requests(stop)` while inside."""
    restore = ctrl_c_requests(stop)
    try:
        yield stop
    finally:
        restore()
