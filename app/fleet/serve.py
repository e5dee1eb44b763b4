"""The coordinator's loop (`bwi fleet serve`): messages from the broker into the Coordinator, what
it answers back out, its clock ticking between them. Its time is the wall clock: it coordinates
robots in the world as it is, whatever time each robot's mission runs on."""

from __future__ import annotations

import logging
import threading
import time
from pathlib import Path

from app.fleet import contract
from app.fleet.auction import chooser
from app.fleet.board import Board
from app.fleet.broker import COORDINATOR
from app.fleet.coordinator import Coordinator
from app.fleet.link import Link
from world.building import Building

log = logging.getLogger("bwi.fleet")
POLL = 0.1  # seconds between looks at the clock when no message comes
LISTENS = [f"{contract.PREFIX}/+/{kind}" for kind in ("state", "connection", "bid", "report", "reserve", "visitor")] + \
          [contract.topic("submit")]


def serve(broker: str, password: str, journal: Path, stop: threading.Event, allocation: str = "auction",
          seed: int = 0, building: Building | None = None) -> None:
    """Coordinate until `stop` is set, giving each task to the lowest bidder ("auction") or by one of
    the benchmark's baselines (app.fleet.auction.chooser; "random" is seeded by `seed`); visitors are
    guided in `building`, if one is given. Raises LinkError when the broker cannot be reached."""
    choose = chooser(allocation, seed)
    board = Board(journal)
    coordinator = Coordinator(board, time.time, choose, building)
    link = Link(broker, COORDINATOR, password, LISTENS).connect()
    try:
        coordinate(link, coordinator, stop)
    finally:
        link.close()
        board.close()


def coordinate(link: Link, coordinator: Coordinator, stop: threading.Event) -> None:
    """Move messages between `link` (connected, subscribed to LISTENS) and `coordinator` until `stop`."""
    send(link, [coordinator.board_message()])  # what a newcomer reads first: the board as it is
    while not stop.is_set():
        message = link.take(POLL)
        outs = coordinator.heard(message) if message is not None else []
        send(link, outs + coordinator.tick())


def send(link: Link, outs: list) -> None:
    for out in outs:
        link.publish(out.topic, out.payload, retain=out.retain)
