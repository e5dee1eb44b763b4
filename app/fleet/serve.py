"""The coordinator's loop (`bwi fleet serve`): messages from the broker into the Coordinator, what
it answers back out, its clock ticking between them. Its time is the wall clock: it coordinates
robots in the world as it is, whatever time each robot's mission runs on. With `sim_time` (for
`bwi fleet sim`) its time is the simulated world's instead, and it answers that world round by round
(app.fleet.rounds): the same course at any machine speed."""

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
from app.fleet.rounds import Rounds
from world.building import Building

log = logging.getLogger("bwi.fleet")
POLL = 0.1  # seconds between looks at the clock when no message comes
LISTENS = [f"{contract.PREFIX}/+/{kind}" for kind in ("state", "connection", "bid", "report", "reserve", "visitor")] + \
          [contract.topic("submit")]
CLOCKS = f"{contract.PREFIX}/+/clock"  # a simulated world's rounds (sim_time only)


def serve(broker: str, password: str, journal: Path, stop: threading.Event, allocation: str = "auction",
          seed: int = 0, building: Building | None = None, sim_time: bool = False) -> None:
    """Coordinate until `stop` is set, giving each task to the lowest bidder ("auction") or by one of
    the benchmark's baselines (app.fleet.auction.chooser; "random" is seeded by `seed`); visitors are
    guided in `building`, if one is given; on the wall clock, or on a simulated world's (`sim_time`).
    Raises LinkError when the broker cannot be reached."""
    choose = chooser(allocation, seed)
    board = Board(journal)
    rounds = Rounds() if sim_time else None
    coordinator = Coordinator(board, rounds.now if rounds is not None else time.time, choose, building)
    link = Link(broker, COORDINATOR, password, LISTENS + ([CLOCKS] if sim_time else [])).connect()
    try:
        coordinate(link, coordinator, stop, rounds)
    finally:
        link.close()
        board.close()


def coordinate(link: Link, coordinator: Coordinator, stop: threading.Event, rounds: Rounds | None = None) -> None:
    """Move messages between `link` (connected, subscribed to LISTENS, and CLOCKS with `rounds`) and
    `coordinator` until `stop`: each as it comes, or with `rounds` (the coordinator's clock), those of
    a simulated world's round once it is complete, then the round's answer."""
    send(link, [coordinator.board_message()])  # what a newcomer reads first: the board as it is
    while not stop.is_set():
        message = link.take(POLL)
        if rounds is None:
            outs = coordinator.heard(message) if message is not None else []
            send(link, outs + coordinator.tick())
        elif message is not None and (done := rounds.heard(message)) is not None:
            outs = [out for heard in done.messages for out in coordinator.heard(heard)]
            send(link, outs + coordinator.tick() + [rounds.answer(done)])


def send(link: Link, outs: list) -> None:
    for out in outs:
        link.publish(out.topic, out.payload, retain=out.retain)
