"""`bwi run --foxglove`: a running mission served live through foxglove-sdk's WebSocket server, read
by a plain websocket client (websocket-client) speaking Foxglove's protocol (the subprotocol
foxglove-sdk 0.30 speaks, `foxglove.sdk.v1`): the channels' advertisements, their messages decoded
with the schemas advertised, the same channels an MCAP of the run holds; a viewer that joins late
still gets the maps and the scene. And the front's rules, tried as attacks: another Host, another
site's Origin, no token or a wrong one off loopback are refused; the Foxglove app's origin is not; the
SDK's own server cannot be reached at 127.0.0.1 around the front."""

import base64
import io
import ipaddress
import json
import struct
import threading

import foxglove
import pytest
import websocket
from mcap.records import Schema
from mcap_protobuf.decoder import DecoderFactory

from app.cli import main
from app.run.mission import load_mission
from app.run.runner import Runner
from app.view.foxglove_gate import FoxgloveGate
from app.view.foxglove_live import FoxgloveLive
from tests.test_mcap import EXPECTED, TF_TREE

PROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA = 0x01  # a binary frame: opcode, subscription id (uint32), log time (uint64), payload


class Viewer:
    """A plain websocket client that subscribes to every channel advertised and keeps what it receives."""

    def __init__(self, url: str):
        self.ws = websocket.create_connection(url, subprotocols=[PROTOCOL], timeout=60)
        self.info = json.loads(self.ws.recv())
        self.channels = {}
        while not self.channels:
            message = json.loads(self.ws.recv())
            if message["op"] == "advertise":
                self.channels = {c["id"]: c for c in message["channels"]}
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": i, "channelId": i}
                                                                       for i in self.channels]}))
        self.received: list[tuple[str, int, bytes]] = []  # (topic, log time, payload)
        self.arrived = threading.Condition()
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self) -> None:
        while True:
            try:
                frame = self.ws.recv()
            except (websocket.WebSocketException, OSError):
                return
            if isinstance(frame, bytes) and frame[0] == MESSAGE_DATA:
                subscription, log_time = struct.unpack_from("<IQ", frame, 1)
                topic = self.channels[subscription]["topic"]
                with self.arrived:
                    self.received.append((topic, log_time, frame[13:]))
                    self.arrived.notify_all()

    def wait_for(self, *topics: str) -> bool:
        """Until a message of each topic has come (on subscribing, the maps, mounts and scene are sent)."""
        with self.arrived:
            return self.arrived.wait_for(lambda: set(topics) <= {t for t, _, _ in self.received}, timeout=60)

    def wait_until(self, done) -> bool:
        """Until `done()` holds of what has come (what was sent before a stop may still be on its way)."""
        with self.arrived:
            return self.arrived.wait_for(done, timeout=60)

    def topics(self) -> dict[str, str]:
        return {c["topic"]: c["schemaName"] for c in self.channels.values()}

    def decoded(self, topic: str) -> list:
        (channel,) = [c for c in self.channels.values() if c["topic"] == topic]
        schema = Schema(id=channel["id"], name=channel["schemaName"], encoding=channel["schemaEncoding"],
                        data=base64.b64decode(channel["schema"]))
        decode = DecoderFactory().decoder_for(channel["encoding"], schema)
        return [decode(payload) for t, _, payload in self.received if t == topic]

    def close(self) -> None:
        self.ws.close()
        self.reader.join(timeout=30)


def around_the_front_is_nothing(live: FoxgloveLive) -> None:
    """The SDK's server (no Origin checked) is on a loopback address of its own, not 127.0.0.1 where a
    page in a browser here could find its port: a client there meets no Foxglove server."""
    inner = live.gate.settings["inner_host"]
    assert ipaddress.ip_address(inner).is_loopback and inner != "127.0.0.1"
    try:
        ws = websocket.create_connection(f"ws://127.0.0.1:{live.server.port}/", subprotocols=[PROTOCOL], timeout=5)
    except (websocket.WebSocketException, OSError):
        return
    try:  # the port is someone else's on 127.0.0.1: whatever it is, it is not this run's server
        assert "bwi" not in str(ws.recv())
    except (websocket.WebSocketException, OSError):
        pass
    finally:
        ws.close()


