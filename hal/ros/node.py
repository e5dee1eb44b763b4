"""The ROS transport of the client side: one rospy node per process, the master check, and topics
kept as their latest message with a watch for silence.

rospy allows one node per process and cannot be re-initialised, so `node()` starts it once and
later backends in the same process reuse it.
"""

from __future__ import annotations

import logging
import os
import socket
import threading
import time
from collections.abc import Callable
from typing import Any, Generic, TypeVar

import rosgraph
import rospy

from hal.interfaces import BackendError
from hal.ros.checks import guarded
from hal.ros.config import RosConfig

M = TypeVar("M")
NODE_NAME = "bwi"


class MasterUnreachable(BackendError):
    """No ROS master answers at ROS_MASTER_URI."""


class TopicSilent(BackendError):
    """A topic the robot needs has said nothing for too long."""


def check_master(timeout: float) -> str:
    """The master's URI if it answers within `timeout` seconds, else MasterUnreachable naming it."""
    uri = rosgraph.get_master_uri()
    old = socket.getdefaulttimeout()
    socket.setdefaulttimeout(timeout)
    try:
        rosgraph.Master(f"/{NODE_NAME}_check").getPid()
    except Exception as exc:  # noqa: BLE001 - any failure to talk to it means the same to the user
        raise MasterUnreachable(f"no ROS master answers at ROS_MASTER_URI={uri} within {timeout:g} s "
                                f"({type(exc).__name__}: {exc})") from None
    finally:
        socket.setdefaulttimeout(old)
    return uri


class MasterWatch:
    """Asks the master every second, on a thread of its own, whether it is still there: topics flow
    between nodes without it, but without a master nothing new connects (a robot restarting a
    driver, a move_base that comes back), so a mission must not go on as if all were well."""

    def __init__(self, timeout: float):
        self.timeout = timeout
        self.last_answer = time.monotonic()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, daemon=True)
        self._thread.start()

    def _watch(self) -> None:
        master = rosgraph.Master(f"/{NODE_NAME}_watch")
        while not self._stop.wait(1.0):
            try:
                master.getPid()
                self.last_answer = time.monotonic()
            except Exception:  # noqa: BLE001 - any failure to reach it is the same here: no answer
                pass

    def check(self) -> None:
        if time.monotonic() - self.last_answer > self.timeout:
            raise MasterUnreachable(f"the ROS master at ROS_MASTER_URI={rosgraph.get_master_uri()} has not "
                                    f"answered for {self.timeout:g} s")

    def stop(self) -> None:
        self._stop.set()


_started = threading.Lock()


def node(config: RosConfig) -> None:
    """Start this process's node (once), after making sure the master is there."""
    check_master(config.master_timeout)
    with _started:
        if not rospy.core.is_initialized():
            rospy.init_node(NODE_NAME, anonymous=True, disable_signals=True,
                            log_level=rospy.WARN if os.environ.get("BWI_ROS_DEBUG") is None else rospy.DEBUG)
            if os.environ.get("BWI_ROS_DEBUG") is None:
                # rospy logs every connection it makes at INFO, from its own threads, to Python's
                # root logger too: a mission's output (and a test's log capture) need none of it.
                for name in ("rospy", "rosout"):
                    logging.getLogger(name).setLevel(logging.WARNING)


def published(topic: str) -> bool:
    """Whether something publishes on `topic` (a service the robot side offers, say)."""
    try:
        return any(name == rospy.resolve_name(topic) for name, _ in rospy.get_published_topics())
    except Exception:  # noqa: BLE001 - the master not answering means nothing offered
        return False


def wait_connected(publisher: rospy.Publisher, timeout: float) -> bool:
    """Wait until someone subscribes to `publisher`: rospy drops what is published before (each
    subscriber connects on its own time after registering)."""
    deadline = time.monotonic() + timeout
    while publisher.get_num_connections() == 0:
        if time.monotonic() > deadline:
            return False
        time.sleep(0.01)
    return True


class Latest(Generic[M]):
    """A subscription that keeps the newest message that passes `check` (hal.ros.checks: one that
    does not is dropped, logged and counted, and the one before stays newest) and when it came, by
    `now` (the wall clock unless told: a robot's topics go by the run's ROS time, so a simulation
    that runs slow is not silent; a dropped message does not keep a topic from being silent)."""

    def __init__(self, topic: str, kind: type, check: Callable[[M], M], required: bool = False,
                 now: Callable[[], float] | None = None):
        self.topic, self.required = topic, required
        self._now = now or _wall
        self.message: M | None = None
        self.count = 0
        self._at = 0.0
        self._arrived = threading.Condition()
        self.subscriber = rospy.Subscriber(topic, kind, guarded(rospy.resolve_name(topic), check, self._on),
                                           queue_size=1)

    def _on(self, message: Any) -> None:
        with self._arrived:
            self.message, self._at = message, self._now()
            self.count += 1
            self._arrived.notify_all()

    def wait(self, timeout: float, until: Callable[[M], bool] = lambda message: True) -> M:
        """The newest message once one has come that satisfies `until`; TopicSilent after `timeout` s."""
        with self._arrived:
            if not self._arrived.wait_for(lambda: self.message is not None and until(self.message), timeout):
                raise TopicSilent(f"nothing on {self.topic} within {timeout:g} s")
            assert self.message is not None
            return self.message

    def silent_for(self) -> float:
        return self._now() - self._at if self.count else float("inf")

    def close(self) -> None:
        self.subscriber.unregister()


def _wall() -> float:
    return time.monotonic()
