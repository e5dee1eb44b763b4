"""A running mission served live to Foxglove (`bwi run ... --foxglove [PORT]`), and a served simulation
(`bwi sim serve --foxglove [PORT]`): foxglove-sdk's WebSocket server sends app/run/foxglove_channels.py's
channels, the same an MCAP of the run holds (a served world: app/run/foxglove_sim.py's, the world's part
of them), behind app/view/foxglove_gate.py (the web view's Host, Origin and token rules).

Logging into the server never makes a tick wait: the messages go out in bursts, at most ten a second
of wall time (a burst wakes the server's sending thread once, where each message alone would, and
take the tick loop's core from it each time), each burst with every record, event, node status and
scene change since the last, and the robots' transforms, poses and scans as they are then (the
file has them at every tick; a viewer draws ten a second); the SDK queues each viewer's messages and
drops the oldest for one that does not keep up. A viewer that connects late is sent, on subscribing,
what lasts (the maps, the mounts, the scene as it is now); log times are the wall clock's (the
run's start plus the mission's time), as in the MCAP.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import foxglove
from foxglove.websocket import ChannelView, Client, ServerListener

from app.run.foxglove_channels import RunChannels
from app.run.foxglove_sim import SimChannels
from app.run.foxglove_world import WorldChannels
from app.view.foxglove_gate import FoxgloveGate, inner_address
from app.view.guard import new_token

if TYPE_CHECKING:
    from hal.sim.robot import SimBackend

DEFAULT_PORT = 8766  # beside the web view's 8765 (Foxglove's own default), so that both can run
BURST = 0.1  # seconds of wall time between the bursts of messages sent (as the web view's frames, 10 Hz at most)


class _Resender(ServerListener):
    """foxglove-sdk's ServerListener: a viewer subscribing to a channel is sent what lasts on it."""

    def __init__(self, channels: WorldChannels):
        self.channels = channels
        self.subscribed: list[str] = []  # topics, in the order viewers subscribed (a test reads it)

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        self.subscribed.append(channel.topic)
        self.channels.resend(channel.topic)


class LiveServer:
    """The live server of a world's channels (logged into `context`): `start`, `tick` after each
    tick or step, `stop` at the end."""

    def __init__(self, name: str, context: foxglove.Context, channels: WorldChannels, host: str = "127.0.0.1",
                 port: int = DEFAULT_PORT, bind: str | None = None, tls: list[str] | tuple[str, str] | None = None,
                 backlog: int | None = None):
        """`backlog`: the messages queued for each viewer before the oldest are dropped (the SDK's 1024)."""
        self.name = name
        self.context = context
        self.channels = channels
        self.listener = _Resender(self.channels)
        self.place = (host, port, bind, tuple(tls) if tls else None)
        self.backlog = backlog
        self.server: foxglove.WebSocketServer | None = None
        self.gate: FoxgloveGate | None = None

    def start(self) -> str:
        """The URL a viewer opens (ViewError when the front cannot listen there)."""
        host, port, bind, tls = self.place
        for inner in (inner_address(), "127.0.0.1"):  # a loopback address of its own where the system has one
            try:
                self.server = foxglove.start_server(name=self.name, host=inner, port=0, context=self.context,
                                                    server_listener=self.listener, message_backlog_size=self.backlog)
                break
            except RuntimeError:
                if inner == "127.0.0.1":
                    raise
        try:
            self.gate = FoxgloveGate(self.server.port, host, port, bind, tls, new_token(host, bind), inner)
            return self.gate.start()
        except BaseException:
            self.server.stop()
            raise

    def tick(self) -> None:
        self.channels.tick()

    def end(self) -> None:
        """The run is over: its last burst sent (the server stays up until `stop`)."""
        self.channels.flush()

    def stop(self) -> None:
        """The SDK's server first: it closes its viewers' connections (through the front), then the front."""
        self.channels.flush()
        if self.server is not None:
            self.server.stop()
        if self.gate is not None:
            self.gate.stop()


class FoxgloveLive(LiveServer):
    """The live server of one run: started before its first tick, `tick` after each, `stop` at the end."""

    def __init__(self, runner: Any, host: str = "127.0.0.1", port: int = DEFAULT_PORT, bind: str | None = None,
                 tls: list[str] | tuple[str, str] | None = None, start_ns: int | None = None,
                 backlog: int | None = None):
        context = foxglove.Context()
        channels = RunChannels(context, runner, time.time_ns() if start_ns is None else start_ns, every=BURST)
        super().__init__(f"bwi {runner.mission.name}", context, channels, host, port, bind, tls, backlog)


class FoxgloveSim(LiveServer):
    """The live server of a served simulation (`backend`, stepped by hal/serve's SimServer: `tick`
    after each step), its log times the wall clock's from when it was made."""

    def __init__(self, backend: SimBackend, host: str = "127.0.0.1", port: int = DEFAULT_PORT,
                 bind: str | None = None, tls: list[str] | tuple[str, str] | None = None,
                 backlog: int | None = None):
        context = foxglove.Context()
        channels = SimChannels(context, backend, time.time_ns() - round(backend.world.now * 1e9), every=BURST)
        super().__init__(f"bwi sim {backend.world.building.name}", context, channels, host, port, bind, tls, backlog)
