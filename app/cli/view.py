"""`bwi run ... --view` (a page beside a running mission) and `bwi view --replay FILE` (a recorded run)."""

from __future__ import annotations

import argparse
import sys
import threading
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the parser stays light: the server's stack is imported when a view is opened
    from app.view.live import Watched
    from app.view.server import Source, ViewServer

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
    parser.add_argument("--host", default="127.0.0.1", metavar="NAME",
                        help="the name or address browsers open the view by (default 127.0.0.1, this machine "
                             "only); it answers to no other, and any but loopback needs the token bwi prints")
    parser.add_argument("--bind", metavar="ADDRESS",
                        help="the address to listen on (default: --host when it is an address, 127.0.0.1 for "
                             "localhost, every address for any other name)")
    parser.add_argument("--port", type=port_number, default=DEFAULT_PORT,
                        help=f"the view's port (default {DEFAULT_PORT})")
    parser.add_argument("--tls", nargs=2, metavar=("CERT", "KEY"),
                        help="serve HTTPS and WSS with this certificate and its key (PEM files)")


def add_view_command(commands: argparse._SubParsersAction) -> None:
    view = commands.add_parser("view", help="watch a recorded run in the browser (a live one: bwi run ... --view)")
    view.add_argument("--replay", metavar="FILE",
                      help="a trace (bwi run --trace FILE.jsonl), an MCAP file (bwi run --mcap FILE.mcap) or a ROS 1 "
                           "bag of a robot's topics (rosbag record: amcl_pose or tf, scan, tf_static, map, floor)")
    view.add_argument("--foxglove-layout", metavar="FILE",
                      help="write the Foxglove layout for bwi's MCAP files and live server (map, scans, scene, "
                           "tree log) to FILE (for --replay's floors and robots, else the default building's), "
                           "and exit")
    add_server_arguments(view)
    view.set_defaults(view_parser=view)


def shown_url(server: ViewServer, page: str = "/") -> str:
    return server.url(page)  # 0.0.0.0 or ::, every address: the server names this machine


def open_server(source: Source, host: str, port: int, bind: str | None, tls: list[str] | None) -> ViewServer:
    """A view of `source` started (ViewError when it cannot be), with a warning when it is plain HTTP off
    loopback: then its token and everything on the page cross the network unencrypted."""
    from app.view.server import ViewServer, new_token

    server = ViewServer(source, host, port, new_token(host, bind), bind, tuple(tls) if tls else None)
    server.start()
    if server.token is not None and server.ssl is None:
        print(f"bwi: warning: the view for {host} is plain HTTP: its token and the page cross the network "
              "unencrypted (--tls CERT KEY serves HTTPS)", file=sys.stderr, flush=True)
    return server


class LiveView:
    """The view of one run: started before its first tick, told after each, kept open after the end."""

    def __init__(self, run: Watched, host: str, port: int, bind: str | None = None, tls: list[str] | None = None):
        from app.view.live import LiveFeed

        self.feed = LiveFeed(run)
        self.place = (host, port, bind, tls)
        self.server: ViewServer | None = None

    def start(self, quiet: bool) -> None:
        self.server = open_server(self.feed, *self.place)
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
        if self.server is not None:
            self.server.stop()


def view(args: argparse.Namespace) -> int:
    from app.view.replay import read_recording
    from app.view.server import ViewError

    if args.replay is None and args.foxglove_layout is None:  # as argparse says a required option is missing
        args.view_parser.error("the following arguments are required: --replay (or --foxglove-layout)")
    if args.foxglove_layout is not None:
        return write_foxglove_layout(args.foxglove_layout, args.replay)
    recording = read_recording(args.replay)  # LoadError: nothing to show (cli prints it, exit 2)
    for problem in recording.problems:
        print(f"{problem} (the page shows what could be read)", file=sys.stderr)
    try:
        server = open_server(recording, args.host, args.port, args.bind, args.tls)
    except ViewError as exc:
        print(f"bwi view: {exc}", file=sys.stderr)
        return EXIT_INVALID
    last = recording.records[-1]["tick"]
    print(f"replay of {args.replay} (ticks 0-{last}): {shown_url(server)}", flush=True)
    if server.token is not None:
        print("  the token in the URL is needed to open it (once: the browser keeps it)", flush=True)
    print("Ctrl-C stops", flush=True)
    try:
        forever()
    finally:
        server.stop()
    return EXIT_OK


def write_foxglove_layout(path: str, replay: str | None) -> int:
    from app.view.foxglove_layout import default_layout, layout, write_layout
    from app.view.replay import read_recording

    if replay is not None:
        recording = read_recording(replay)
        made = layout(sorted(recording.scene.floors), list(recording.records[0].get("robots") or ["bwibot"]))
    else:
        made = default_layout()
    try:
        write_layout(path, made)
    except OSError as exc:
        print(f"bwi view: --foxglove-layout {path}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_INVALID
    print(f"Foxglove layout written to {path} (Foxglove: Layouts, Import from file)", flush=True)
    return EXIT_OK


def forever() -> None:
    """Until Ctrl-C (in slices, so that the signal is seen at once)."""
    never = threading.Event()
    try:
        while not never.wait(0.5):
            pass
    except KeyboardInterrupt:
        pass
