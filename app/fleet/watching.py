"""The fleet's page watches the coordinator (`bwi fleet sim --view`): it logs in as the broker's `view`
user (it can see, not act: app.fleet.broker), subscribes to the retained reservation table and
guidance (`fleet/reservations`, `fleet/guidance`), and hands each message that passes the contract
to the page's feed (app.view.live.LiveFeed.fleet_heard), on a thread of its own.

Both topics are retained, so a page opened late, or a watcher that reconnects, gets the latest at
once. The view has a user of its own, not `watch`: a user has one session at a time, and with one
user between them the page and a `bwi fleet status` took the session from each other (measured:
both logging in again a few times a second)."""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from typing import Any

from app.fleet import contract
from app.fleet.broker import VIEW
from app.fleet.link import Link

log = logging.getLogger("bwi.fleet")
SHOWN = ("reservations", "guidance")
TAKE_WAIT = 0.2  # seconds between looks at `stop`


class Watcher:
    """Feeds `heard(kind, body)` with the coordinator's retained messages until `stop()`."""

    def __init__(self, broker: str, password: str, heard: Callable[[str, dict[str, Any]], None]):
        self.heard = heard
        self.link = Link(broker, VIEW, password, [contract.topic(kind) for kind in SHOWN])
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="bwi-fleet-watch", daemon=True)

    def start(self) -> Watcher:
        self.link.connect()  # LinkError: the broker is not there, or refuses the user
        self._thread.start()
        return self

    def _run(self) -> None:
        while not self._stop.is_set():
            message = self.link.take(TAKE_WAIT)
            if message is not None and message.kind in SHOWN:
                self.heard(message.kind, message.body)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        self.link.close()
