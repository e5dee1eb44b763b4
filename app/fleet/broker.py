"""A local Mosquitto broker for the fleet (`bwi fleet up`): its configuration, users and ACL written
into a folder of its own, started on a loopback port, waited for until it answers, stopped by pid.

Nobody connects without a password (the password file holds them hashed by `mosquitto_passwd`), and
the ACL gives each user only its part of the contract (app.fleet.contract):

- a robot (user = its name) writes its own state, connection, bids and reports, and reads its own
  orders and the task board;
- `coordinator` reads and writes everything under bwi/v1;
- `submit` (bwi fleet submit / status, or any client given its password) writes tasks and reads the
  board and the robots' states.

The users' passwords go to `credentials.json` in the folder (readable by its owner only), which
`bwi fleet ...` commands are pointed at with `--credentials`.
"""

from __future__ import annotations

import getpass
import json
import re
import secrets
import shutil
import socket
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

from app.fleet.contract import PREFIX, ROBOT_NAME
from hal.net import free_port

MOSQUITTO = shutil.which("mosquitto") or "/usr/sbin/mosquitto"
MOSQUITTO_PASSWD = shutil.which("mosquitto_passwd") or "/usr/bin/mosquitto_passwd"
START_LIMIT = 15.0  # seconds for the broker to answer
COORDINATOR, SUBMIT = "coordinator", "submit"


class BrokerError(RuntimeError):
    """The broker cannot be started or reached."""


def acl(robots: list[str]) -> str:
    lines = [f"user {COORDINATOR}", f"topic readwrite {PREFIX}/#", "",
             f"user {SUBMIT}", f"topic write {PREFIX}/fleet/submit", f"topic read {PREFIX}/fleet/tasks",
             f"topic read {PREFIX}/+/state", f"topic read {PREFIX}/+/connection", ""]
    for robot in robots:
        lines += [f"user {robot}"]
        lines += [f"topic write {PREFIX}/{robot}/{kind}" for kind in ("state", "connection", "bid", "report")]
        lines += [f"topic read {PREFIX}/{robot}/task", f"topic read {PREFIX}/fleet/tasks", ""]
    return "\n".join(lines) + "\n"


@dataclass
class Broker:
    """A running broker: where it listens, its folder (configuration, log, credentials)."""

    process: subprocess.Popen
    host: str
    port: int
    folder: Path

    @property
    def address(self) -> str:
        return f"{self.host}:{self.port}"

    def credentials(self) -> dict[str, str]:
        return json.loads((self.folder / "credentials.json").read_text())

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


def write_config(folder: Path, robots: list[str], port: int, host: str = "127.0.0.1") -> dict[str, str]:
    """The broker's files in `folder`: mosquitto.conf, passwd (hashed), acl, credentials.json."""
    bad = [r for r in robots if not re.match(ROBOT_NAME, r) or r in (COORDINATOR, SUBMIT)]
    if bad:
        raise BrokerError(f"not a robot's name: {', '.join(bad)} (lower case letters, digits and _, up to 32; "
                          f"not {COORDINATOR} or {SUBMIT})")
    folder.mkdir(parents=True, exist_ok=True)
    users = {user: secrets.token_urlsafe(18) for user in [COORDINATOR, SUBMIT, *robots]}
    passwd = folder / "passwd"
    passwd.write_text("".join(f"{user}:{password}\n" for user, password in users.items()))
    passwd.chmod(0o600)
    subprocess.run([MOSQUITTO_PASSWD, "-U", str(passwd)], check=True, capture_output=True)
    (folder / "acl").write_text(acl(robots))
    (folder / "mosquitto.conf").write_text("\n".join([
        # started as root, mosquitto would become the user `mosquitto`, who cannot read this folder
        f"user {getpass.getuser()}",
        "per_listener_settings false", "allow_anonymous false", f"password_file {passwd}",
        f"acl_file {folder / 'acl'}", "persistence false", f"log_dest file {folder / 'mosquitto.log'}",
        "log_type error", "log_type warning", "log_type notice", f"listener {port} {host}",
        "max_packet_size 1048576", ""]))
    credentials = folder / "credentials.json"
    credentials.touch(mode=0o600)
    credentials.write_text(json.dumps({"broker": f"{host}:{port}", "users": users}, indent=1) + "\n")
    return users


def start_broker(folder: Path, robots: list[str], port: int = 0, host: str = "127.0.0.1") -> Broker:
    """Mosquitto on `host:port` (0: a free port) for `robots`, answering before this returns."""
    if not Path(MOSQUITTO).exists():
        raise BrokerError("Mosquitto is not installed (scripts/install-debian.sh installs Debian's)")
    if port and not _free(host, port):
        raise BrokerError(f"port {port} is in use on {host} (a Mosquitto of the system, perhaps): choose "
                          "another with --port")
    port = port or free_port(host)
    write_config(folder, robots, port, host)
    return run_broker(folder, host, port)


def _free(host: str, port: int) -> bool:
    with socket.socket() as s:
        try:
            s.bind((host, port))
        except OSError:
            return False
    return True


def run_broker(folder: Path, host: str, port: int) -> Broker:
    """Mosquitto with the configuration already in `folder` (a broker started again keeps its users)."""
    with open(folder / "mosquitto.out", "a") as out:
        process = subprocess.Popen([MOSQUITTO, "-c", str(folder / "mosquitto.conf")], stdout=out,
                                   stderr=subprocess.STDOUT)
    broker = Broker(process, host, port, folder)
    deadline = time.monotonic() + START_LIMIT
    while True:
        if process.poll() is not None:
            raise BrokerError(f"mosquitto stopped at once: {(folder / 'mosquitto.out').read_text()}"
                              f"{_log(folder)}")
        try:
            with socket.create_connection((host, port), timeout=1.0):
                return broker
        except OSError:
            if time.monotonic() > deadline:
                broker.stop()
                raise BrokerError(f"mosquitto did not answer on {host}:{port} within {START_LIMIT:g} s") from None
            time.sleep(0.05)  # waiting for another process to listen


def _log(folder: Path) -> str:
    log = folder / "mosquitto.log"
    return log.read_text()[-2000:] if log.exists() else ""

