"""`bwi fleet ...`: several robots and one coordinator over MQTT (app/fleet). So far: `bwi fleet up`,
a local Mosquitto broker with a password for every member and an ACL of the contract."""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

EXIT_OK, EXIT_INVALID = 0, 2
DEFAULT_FOLDER = "fleet"


def _robots(text: str) -> list[str]:
    import re

    from app.fleet.broker import COORDINATOR, SUBMIT
    from app.fleet.contract import ROBOT_NAME

    names = [n for n in text.split(",") if n]
    bad = [n for n in names if not re.match(ROBOT_NAME, n) or n in (COORDINATOR, SUBMIT)]
    if not names or bad:
        raise argparse.ArgumentTypeError(f"robot names are lower case letters, digits and _ (up to 32, not "
                                         f"{COORDINATOR} or {SUBMIT}), separated by commas: not "
                                         f"{', '.join(bad) or repr(text)}")
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"a robot named twice in '{text}'")
    return names


def add_parser(sub: argparse._SubParsersAction) -> None:
    from app.cli_view import port_number

    fleet = sub.add_parser("fleet", help="several robots and a coordinator over MQTT (Mosquitto)")
    fsub = fleet.add_subparsers(dest="fleet_command", required=True, metavar="WHAT")
    up = fsub.add_parser("up", help="start a local MQTT broker for a fleet (until Ctrl-C)")
    up.add_argument("--robots", type=_robots, required=True, metavar="NAME,NAME,...",
                    help="the robots that may connect (each gets its own password and topics)")
    up.add_argument("--folder", default=DEFAULT_FOLDER, metavar="DIR",
                    help=f"where the broker's configuration, log and credentials.json go (default ./{DEFAULT_FOLDER})")
    up.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only)")
    up.add_argument("--port", type=port_number, default=1883, help="port to listen on (default 1883; 0: any free one)")


def fleet(args: argparse.Namespace) -> int:
    from app.cli_view import forever
    from app.fleet.broker import BrokerError, start_broker

    folder = Path(args.folder)
    try:
        broker = start_broker(folder, args.robots, args.port, args.host)
    except BrokerError as exc:
        print(f"bwi fleet up: {exc}", file=sys.stderr)
        return EXIT_INVALID
    print(f"broker at {broker.address} for {', '.join(args.robots)}; credentials in "
          f"{folder / 'credentials.json'}; Ctrl-C stops", flush=True)
    signal.signal(signal.SIGTERM, _interrupt)  # stopped by its pid: the broker goes with it
    try:
        forever()
    finally:
        broker.stop()
    return EXIT_OK


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt
