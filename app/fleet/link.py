"""One fleet member's MQTT 5 connection (paho-mqtt): log in with its user's password, leave a last
will, subscribe, publish checked payloads, and take in only messages that pass the contract.

paho runs the connection on a thread of its own and reconnects by itself when the broker goes away
and comes back (subscriptions are made again on every connect). Messages are checked there
(app.fleet.contract.read) and queued; the member takes them on its own thread with `take()`, so
nothing of the member runs on paho's thread. A refused message is logged with the reason and
dropped: a bad payload never stops the member.
"""

from __future__ import annotations

import logging
import queue
import socket
import threading
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass

import paho.mqtt.client as mqtt
from paho.mqtt.packettypes import PacketTypes
from paho.mqtt.properties import Properties

from app.fleet.contract import Message, Refused, read

log = logging.getLogger("bwi.fleet")
CONNECT_LIMIT = 15.0  # seconds for the broker to accept us
KEEPALIVE = 5  # seconds: a member gone without a word is noticed (its will sent) within 1.5 x this


class LinkError(RuntimeError):
    """The broker cannot be reached, or it refuses this user."""


@dataclass(frozen=True)
class Will:
    """What the broker publishes (retained) for us when we vanish without saying goodbye."""

    topic: str
    payload: bytes


def address(text: str) -> tuple[str, int]:
    """'HOST:PORT' as (host, port); raises ValueError."""
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ValueError(f"'{text}' is not HOST:PORT")
    return host.strip("[]"), int(port)


class Link:
    def __init__(self, broker: str, user: str, password: str, subscriptions: Iterable[str] = (),
                 will: Will | None = None, client_id: str | None = None):
        self.host, self.port = address(broker)
        self.user = user
        self.subscriptions = list(subscriptions)
        self.inbox: queue.Queue[Message] = queue.Queue()
        # Set (from paho's thread) whenever a message is queued: one who waits on several links at once
        # (the shared world, for the states sent) shares one event among them, instead of polling each.
        self.arrived = threading.Event()
        self.refused: list[tuple[str, str]] = []  # (topic, why) of what was dropped
        self.received: Counter[str] = Counter()  # messages that came, refused or not, by topic
        self.sent: Counter[str] = Counter()  # messages published, by topic
        self.denied: list[tuple[int, str]] = []  # (message id, reason) of our publishes the broker refused
        self._connected = threading.Event()
        self._failure = ""
        # Message ids published and not yet acknowledged (QoS 1), to wait for on close; and those whose
        # acknowledgement came before publish() returned. paho keeps what is published while the broker is
        # away and sends it on reconnect, so a message counts as sent when its acknowledgement comes.
        self._unacked: set[int] = set()
        self._acked_early: set[int] = set()
        self._acks = threading.Condition()
        self.connections = 0  # how often the broker accepted us (1 + reconnects), subscriptions and all
        self._awaited: set[int] = set()  # this connection's subscriptions not yet acknowledged
        # Never held while calling paho: paho calls our callbacks holding its own locks.
        self._connecting = threading.Condition()
        self.client = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2, client_id=client_id or user,
                                  protocol=mqtt.MQTTv5)
        self.client.username_pw_set(user, password)
        if will is not None:
            self.client.will_set(will.topic, will.payload, qos=1, retain=True)
        self.client.reconnect_delay_set(min_delay=0.1, max_delay=2)
        self.client.on_connect = self._on_connect
        self.client.on_subscribe = self._on_subscribe
        self.client.on_message = self._on_message
        self.client.on_publish = self._on_publish

    # -- connection ------------------------------------------------------------------------------

    def connect(self) -> "Link":
        properties = Properties(PacketTypes.CONNECT)
        properties.SessionExpiryInterval = 0
        try:
            self.client.connect(self.host, self.port, keepalive=KEEPALIVE, clean_start=True, properties=properties)
        except OSError as exc:
            raise LinkError(f"no MQTT broker answers at {self.host}:{self.port} ({exc.strerror or exc})") from None
        self.client.loop_start()
        if not self._connected.wait(CONNECT_LIMIT) or self._failure:
            self.client.loop_stop()
            raise LinkError(self._failure or f"the broker at {self.host}:{self.port} did not accept "
                                             f"'{self.user}' within {CONNECT_LIMIT:g} s")
        return self

    def _on_connect(self, client, userdata, flags, reason_code, properties) -> None:
        sock = client.socket()
        if sock is not None:  # small messages at once (no Nagle): a simulated world's round waits on them
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        if reason_code.is_failure:
            self._failure = f"the broker at {self.host}:{self.port} refused '{self.user}': {reason_code}"
            self._connected.set()
            return
        # Again after every reconnect; the connection counts once the broker has acknowledged them all
        # (a message published before that would not reach us). Acknowledgements come on this same
        # network thread, after this returns.
        mids = {client.subscribe(subscription, qos=1)[1] for subscription in self.subscriptions}
        with self._connecting:
            self._awaited = mids
        if not mids:
            self._accepted()

    def _on_subscribe(self, client, userdata, mid, reason_codes, properties) -> None:
        with self._connecting:
            if mid not in self._awaited:
                return
            self._awaited.discard(mid)
            if self._awaited:
                return
        self._accepted()

    def _accepted(self) -> None:
        with self._connecting:
            self.connections += 1
            self._connecting.notify_all()
        self._connected.set()

    def wait_connections(self, count: int, timeout: float = CONNECT_LIMIT) -> bool:
        """Whether the broker has accepted us `count` times (reconnects included) within `timeout` s."""
        with self._connecting:
            return self._connecting.wait_for(lambda: self.connections >= count, timeout=timeout)

    def close(self, linger: float = 5.0) -> None:
        """Disconnect once what we sent is acknowledged (up to `linger` seconds): nothing is lost."""
        if self._connected.is_set():
            with self._acks:
                self._acks.wait_for(lambda: not self._unacked, timeout=linger)
        self.client.disconnect()
        self.client.loop_stop()

    # -- messages --------------------------------------------------------------------------------

    def _on_message(self, client, userdata, message) -> None:
        self.received[message.topic] += 1
        try:
            self.inbox.put(read(message.topic, message.payload))
        except Refused as exc:
            self.refused.append((message.topic, str(exc)))
            log.error("refused a message: %s", exc)
        self.arrived.set()  # refused ones too: a waiter counting what came must look again

    def _on_publish(self, client, userdata, mid, reason_code, properties) -> None:
        if reason_code.is_failure:
            self.denied.append((mid, str(reason_code)))
        with self._acks:
            if mid in self._unacked:
                self._unacked.discard(mid)
                self._acks.notify_all()
            else:
                self._acked_early.add(mid)

    def publish(self, topic: str, payload: bytes, retain: bool = False) -> int:
        """Send (QoS 1); the message id, whose refusal by the broker (the ACL) lands in `denied`."""
        info = self.client.publish(topic, payload, qos=1, retain=retain)  # queued by paho while disconnected
        self.sent[topic] += 1
        with self._acks:
            if info.mid in self._acked_early:
                self._acked_early.discard(info.mid)
            else:
                self._unacked.add(info.mid)
        return info.mid

    def take(self, timeout: float | None = None) -> Message | None:
        """The next message that passed the contract, waiting up to `timeout` seconds (None: no wait)."""
        try:
            return self.inbox.get(timeout=timeout) if timeout else self.inbox.get_nowait()
        except queue.Empty:
            return None
