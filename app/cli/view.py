"""`bwi run ... --view` (a page beside a running mission) and `bwi view --replay FILE` (a recorded run)."""

from __future__ import annotations

import argparse
import socket
import sys
import threading
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the parser stays light: the server's stack is imported when a view is opened
    from app.view.live import Watched
    from app.view.server import ViewServer

EXIT_OK, EXIT_INVALID = 0, 2
DEFAULT_PORT = 8765


def port_number(text: str) -> int:
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a port number") from None
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"{port} is not a port (0-65535; 0: any free one)")
    return port


def add_server_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--host", default="127.0.0.1",
                        help="address to serve the view on (default 127.0.0.1, this machine only; any other "
                             "needs the token bwi prints)")
    parser.add_argument("--port", type=port_number, default=DEFAULT_PORT,
                        help=f"the view's port (default {DEFAULT_PORT})")


def add_view_command(commands: argparse._SubParsersAction) -> None:
    view = commands.add_parser("view", help="watch a recorded run in the browser (a live one: bwi run ... --view)")
    view.add_argument("--replay", required=True, metavar="FILE",
                      help="a trace (bwi run --trace FILE.jsonl) or an MCAP file (bwi run --mcap FILE.mcap)")
    add_server_arguments(view)


def shown_url(server: ViewServer, page: str = "/") -> str:
    url = server.url(page)
    if server.host in ("0.0.0.0", "::"):  # every address: name this machine
        bound = f"[{server.host}]" if ":" in server.host else server.host
        url = url.replace(f"//{bound}:", f"//{socket.gethostname()}:", 1)
    return url


class LiveView:
    """The view of one run: started before its first tick, told after each, kept open after the end."""

    def __init__(self, run: Watched, host: str, port: int):
        from app.view.live import LiveFeed
        from app.view.server import ViewServer, new_token

        self.feed = LiveFeed(run)
        self.server = ViewServer(self.feed, host, port, new_token(host))

    def start(self, quiet: bool) -> None:
        self.server.start()
        robots = [r.name for r in self.feed.run.robots]
        print(f"view: {shown_url(self.server)}", file=sys.stderr, flush=True)
        for robot in robots:
            print(f"  {robot}'s touchscreen: {shown_url(self.server, f'/screen/{robot}')}", file=sys.stderr,
                  flush=True)

    def tick(self) -> None:
        self.feed.tick()

    def end(self) -> None:
        self.feed.end()

    def linger(self) -> None:
        """Keep the page up after the run until Ctrl-C, so it can still be looked at."""
        print(f"view open at {shown_url(self.server)} until Ctrl-C", file=sys.stderr, flush=True)
        forever()

    def stop(self) -> None:
        self.server.stop()


def view(args: argparse.Namespace) -> int:
    from app.view.replay import read_recording
    from app.view.server import ViewError, ViewServer, is_loopback, new_token

    recording = read_recording(args.replay)  # LoadError: nothing to show (cli prints it, exit 2)
    for problem in recording.problems:
        print(f"{problem} (the page shows what could be read)", file=sys.stderr)
    token = new_token(args.host)
    try:
        server = ViewServer(recording, args.host, args.port, token)
        server.start()
    except ViewError as exc:
        print(f"bwi view: {exc}", file=sys.stderr)
        return EXIT_INVALID
    last = recording.records[-1]["tick"]
    print(f"replay of {args.replay} (ticks 0-{last}): {shown_url(server)}", flush=True)
    if not is_loopback(args.host):
        print("  the token in the URL is needed to open it", flush=True)
    print("Ctrl-C stops", flush=True)
    try:
        forever()
    finally:
        server.stop()
    return EXIT_OK


def forever() -> None:
    """Until Ctrl-C (in slices, so that the signal is seen at once)."""
    never = threading.Event()
    try:
        while not never.wait(0.5):
            pass
    except KeyboardInterrupt:
        pass
