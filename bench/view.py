"""What watching a mission in the browser costs it, and how fresh the page is.

The mission is the delivery to carol (missions/delivery.yaml --set person=carol, the default
building, seed 0: some 770 ticks of planning, navigation with localization and lidar, the elevator to
the second floor, a question to carol) run as `bwi run` runs it,
as fast as it can, with the trace recorded in memory both ways (the view reads it). Each round
runs it four ways, interleaved (each way first in turn), in this process:

- plain:   no view;
- browser: `--view` with Chromium (Debian's, headless, through Playwright) showing the live page
           from before the first tick to the end (loaded and settled before the first tick:
           the page's own loading is not counted): it draws the tree, the map with the lidar points and the
           event log for every frame it is sent;
- stalled: a page that stopped reading: a websocket client that opens the connection and then
           never reads what it is sent, so that the server's sends to it back up. (Chromium's
           own CPU throttling, Emulation.setCPUThrottlingRate, was tried first: it busy-waits a
           whole core, which measures a loaded machine, not a slow page);
- absent:  the server running, no page;
- foxglove: `--foxglove` (foxglove-sdk's WebSocket server behind bwi's front) with a viewer
           subscribed to every channel and reading all it is sent, in a process of its own as the
           Foxglove app is (a plain websocket client speaking Foxglove's protocol).

Figures (medians of R rounds; spread = (max - min) / median):
- view_vs_plain: ticks/s with the browser over ticks/s plain, same round. Goal >= 0.90.
- view_stalled_vs_plain, view_absent_vs_plain: the same for the stalled page and for no page.
- foxglove_vs_plain: ticks/s live to Foxglove over ticks/s plain, same round. Goal >= 0.90.
  tick_loop_in_foxglove_pct beside it: the share of the tick loop's wall time spent in the Foxglove
  channels (building the messages, logging them).
- tick_loop_in_view_pct: the share of the tick loop's wall time spent in the view's code (the
  feed timing itself): what the view costs the mission whatever the machine's noise.
- update_ms: the median time from a tick being recorded to the page having drawn it, for the
  newest tick of each frame (the page reports each drawing over the websocket, so this includes
  the way back). Goal <= 100 ms. update_ms_p90 beside it; update_oldest_ms: the same for the
  oldest tick of each frame (which waited for the frame: frames go at most 10 a second).

Chromium runs on the same two cores as the mission, as it does on a laptop.

    python bench/view.py [--rounds R] [--ways plain,foxglove,...] [--json FILE]
"""

from __future__ import annotations

import argparse
import base64
import io
import json
import os
import socket
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from playwright.sync_api import sync_playwright  # noqa: E402

from app.run.mission import load_mission  # noqa: E402
from app.run.runner import Runner  # noqa: E402
from app.view.foxglove_live import FoxgloveLive  # noqa: E402
from app.view.live import LiveFeed, Watched  # noqa: E402
from app.view.server import ViewServer  # noqa: E402

MISSION = Path(__file__).resolve().parents[1] / "missions" / "delivery.yaml"
CHROMIUM = "/usr/bin/chromium"
# A page keeps working for about a second after it has loaded (compiling its code, fonts, the first
# paints): the mission starts after that, so that what is measured is a page watching, not loading.
SETTLE = 1.5


def run_mission(browser, how: str) -> tuple[float, int, list[tuple[int, float, float]], float]:
    """Ticks/s and ticks of one delivery, (tick, newest latency, oldest latency) of each frame drawn, and
    the share of the tick loop's time spent in the view."""
    runner = Runner(load_mission(MISSION, {"person": "carol"}), trace_stream=io.StringIO(), keep_trace=False)
    feed = server = page = None
    stalled = live = viewer = None
    if how == "foxglove":
        live = FoxgloveLive(runner, port=0)
        viewer = FoxgloveViewer(live.start())
    elif how != "plain":
        feed = LiveFeed(Watched.of(runner))
        server = ViewServer(feed, "127.0.0.1", 0)
        url = server.start()
        if how == "stalled":
            stalled = stalled_page(server.port)
        if how == "browser":
            page = browser.new_page(viewport={"width": 1400, "height": 900})
            page.goto(url)
            # connected and loaded (the floor maps decoded, the first drawing done) before the first tick
            page.wait_for_function("window.bwiView.tree !== null && Object.values(window.bwiView.map.images)"
                                   ".every(image => image.complete)", timeout=60_000)
            page.evaluate("new Promise(done => requestAnimationFrame(() => requestAnimationFrame(done)))")
            time.sleep(SETTLE)
    result: dict[str, float] = {}

    def go() -> None:  # the mission on a thread of its own, as the page runs in its own process
        started = time.perf_counter()
        runner.run(after_tick=feed.tick if feed is not None else live.tick if live is not None else None)
        result["wall"] = time.perf_counter() - started
        result["rate"] = runner.ticks / result["wall"]
        result["ticks"] = runner.ticks
        if feed is not None:
            feed.end()
        if live is not None:
            live.end()

    worker = threading.Thread(target=go)
    worker.start()
    worker.join()
    drawn = []
    if page is not None:
        page.wait_for_function("window.bwiView.state.outcome !== 'running'", timeout=60_000)
        page.close()
    if server is not None:
        server.stop()
        drawn = list(feed.drawn.values())
    if stalled is not None:
        stalled.close()
    if live is not None:
        live.stop()
        viewer.close()
    spent = feed.spent if feed is not None else live.channels.spent if live is not None else 0.0
    return result["rate"], int(result["ticks"]), drawn, spent / result["wall"]


