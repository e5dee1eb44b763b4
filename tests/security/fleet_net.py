"""What the fleet's security tests share: a real Mosquitto set up as `bwi fleet up` sets it up, plus a
`spy` user of the test's own (reads and writes everything, $SYS included) that sees what the broker
really delivers; raw MQTT 5 clients (paho, no reconnecting, no contract) to attack and observe with;
and `settle`, the wait without a sleep: a message a client sends to itself comes back after
everything the broker had already queued for it (one connection's messages arrive in order)."""

from __future__ import annotations

import base64
import hashlib
import secrets
import threading
from dataclasses import dataclass, field
from pathlib import Path

import paho.mqtt.client as mqtt
from paho.mqtt.packettypes import PacketTypes
from paho.mqtt.properties import Properties

from app.fleet.broker import Broker, run_broker, write_config
from hal.net import free_port

WAIT = 20.0  # seconds for what must come (a slow machine): a deadline on a queue, never a sleep
SPY = "spy"
SETTLED = "spy/settled"


def spied_broker(folder: Path, robots: list[str]) -> tuple[Broker, dict[str, str]]:
    """The fleet's broker for `robots` (its own configuration, untouched) with the test's spy added;
    the users' passwords, the spy's included."""
    port = free_port()
    users = write_config(folder, robots, port)
    users[SPY] = secrets.token_urlsafe(18)
    with open(folder / "passwd", "a") as passwd:
        passwd.write(_hashed(SPY, users[SPY]))
    with open(folder / "acl", "a") as acl:
        acl.write(f"user {SPY}\ntopic readwrite #\ntopic readwrite $SYS/#\n")
    return run_broker(folder, "127.0.0.1", port), users


def _hashed(user: str, password: str) -> str:
    # as mosquitto_passwd writes it; not broker.password_line, so that the attack tests also run
    # against the broker as it was before it was hardened (each of them must fail there)
    salt = secrets.token_bytes(12)
    digest = hashlib.pbkdf2_hmac("sha512", password.encode(), salt, 101, 64)
    return f"{user}:$7$101${base64.b64encode(salt).decode()}${base64.b64encode(digest).decode()}\n"


@dataclass
class Seen:
    topic: str
    payload: bytes
    retained: bool


@dataclass
class Raw:
    """One raw MQTT 5 client: what it received, its publishes' and subscriptions' outcomes."""

    user: str
    client: mqtt.Client
    messages: list[Seen] = field(default_factory=list)
    acks: dict[int, str] = field(default_factory=dict)  # publish mid -> reason ("Success", "Not authorized")
    granted: dict[int, list[str]] = field(default_factory=dict)  # subscribe mid -> reason per topic
    disconnects: list[str] = field(default_factory=list)
    changed: threading.Condition = field(default_factory=threading.Condition)

    def wait(self, holds, timeout: float = WAIT) -> bool:
        with self.changed:
            return self.changed.wait_for(holds, timeout)

    def publish(self, topic: str, payload: bytes, retain: bool = False) -> int:
        return self.client.publish(topic, payload, qos=1, retain=retain).mid

    def acked(self, mids: list[int]) -> dict[int, str]:
        """The broker's answer to each of `mids`, once all have come."""
        assert self.wait(lambda: all(m in self.acks for m in mids)), f"{self.user}: publishes never acknowledged"
        return {m: self.acks[m] for m in mids}

    def subscribe(self, topics: list[str]) -> list[str]:
        """Subscribe to each of `topics`; the broker's answer for each."""
        mids = [self.client.subscribe(t, qos=1)[1] for t in topics]
        assert self.wait(lambda: all(m in self.granted for m in mids)), f"{self.user}: subscriptions unanswered"
        return [self.granted[m][0] for m in mids]

    def settle(self) -> None:
        """Once this returns, all the broker had queued for us before has come (the spy only: it
        must be able to write and read SETTLED)."""
        token = secrets.token_hex(8).encode()
        self.client.publish(SETTLED, token, qos=1)
        assert self.wait(lambda: any(m.topic == SETTLED and m.payload == token for m in self.messages)), \
            f"{self.user}: its own message never came back"

    def close(self) -> None:
        self.client.disconnect()
        self.client.loop_stop()


def raw(broker: Broker, user: str, password: str, client_id: str | None = None, will: tuple[str, bytes] | None = None,
        subscriptions: list[str] = ()) -> Raw:
    """A raw client logged in as `user` (with `client_id`, if given: whatever it asks for), connected."""
    client = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2, client_id=client_id or f"{user}-{secrets.token_hex(3)}",
                         protocol=mqtt.MQTTv5)
    client.username_pw_set(user, password)
    if will is not None:
        client.will_set(will[0], will[1], qos=1, retain=True)
    member = Raw(user, client)
    connected = threading.Event()
    failure: list[str] = []

    def on_connect(c, userdata, flags, reason_code, properties) -> None:
        if reason_code.is_failure:
            failure.append(str(reason_code))
        connected.set()

    def on_message(c, userdata, message) -> None:
        with member.changed:
            member.messages.append(Seen(message.topic, message.payload, bool(message.retain)))
            member.changed.notify_all()

    def on_publish(c, userdata, mid, reason_code, properties) -> None:
        with member.changed:
            member.acks[mid] = str(reason_code)
            member.changed.notify_all()

    def on_subscribe(c, userdata, mid, reason_codes, properties) -> None:
        with member.changed:
            member.granted[mid] = [str(r) for r in reason_codes]
            member.changed.notify_all()

    def on_disconnect(c, userdata, flags, reason_code, properties) -> None:
        with member.changed:
            member.disconnects.append(str(reason_code))
            member.changed.notify_all()

    client.on_connect, client.on_message, client.on_publish = on_connect, on_message, on_publish
    client.on_subscribe, client.on_disconnect = on_subscribe, on_disconnect
    properties = Properties(PacketTypes.CONNECT)
    properties.SessionExpiryInterval = 0
    client.connect(broker.host, broker.port, keepalive=30, clean_start=True, properties=properties)
    client.loop_start()
    assert connected.wait(WAIT) and not failure, f"{user} not let in: {failure}"
    if subscriptions:
        member.subscribe(list(subscriptions))
    return member


def spy(broker: Broker, users: dict[str, str]) -> Raw:
    return raw(broker, SPY, users[SPY], subscriptions=["#", "$SYS/#"])
