"""A stop request: asked for from outside the work (Ctrl-C's signal handler), honoured by the work
itself at the points where it can stop safely.

A signal that raises wherever Python happens to be lands inside numba's dispatcher or a clingo
callback as often as anywhere, and neither can pass it on (a `SystemError`, a clasp `terminate`,
or a KeyboardInterrupt swallowed in a destructor). So Ctrl-C only sets this flag; the tick loop
looks at it between ticks, a clingo solve cancels itself through its own handle, and long Python
loops (solving a dialog policy) look at it between their steps and give up with `Stopped`.
The numba kernels (the lidar's rays, A*, the DWA's rollouts and scores, localization) are left to
finish: each call is a few milliseconds of one tick, and a compiled loop has nowhere to look.
"""

from __future__ import annotations

INTERRUPTED = "interrupted"


class Stopped(Exception):
    """Long work gave up because a stop was requested (nothing half done was kept)."""

    def __init__(self, why: str = INTERRUPTED):
        super().__init__(why)
        self.why = why


class StopRequest:
    """A flag set once; reading and setting it is safe in a signal handler (no locks)."""

    def __init__(self) -> None:
        self.requested = False
        self.why = ""

    def request(self, why: str = INTERRUPTED) -> None:
        if not self.requested:
            self.why = why
        self.requested = True

    def check(self) -> None:
        """Raise `Stopped` if a stop was requested (between the steps of long work)."""
        if self.requested:
            raise Stopped(self.why)
