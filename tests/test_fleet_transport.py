"""The fleet's transport with a real Mosquitto on a free loopback port (started and stopped by its
pid): passwords and the ACL keep each robot to its own topics, a robot that vanishes is marked
offline by its last will, members reconnect to a broker that comes back, and the payload parser
refuses whatever is not the contract (hypothesis) without ever raising anything else."""

import json
import signal
import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.fleet import contract as c
from app.fleet.broker import run_broker, start_broker
from app.fleet.link import Link, LinkError, Will
from tests.conftest import REPO

pytestmark = pytest.mark.needs("mosquitto")
WAIT = 20.0  # seconds for a message to arrive (a slow machine); a queue wait, never a sleep


@pytest.fixture
def broker(tmp_path):
    started = start_broker(tmp_path / "broker", ["r1", "r2"])
    yield started
    started.stop()


def state(robot: str, x: float = 1.0) -> bytes:
    return c.write("state", robot=robot, time=1.0, pose={"x": x, "y": 2.0, "theta": 0.0, "floor": "1"},
                   busy=False, task=None, node=None)


def member(broker, user: str, *subscriptions: str, will: Will | None = None) -> Link:
    return Link(broker.address, user, broker.credentials()["users"][user], subscriptions, will).connect()


def test_a_robot_publishes_only_its_own_state_and_reads_only_its_own_orders(broker):
    coordinator = member(broker, "coordinator", f"{c.PREFIX}/+/state")
    r1 = member(broker, "r1", c.topic("task", "r1"), c.topic("task", "r2"))  # asks for r2's orders too
    r2 = member(broker, "r2", c.topic("task", "r2"))
    try:
        forged = r1.publish(c.topic("state", "r2"), state("r2"))  # r1 pretending to be r2
        r1.publish(c.topic("state", "r1"), state("r1"))
        got = coordinator.take(WAIT)
        assert got is not None and (got.kind, got.robot) == ("state", "r1")  # the forged one never came
        assert coordinator.take(0.5) is None
        assert (forged, "Not authorized") in r1.denied
        order = c.write("task", order="call", task="t1", mission="delivery", params={"person": "alice"})
        coordinator.publish(c.topic("task", "r2"), order)
        coordinator.publish(c.topic("task", "r1"), order)
        mine = r1.take(WAIT)
        assert mine is not None and mine.robot == "r1"  # r2's order, sent first, did not reach r1
        assert r2.take(WAIT).robot == "r2"
        submitter = member(broker, "submit")
        denied = submitter.publish(c.topic("state", "r1"), state("r1"))
        submitter.publish(c.topic("submit"), c.write("submit", mission="delivery", params={"person": "bob"}))
        submitter.close()
        assert coordinator.take(0.5) is None and (denied, "Not authorized") in submitter.denied
    finally:
        for link in (coordinator, r1, r2):
            link.close()
    with pytest.raises(LinkError, match="refused 'r1': Not authorized"):
        Link(broker.address, "r1", "not its password").connect()
    with pytest.raises(LinkError, match="refused 'r3'"):
        Link(broker.address, "r3", "anything").connect()  # a robot the broker does not know


AGENT = """
import signal, sys
sys.path.insert(0, {repo!r})
from app.fleet import contract as c
from app.fleet.link import Link, Will
link = Link({address!r}, "r1", {password!r}, will=Will(c.topic("connection", "r1"),
            c.write("connection", robot="r1", state="offline"))).connect()
link.publish(c.topic("connection", "r1"), c.write("connection", robot="r1", state="online"), retain=True)
print("connected", flush=True)
signal.pause()
"""


def test_a_robot_killed_is_marked_offline_by_its_last_will(broker):
    coordinator = member(broker, "coordinator", f"{c.PREFIX}/+/connection")
    script = AGENT.format(repo=str(REPO), address=broker.address, password=broker.credentials()["users"]["r1"])
    agent = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        assert agent.stdout.readline().strip() == "connected"
        assert coordinator.take(WAIT).body["state"] == "online"
        agent.send_signal(signal.SIGKILL)
        agent.wait()
        offline = coordinator.take(WAIT)
        assert offline is not None and (offline.robot, offline.body["state"]) == ("r1", "offline")
        late = member(broker, "watch", f"{c.PREFIX}/+/connection")  # retained: a newcomer learns it
        assert late.take(WAIT).body["state"] == "offline"
        late.close()
    finally:
        agent.kill()
        agent.wait()
        agent.stdout.close()
        coordinator.close()


def test_members_reconnect_to_a_broker_that_comes_back(broker):
    coordinator = member(broker, "coordinator", f"{c.PREFIX}/+/state")
    r1 = member(broker, "r1")
    broker.stop()
    # while the broker is away, publishing goes on (paho keeps the messages; the second publish once
    # raised "Message publish failed: The client is not currently connected" and ended the coordinator)
    for x in (1.5, 2.5):
        r1.publish(c.topic("state", "r1"), state("r1", x=x))
    again = run_broker(broker.folder, broker.host, broker.port)  # the same users and port
    try:
        assert r1.wait_connections(2, WAIT) and coordinator.wait_connections(2, WAIT)  # each on its own
        r1.publish(c.topic("state", "r1"), state("r1", x=3.0))
        seen = []
        while (got := coordinator.take(WAIT)) is not None and got.body["pose"]["x"] != 3.0:
            seen.append(got.body["pose"]["x"])  # its subscription made again: what was kept may come first
        assert got is not None and set(seen) <= {1.5, 2.5}
    finally:
        r1.close()
        coordinator.close()
        again.stop()


