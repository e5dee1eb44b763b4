"""Starting ROS processes from Python, as roslaunch would: a rosmaster on a free loopback port and
`bwi sim serve`, each its own process, waited for until it answers and stopped by its pid. The
benchmarks and the tests use it; a user starts the same two by hand (README)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
import xmlrpc.client
from dataclasses import dataclass
from pathlib import Path

from hal.net import free_port

ROSMASTER = "/usr/bin/rosmaster"
START_LIMIT = 30.0  # seconds a process may take to answer on a slow machine
PROJECT = Path(__file__).resolve().parents[2]


@dataclass
class Master:
    process: subprocess.Popen
    uri: str
    env: dict[str, str]  # the environment a node of this master runs in

    def stop(self) -> None:
        stop(self.process)


def start_master(home: Path) -> Master:
    """`rosmaster --core -p PORT` on 127.0.0.1 (logs under `home`), answering before this returns."""
    port = free_port()
    uri = f"http://127.0.0.1:{port}/"
    env = {**os.environ, "ROS_MASTER_URI": uri, "ROS_HOSTNAME": "127.0.0.1", "ROS_HOME": str(home)}
    env.pop("ROS_IP", None)
    with open(home / "rosmaster.log", "w") as log:
        process = subprocess.Popen([ROSMASTER, "--core", "-p", str(port)], env=env, stdout=log,
                                   stderr=subprocess.STDOUT)
    deadline = time.monotonic() + START_LIMIT
    proxy = xmlrpc.client.ServerProxy(uri)
    while True:
        try:
            proxy.getPid("/launch")
            return Master(process, uri, env)
        except OSError:
            if process.poll() is not None or time.monotonic() > deadline:
                stop(process)
                raise RuntimeError(f"rosmaster did not answer at {uri}: see {home / 'rosmaster.log'}") from None
            time.sleep(0.05)  # polling for the server to come up


def serve(master: Master, *args: str) -> subprocess.Popen:
    """`bwi sim serve ARGS` on this master, returned once it says it is serving. Its messages go to a
    log file beside the master's (a pipe nobody reads would fill and stall it)."""
    home = Path(master.env["ROS_HOME"])
    log = home / f"serve-{len(list(home.glob('serve-*')))}.log"
    with open(log, "w") as errors:
        process = subprocess.Popen([sys.executable, "-m", "app", "sim", "serve", *args], env=master.env,
                                   cwd=PROJECT, stdout=subprocess.PIPE, stderr=errors, text=True)
    assert process.stdout is not None
    line = process.stdout.readline()
    if not line.startswith("serving"):
        stop(process)
        raise RuntimeError(f"bwi sim serve did not start: {line}{log.read_text()}")
    return process


def stop(process: subprocess.Popen) -> None:
    """Stop a process we started, by its pid: SIGTERM, then SIGKILL if it lingers."""
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    for stream in (process.stdout, process.stderr):
        if stream is not None:
            stream.close()
