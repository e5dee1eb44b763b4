"""A Ray cluster of one head node on free loopback ports, started by `ray start --block` and
stopped by that process's pid (it takes its GCS, raylet and workers with it): the tests' cluster,
and bench/sweep.py's cluster that is already running.

Ray 2.61 and later refuse to start a cluster without an authentication token: the head gets one of
its own (a fresh random one, in RAY_AUTH_TOKEN), and this process takes it too, so that a sweep or a
benchmark that started the head connects to it (and any process it starts inherits it).

It listens on 127.0.0.2, a loopback address: Ray will not take 127.0.0.1 as a node's address (it
swaps in the machine's network address), and a sweep on one machine has no business on the network.
Elsewhere than Linux (where 127.0.0.2 may not be configured) it is 127.0.0.1.
"""

from __future__ import annotations

import hmac
import os
import secrets
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from hal.net import free_port

LOCAL_NODE_IP = "127.0.0.2" if sys.platform.startswith("linux") else None
READY = 120.0  # seconds for the head to come up on a slow machine (a wait for its word, not a sleep)
STOP = 60.0
TOKEN, MODE = "RAY_AUTH_TOKEN", "RAY_AUTH_MODE"  # token mode: the default from Ray 2.61, asked for in 2.52-2.60


@dataclass
class RayHead:
    process: subprocess.Popen
    address: str  # HOST:PORT of its GCS, for --address
    folder: Path
    deadline: float  # time.monotonic() by which it must be up
    token: str  # its authentication token (RAY_AUTH_TOKEN)

    def ready(self) -> bool:
        """Whether it is up yet; raise RuntimeError (and stop it) if it died or is late."""
        log = (self.folder / "head.log").read_text(encoding="utf-8", errors="replace")
        if "Ray runtime started" in log:
            return True
        if self.process.poll() is not None or time.monotonic() > self.deadline:
            self.stop()
            raise RuntimeError(f"ray start did not come up:\n{log[-3000:]}")
        return False

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)  # `ray start --block` then stops what it started
            try:
                self.process.wait(STOP)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)  # its own session: only what it started
                self.process.wait(STOP)
        shutil.rmtree(self.folder, ignore_errors=True)
        if hmac.compare_digest(os.environ.get(TOKEN, "").encode(), self.token.encode()):  # a secret: constant time
            del os.environ[TOKEN]
            os.environ.pop(MODE, None)


def _stop_with_parent() -> None:
    """In the child, before Ray starts: on Linux, a SIGTERM when the process that started it dies
    (a sweep killed with SIGKILL), so that no Ray is left running that nobody owns."""
    if sys.platform.startswith("linux"):
        import ctypes

        PR_SET_PDEATHSIG = 1
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


def start_ray_head(cpus: int = 2) -> RayHead:
    """Start the head and return once it is up."""
    host = LOCAL_NODE_IP or "127.0.0.1"
    port = free_port(host)
    folder = Path(tempfile.mkdtemp(prefix="ray-", dir="/tmp"))  # short: Ray's socket paths have a length limit
    beside = Path(sys.executable).with_name("ray")  # the one of this Python's Ray, even if not on PATH
    ray = str(beside) if beside.exists() else shutil.which("ray")
    if ray is None:
        raise RuntimeError("Ray's `ray` command is not installed beside this Python (pip install -e .)")
    command = [ray, "start", "--head", "--block", "--node-ip-address", host, "--port", str(port),
               "--num-cpus", str(cpus), "--include-dashboard", "false", "--disable-usage-stats",
               "--ray-client-server-port", str(free_port(host)), "--temp-dir", str(folder)]
    token = secrets.token_hex(32)
    environment = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0", MODE: "token", TOKEN: token}
    with open(folder / "head.log", "w", encoding="utf-8") as log:  # the child keeps its own copy
        process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                                   env=environment, preexec_fn=_stop_with_parent)
    head = RayHead(process, f"{host}:{port}", folder, time.monotonic() + READY, token)
    os.environ[MODE], os.environ[TOKEN] = "token", token
    while not head.ready():
        time.sleep(0.1)  # polling its log for its word that it is up
    return head