def test_a_running_mission_reaches_a_plain_websocket_client_in_foxglove_s_protocol():
    runner = Runner(load_mission("missions/square.yaml"), trace_stream=io.StringIO(), keep_trace=False)
    live = FoxgloveLive(runner, port=0, backlog=1_000_000)  # a backlog that drops nothing: every message counted
    url = live.start()
    try:
        assert url.startswith("ws://127.0.0.1:") and "token" not in url  # loopback: no token
        around_the_front_is_nothing(live)
        viewer = Viewer(url)
        assert viewer.info["op"] == "serverInfo" and viewer.info["name"] == "bwi square"
        assert viewer.topics() == {**EXPECTED, "/trace": "bwi.TraceRecord"}  # the MCAP's channels
        assert viewer.wait_for("/map/1")  # subscribed: the maps are sent again on subscribing
        runner.run(after_tick=live.tick)
        live.end()
        ticks = runner.ticks
        # everything sent has reached it before the server stops: every record, and the last burst's pose
        assert viewer.wait_until(lambda: sum(t == "/trace" for t, _, _ in viewer.received) >= ticks)
        end = json.loads([p for t, _, p in viewer.received if t == "/trace"][-1])["time"]

        def ended() -> bool:
            poses = viewer.decoded("/bwibot/pose")
            return bool(poses) and abs(poses[-1].timestamp.seconds + poses[-1].timestamp.nanos / 1e9 - end) < 1e-6

        assert viewer.wait_until(ended)
        late = Viewer(url)  # joins after the end: what lasts is sent to it on subscribing
        assert late.wait_for("/map/1", "/map/2", "/tf_static", "/scene")
    finally:
        live.stop()
    viewer.close()
    late.close()
    counts = {}
    for topic, _, _ in viewer.received:
        counts[topic] = counts.get(topic, 0) + 1
    records = [json.loads(payload) for topic, _, payload in viewer.received if topic == "/trace"]
    assert [r["tick"] for r in records] == list(range(1, ticks + 1))  # every record (record 0 came before)
    assert counts["/tree"] == sum(len(r.get("status", {})) for r in records)  # every node's every change
    assert counts["/events"] == sum(len(r.get("events", [])) for r in records)
    # where the robot is: the latest of each burst (at most ten a second), and where it ended
    assert 0 < counts["/tf"] == counts["/bwibot/pose"] <= ticks and 0 < counts["/bwibot/scan"] <= counts["/tf"]
    assert counts["/map/1"] >= 1 and counts["/tf_static"] >= 1 and counts["/scene"] > 1
    poses = viewer.decoded("/bwibot/pose")
    last = records[-1]["time"]
    assert poses[-1].frame_id == "map" and poses[-1].timestamp.seconds + poses[-1].timestamp.nanos / 1e9 == \
        pytest.approx(last, abs=1e-6)
    edges = {(t.parent_frame_id, t.child_frame_id) for topic in ("/tf", "/tf_static")
             for m in viewer.decoded(topic) for t in m.transforms}
    assert edges == TF_TREE
    grid = viewer.decoded("/map/1")[0]
    assert grid.frame_id == "map" and {f.name for f in grid.fields} == {"occupancy", "red", "green", "blue", "alpha"}
    log_times = [t for _, t, _ in viewer.received]
    assert log_times[-1] - live.channels.base_ns == round(records[-1]["time"] * 1e9)  # the wall clock's, as in MCAP
    (snapshot,) = late.decoded("/scene")
    ids = {e.id for e in snapshot.entities}
    assert "footprint/bwibot" in ids and "door/d1_lab" in ids and "person/alice" in ids


@pytest.fixture
def guarded():
    """The SDK's server behind a front for the name robot.test (listening on 127.0.0.1), with a token."""
    context = foxglove.Context()
    server = foxglove.start_server(host="127.0.0.1", port=0, context=context, name="guarded")
    gate = FoxgloveGate(server.port, "robot.test", 0, "127.0.0.1", None, "s3cret-token")
    gate.start()
    yield gate
    gate.stop()
    server.stop()


