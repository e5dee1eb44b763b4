"""A Ray cluster of one head node on free loopback ports, started by `ray start --block` and
stopped by that process's pid (it takes its GCS, raylet and workers with it): for the tests, and for
bench/sweep.py's sweep on a cluster that is already running.

It listens on 127.0.0.2, as a sweep's own local Ray does (app/sweep/pool.py says why not 127.0.0.1).
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from app.sweep.pool import LOCAL_NODE_IP
from hal.net import free_port

READY = 120.0  # seconds for the head to come up on a slow machine (a wait for its word, not a sleep)
STOP = 60.0


@dataclass
class RayHead:
    process: subprocess.Popen
    address: str  # HOST:PORT of its GCS, for --address
    folder: Path

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)  # `ray start --block` then stops what it started
            try:
                self.process.wait(STOP)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)  # its own session: only what it started
                self.process.wait(STOP)
        shutil.rmtree(self.folder, ignore_errors=True)


def start_ray_head(cpus: int = 2) -> RayHead:
    host = LOCAL_NODE_IP or "127.0.0.1"
    port = free_port(host)
    folder = Path(tempfile.mkdtemp(prefix="ray-", dir="/tmp"))  # short: Ray's socket paths have a length limit
    ray = str(Path(sys.executable).with_name("ray"))
    command = [ray, "start", "--head", "--block", "--node-ip-address", host, "--port", str(port),
               "--num-cpus", str(cpus), "--include-dashboard", "false", "--disable-usage-stats",
               "--ray-client-server-port", str(free_port(host)), "--temp-dir", str(folder)]
    log = open(folder / "head.log", "w+", encoding="utf-8")
    process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                               env={**os.environ, "RAY_USAGE_STATS_ENABLED": "0"})
    head = RayHead(process, f"{host}:{port}", folder)
    deadline = time.monotonic() + READY
    while "Ray runtime started" not in (folder / "head.log").read_text(encoding="utf-8", errors="replace"):
        if process.poll() is not None or time.monotonic() > deadline:
            text = (folder / "head.log").read_text(encoding="utf-8", errors="replace")
            head.stop()
            raise RuntimeError(f"ray start did not come up:\n{text[-3000:]}")
        time.sleep(0.1)  # polling its log for its word that it is up
    return head
