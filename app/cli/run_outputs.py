"""What a run writes and shows besides its trace (`bwi run`'s outputs): the MCAP recording, the people
log, the live web view and the live Foxglove server, each told after every tick, closed at the end."""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from app.cli.run import RunOptions
    from app.cli.view import LiveView
    from app.run.mcap_log import McapLog
    from app.run.people_log import PeopleLog
    from app.view.foxglove_live import FoxgloveLive


@dataclass
class Outputs:
    """What a run writes and shows besides its trace, each told after every tick."""

    steps: list[Callable[[], None]] = field(default_factory=list)
    recording: McapLog | None = None
    people_log: PeopleLog | None = None
    view: LiveView | None = None
    foxglove: FoxgloveLive | None = None

    def after_tick(self) -> None:
        for step in self.steps:
            step()

    def linger(self) -> None:
        """Keep the page and the Foxglove server up after the run until Ctrl-C."""
        from app.cli.view import forever

        if self.view is not None:
            self.view.linger()
        elif self.foxglove is not None and self.foxglove.gate is not None:
            print(f"Foxglove server open at {self.foxglove.gate.url()} until Ctrl-C", file=sys.stderr, flush=True)
            forever()

    def stop_servers(self) -> None:
        if self.view is not None:
            self.view.stop()
        if self.foxglove is not None:
            self.foxglove.stop()

    def close(self, options: RunOptions) -> None:
        """The files written to the end, the page told the run is over (it stays up until `view.stop`)."""
        if self.recording is not None:
            self.recording.close()
        if self.people_log is not None:
            saved = self.people_log.close()
            if options.summary != "json":
                print(f"bwi run: {saved} detections of people saved in {options.record_people}", file=sys.stderr)
        if self.view is not None:
            self.view.end()
        if self.foxglove is not None:
            self.foxglove.end()