def attempt(gate: FoxgloveGate, host: str, query: str = "", origin: str | None = None, ca: str | None = None) -> int:
    """The status a websocket upgrade to the front gets (101: let through, answered by the SDK); over TLS
    when `ca` (the certificate to trust) is given."""
    scheme, tls = ("wss", {"ca_certs": ca}) if ca else ("ws", None)
    try:
        ws = websocket.create_connection(f"{scheme}://127.0.0.1:{gate.port}/{query}", host=host, origin=origin,
                                         subprotocols=[PROTOCOL], timeout=30, suppress_origin=origin is None,
                                         sslopt=tls)
    except websocket.WebSocketBadStatusException as refused:
        return refused.status_code
    info = json.loads(ws.recv())
    ws.close()
    assert info["op"] == "serverInfo" and info["name"] == "guarded"
    return 101


def test_the_front_lets_in_only_its_name_its_token_and_the_foxglove_app(guarded):
    name = f"robot.test:{guarded.port}"
    assert attempt(guarded, name, "?token=s3cret-token") == 101
    assert attempt(guarded, name, "?token=s3cret-token", origin="https://app.foxglove.dev") == 101
    assert attempt(guarded, name, "?token=s3cret-token", origin=f"http://{name}") == 101  # a page of its own
    assert attempt(guarded, f"evil.test:{guarded.port}", "?token=s3cret-token") == 421  # DNS rebinding
    assert attempt(guarded, name, "?token=s3cret-token", origin="https://evil.test") == 403  # another site's page
    assert attempt(guarded, name) == 401  # no token
    assert attempt(guarded, name, "?token=s3cret-tokeN") == 401
    assert attempt(guarded, name, "?token=s3cret-token%00") == 401
    assert [status for status, _ in guarded.refusals(5)] == [421, 403, 401, 401, 401]


def test_on_loopback_no_token_is_needed_and_other_names_and_sites_are_still_refused():
    context = foxglove.Context()
    server = foxglove.start_server(host="127.0.0.1", port=0, context=context, name="guarded")
    gate = FoxgloveGate(server.port, "127.0.0.1", 0)
    gate.start()
    try:
        assert gate.token is None
        assert attempt(gate, f"127.0.0.1:{gate.port}") == 101
        assert attempt(gate, f"localhost:{gate.port}") == 101
        assert attempt(gate, f"attacker.test:{gate.port}") == 421
        assert attempt(gate, f"127.0.0.1:{gate.port}", origin="http://attacker.test") == 403
    finally:
        gate.stop()
        server.stop()


def test_over_tls_the_front_speaks_wss_and_keeps_its_rules(tmp_path):
    from tests.security.view_support import self_signed

    cert, key = self_signed(tmp_path)
    context = foxglove.Context()
    server = foxglove.start_server(host="127.0.0.1", port=0, context=context, name="guarded")
    gate = FoxgloveGate(server.port, "robot.test", 0, "127.0.0.1", (cert, key), "s3cret-token")
    try:
        assert gate.start() == f"wss://robot.test:{gate.port}/?token=s3cret-token"
        name = f"robot.test:{gate.port}"
        assert attempt(gate, name, "?token=s3cret-token", ca=cert) == 101
        assert attempt(gate, name, "?token=s3cret-token", origin="https://app.foxglove.dev", ca=cert) == 101
        assert attempt(gate, name, "?token=s3cret-token", origin=f"http://{name}", ca=cert) == 403  # not https
        assert attempt(gate, name, ca=cert) == 401
    finally:
        gate.stop()
        server.stop()


def test_a_front_off_loopback_without_a_token_cannot_be_made():
    from app.view.server import ViewError

    with pytest.raises(ViewError, match="needs a token"):
        FoxgloveGate(1, "robot.test", 0, "0.0.0.0")


def test_bwi_run_foxglove_serves_and_ends_with_the_run(capsys):
    short = ["square", "--set", "laps=1", "--set", "side=0.5"]
    assert main(["run", *short, "--foxglove", "0", "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "foxglove: ws://127.0.0.1:" in err
    assert main(["run", *short, "--foxglove", "0", "--port", "9999"]) == 2
    assert "Foxglove's port is --foxglove PORT" in capsys.readouterr().err
    assert main(["run", *short, "--foxglove", "0", "--host", "robot.test", "--bind", "127.0.0.1", "--quiet"]) == 0
    assert "?token=" in capsys.readouterr().err  # off loopback by name: its token in the URL printed