@pytest.mark.parametrize("topic_name, payload, why", [
    ("bwi/v1/r1/state", b"{not json", "not JSON"),
    ("bwi/v1/r1/state", state("r1").replace(b'"time":1.0', b'"time":1e999'), "1e999 overflows to inf"),
    ("bwi/v1/r1/state", state("r1").replace(b'"time":1.0', b'"time":NaN'), "NaN is not a number JSON has"),
    ("bwi/v1/r1/state", b"x" * (c.MAX_PAYLOAD + 1), "more than 65536"),
    ("bwi/v1/r1/state", json.dumps({"v": 2}).encode(), "version 2; this fleet speaks 1"),
    ("bwi/v1/r1/state", state("r2"), "says it is from 'r2'"),
    ("bwi/v1/R1/state", state("r1"), "'R1' is not a robot's name"),
    ("bwi/v1/r1/orders", state("r1"), "no such topic"),
    ("bwi/v2/r1/state", state("r1"), "not a bwi/v1 topic"),
    ("bwi/v1/r1/state", json.dumps({"v": 1, "robot": "r1", "time": -1, "pose": {}, "busy": 1}).encode(),
     "bwi/v1/r1/state: "),
])
def test_payloads_off_the_contract_are_refused_with_the_reason(topic_name, payload, why):
    with pytest.raises(c.Refused, match=None) as refused:
        c.read(topic_name, payload)
    assert why in str(refused.value)


kinds = st.sampled_from(c.ROBOT_KINDS + c.FLEET_KINDS)
json_values = st.recursive(st.none() | st.booleans() | st.floats(allow_nan=False) | st.integers() | st.text(),
                           lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(), inner, max_size=4),
                           max_leaves=20)


@settings(max_examples=300, deadline=None)
@given(kind=kinds, robot=st.sampled_from(["r1", "fleet", "R2", "x" * 40]),
       payload=st.one_of(st.binary(max_size=200), json_values.map(lambda v: json.dumps(v).encode()),
                         st.fixed_dictionaries({"v": st.just(1)}, optional={
                             "robot": st.sampled_from(["r1", "r2", 7]), "task": st.text(max_size=8),
                             "order": st.sampled_from(["call", "assign", "go"]), "cost": json_values,
                             "mission": st.text(max_size=8), "state": st.text(max_size=8)})
                         .map(lambda d: json.dumps(d).encode())))
def test_the_parser_takes_the_contract_or_refuses_never_anything_else(kind, robot, payload):
    try:
        message = c.read(f"bwi/v1/{robot}/{kind}", payload)
    except c.Refused:
        return
    assert message.body["v"] == 1 and message.kind == kind
    assert message.robot in (None, "r1") and message.body.get("robot", message.robot) == message.robot


def test_bwi_fleet_up_serves_a_broker_until_stopped_by_its_pid(tmp_path):
    import socket

    from hal.net import free_port

    folder, port = tmp_path / "fleet", free_port()
    up = subprocess.Popen([sys.executable, "-m", "app", "fleet", "up", "--robots", "r1,r2,r3", "--folder", str(folder),
                           "--port", str(port)], cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = up.stdout.readline()
        assert line.startswith(f"broker at 127.0.0.1:{port} for r1, r2, r3; credentials in {folder}")
        credentials = folder / "credentials.json"
        assert credentials.stat().st_mode & 0o077 == 0  # its owner's only
        users = json.loads(credentials.read_text())["users"]
        assert set(users) == {"coordinator", "submit", "watch", "view", "r1", "r2", "r3"}
        Link(f"127.0.0.1:{port}", "r3", users["r3"]).connect().close()
        up.send_signal(signal.SIGTERM)
        assert up.wait(WAIT) == 0
    finally:
        up.kill()
        up.wait()
        up.stdout.close()
        up.stderr.close()
    with pytest.raises(ConnectionRefusedError), socket.create_connection(("127.0.0.1", port), timeout=2):
        pass  # the broker went with it


def test_a_taken_port_and_bad_robot_names_are_refused_before_anything_starts(tmp_path, capsys):
    import socket

    from app.cli import main

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["fleet", "up", "--robots", "r1", "--folder", str(tmp_path), "--port", str(port)]) == 2
    assert f"port {port} is in use on 127.0.0.1" in capsys.readouterr().err
    for names in ("R1", "r1,r1", "coordinator"):
        with pytest.raises(SystemExit) as exit_:
            main(["fleet", "up", "--robots", names])
        assert exit_.value.code == 2 and capsys.readouterr().err.startswith("usage: bwi fleet up")


def test_a_fleet_brought_up_again_keeps_its_members_passwords_and_its_port(tmp_path):
    first = start_broker(tmp_path / "fleet", ["r1", "r2"])
    users = first.credentials()["users"]
    r1 = Link(first.address, "r1", users["r1"]).connect()
    first.stop()
    again = start_broker(tmp_path / "fleet", ["r1", "r2", "r3"], first.port)  # the port just left (TIME_WAIT)
    try:
        kept = again.credentials()["users"]
        assert {user: kept[user] for user in users} == users and kept["r3"] not in users.values()
        assert r1.wait_connections(2, WAIT)  # r1 comes back by itself, with the password it had
    finally:
        r1.close()
        again.stop()