def stalled_page(port: int) -> socket.socket:
    """A websocket that is opened (the handshake read) and then never read from again."""
    page = socket.create_connection(("127.0.0.1", port))
    page.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # the kernel keeps little for it
    key = base64.b64encode(os.urandom(16)).decode()
    page.sendall((f"GET /ws HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                  f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
    answer = b""
    while b"\r\n\r\n" not in answer:
        answer += page.recv(1)
    assert answer.startswith(b"HTTP/1.1 101"), answer
    return page


VIEWER = """
import json, sys, websocket
ws = websocket.create_connection(sys.argv[1], subprotocols=["foxglove.sdk.v1"], timeout=120)
channels = []
while not channels:
    message = json.loads(ws.recv())
    channels = message.get("channels", []) if message.get("op") == "advertise" else []
ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": c["id"], "channelId": c["id"]} for c in channels]}))
print("subscribed", flush=True)
received = 0
try:
    while True:
        ws.recv()
        received += 1
except (websocket.WebSocketException, OSError):
    print(received, flush=True)
"""


class FoxgloveViewer:
    """A viewer of the live Foxglove server in a process of its own, as the Foxglove app is: subscribed
    to every channel and reading all it is sent (a plain websocket client speaking Foxglove's protocol)."""

    def __init__(self, url: str):
        self.process = subprocess.Popen([sys.executable, "-c", VIEWER, url], stdout=subprocess.PIPE, text=True)
        assert self.process.stdout.readline().strip() == "subscribed"

    def close(self) -> int:
        """The messages it received (it ends when the server closes its connection)."""
        received = int(self.process.stdout.readline() or 0)
        self.process.wait(timeout=60)
        return received


def spread(values: list[float]) -> float:
    return (max(values) - min(values)) / statistics.median(values) * 100


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--json", metavar="FILE")
    parser.add_argument("--ways", default="plain,browser,stalled,absent,foxglove",
                        help="which ways to run, plain first (default: all)")
    args = parser.parse_args()
    ways = tuple(args.ways.split(","))
    assert ways[0] == "plain", "--ways: plain first (the others are measured over it)"
    rates: dict[str, list[float]] = {w: [] for w in ways}
    shares: dict[str, list[float]] = {w: [] for w in ways}
    newest: list[float] = []
    oldest: list[float] = []
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, headless=True,
                                             args=["--no-sandbox"] if os.geteuid() == 0 else []) \
            if "browser" in ways else None
        run_mission(browser, "browser" if "browser" in ways else "plain")  # warm: imports, caches, the first page
        for round_ in range(args.rounds):
            for way in ways[round_ % len(ways):] + ways[:round_ % len(ways)]:  # each way first in turn
                rate, ticks, drawn, share = run_mission(browser, way)
                rates[way].append(rate)
                shares[way].append(share * 100)
                if way == "browser":
                    newest += [n * 1000 for _, n, _ in drawn]
                    oldest += [o * 1000 for _, _, o in drawn]
        if browser is not None:
            browser.close()
    median = {w: statistics.median(v) for w, v in rates.items()}
    ratios = {w: statistics.median([b / p for b, p in zip(rates[w], rates["plain"])]) for w in ways[1:]}
    names = {"browser": "view_vs_plain", "stalled": "view_stalled_vs_plain", "absent": "view_absent_vs_plain",
             "foxglove": "foxglove_vs_plain"}
    figures = {**{names[w]: round(ratios[w], 3) for w in ways[1:]}, "rounds": args.rounds,
               **{f"ticks_per_s_{w}": round(median[w], 1) for w in ways},
               **{f"ticks_per_s_{w}_spread_pct": round(spread(rates[w]), 1) for w in ways}}
    if "foxglove" in ways:
        each = [f / p for f, p in zip(rates["foxglove"], rates["plain"])]
        figures.update({"foxglove_vs_plain_spread_pct": round(spread(each), 1),
                        "foxglove_vs_plain_rounds": [round(r, 3) for r in each],
                        "tick_loop_in_foxglove_pct": round(statistics.median(shares["foxglove"]), 2)})
        print(f"live to Foxglove over plain, round by round: {', '.join(f'{r:.3f}' for r in each)}; the tick "
              f"loop's own time in the Foxglove channels (encoding, logging): {figures['tick_loop_in_foxglove_pct']} %")
    print(f"delivery to carol ({ticks} ticks), median of {args.rounds} interleaved rounds")
    print(f"{'run':24} {'ticks/s':>9} {'spread':>8} {'vs plain':>9} {'goal':>7}")
    goals = {"browser": ">= 0.90", "foxglove": ">= 0.90"}
    for way in ways:
        ratio = "" if way == "plain" else f"{ratios[way]:.3f}"
        print(f"{way:24} {median[way]:>9.1f} {spread(rates[way]):>7.1f}% {ratio:>9} {goals.get(way, ''):>7}")
    if "browser" in ways:
        deciles = statistics.quantiles(newest, n=10, method="inclusive")
        figures.update({"update_ms": round(statistics.median(newest), 1), "update_ms_p10": round(deciles[0], 1),
                        "update_ms_p90": round(deciles[-1], 1), "update_oldest_ms": round(statistics.median(oldest), 1),
                        "frames": len(newest), "tick_loop_in_view_pct": round(statistics.median(shares["browser"]), 2)})
        print(f"tick -> drawn (newest tick of a frame): median {figures['update_ms']} ms "
              f"(p10 {figures['update_ms_p10']}, p90 {figures['update_ms_p90']}; goal <= 100 ms) over "
              f"{len(newest)} frames; oldest tick of a frame: median {figures['update_oldest_ms']} ms")
        print(f"the tick loop's own time in the view (handing records and scans over): "
              f"{figures['tick_loop_in_view_pct']} % with the browser (median); the rest of any difference is "
              "the browser's and the server's use of the cores, and the machine's noise (see the spread)")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
