"""A local Mosquitto broker for the fleet (`bwi fleet up`): its configuration, users and ACL written
into a folder of its own (its owner's only), started on a loopback port, waited for until it
answers, stopped by pid.

Nobody connects without a password (the password file holds them hashed, as `mosquitto_passwd`
does), and a client's id is its user name (`use_username_as_clientid`): holding one member's
password, nobody can take another member's session (and fire its last will). Each user gets its
part of the contract (app.fleet.contract) and nothing else, least privilege (P = bwi/v1):

    user          writes                                reads
    coordinator   P/<robot>/{task,reservation},         P/<robot>/{state,connection,bid,report,
                  P/fleet/{tasks,reservations,          reserve,visitor,clock}, P/fleet/submit
                  guidance,round}
    submit        P/fleet/submit                        P/fleet/tasks (what became of its tasks)
    watch, view   -                                     P/fleet/{tasks,reservations,guidance,
                                                        round}, P/<robot>/{state,connection,report}
    <robot>       P/<robot>/{state,connection,bid,      P/<robot>/{task,reservation} (its own orders
                  report,reserve,visitor,clock} (its    and answers only), P/<other>/state (where
                  will is its connection)               the others are, to give way: app.fleet.peers),
                                                        P/fleet/round (a simulated world's rounds)

<robot> is each robot named when the broker is set up, spelled out (no wildcards): a robot reads no
other robot's orders and writes as no other robot; nobody reads or writes outside bwi/v1 ($SYS
included). `watch` is for `bwi fleet status` and dashboards, `view` for the web view of `bwi fleet sim --view`:
they can see, not act (two users, so that neither takes the other's login). One connection
per user at a time: a second login with the same user takes the first one's place.

The users' passwords go to `credentials.json` in the folder, which `bwi fleet ...` commands are
pointed at with `--credentials`. Secrets are written 0600 from their first byte
(world.storage.write_atomically: mkstemp's mode, whatever the umask), each a new file put in the place
of the old one.
"""

from __future__ import annotations

import base64
import getpass
import hashlib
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
from world.storage import write_atomically

MOSQUITTO = shutil.which("mosquitto") or "/usr/sbin/mosquitto"
START_LIMIT = 15.0  # seconds for the broker to answer
COORDINATOR, SUBMIT, WATCH, VIEW = "coordinator", "submit", "watch", "view"
ROLES = (COORDINATOR, SUBMIT, WATCH, VIEW)  # the users that are not robots
HASH_ITERATIONS = 101  # as mosquitto_passwd: the passwords are random tokens, not words to guess


class BrokerError(RuntimeError):
    """The broker cannot be started or reached."""


def acl(robots: list[str]) -> str:
    """The ACL file: each user's topics, spelled out (see the table above)."""
    def on(robot: str, *kinds: str) -> list[str]:
        return [f"{PREFIX}/{robot}/{kind}" for kind in kinds]

    reads = {COORDINATOR: [t for r in robots for t in on(r, "state", "connection", "bid", "report", "reserve",
                                                          "visitor", "clock")]
             + [f"{PREFIX}/fleet/submit"],
             SUBMIT: [f"{PREFIX}/fleet/tasks"],
             WATCH: [f"{PREFIX}/fleet/tasks", f"{PREFIX}/fleet/reservations", f"{PREFIX}/fleet/guidance",
                     f"{PREFIX}/fleet/round"]
             + [t for r in robots for t in on(r, "state", "connection", "report")]}
    writes = {COORDINATOR: [t for r in robots for t in on(r, "task", "reservation")]
              + [f"{PREFIX}/fleet/tasks", f"{PREFIX}/fleet/reservations", f"{PREFIX}/fleet/guidance",
                 f"{PREFIX}/fleet/round"],
              SUBMIT: [f"{PREFIX}/fleet/submit"], WATCH: [], VIEW: []}
    reads[VIEW] = reads[WATCH]
    for robot in robots:
        reads[robot] = (on(robot, "task", "reservation") + [f"{PREFIX}/fleet/round"]
                        + [t for other in robots if other != robot for t in on(other, "state")])
        writes[robot] = on(robot, "state", "connection", "bid", "report", "reserve", "visitor", "clock")
    lines: list[str] = []
    for user in [*ROLES, *robots]:
        lines += [f"user {user}", *(f"topic read {t}" for t in reads[user]),
                  *(f"topic write {t}" for t in writes[user]), ""]
    return "\n".join(lines)


def password_line(user: str, password: str) -> str:
    """`user:hash` as mosquitto_passwd writes it (PBKDF2-SHA512, `$7$`): the password never on disk."""
    salt = secrets.token_bytes(12)
    digest = hashlib.pbkdf2_hmac("sha512", password.encode(), salt, HASH_ITERATIONS, 64)
    return f"{user}:$7${HASH_ITERATIONS}${base64.b64encode(salt).decode()}${base64.b64encode(digest).decode()}\n"


def private_folder(folder: Path) -> None:
    """`folder`, made if missing, its owner's only (0700): what is in it cannot be listed or opened by others."""
    folder.mkdir(parents=True, exist_ok=True, mode=0o700)
    folder.chmod(0o700)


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
    bad = [r for r in robots if not re.match(ROBOT_NAME, r) or r in ROLES]
    if bad:
        raise BrokerError(f"not a robot's name: {', '.join(bad)} (lower case letters, digits and _, up to 32; "
                          f"not {', '.join(ROLES)})")
    private_folder(folder)
    kept = kept_passwords(folder)  # a fleet brought up again: its members' passwords still work
    users = {user: kept.get(user) or secrets.token_urlsafe(18) for user in [*ROLES, *robots]}
    passwd = folder / "passwd"
    write_atomically(passwd, "".join(password_line(user, password) for user, password in users.items()))
    (folder / "acl").write_text(acl(robots))
    (folder / "mosquitto.conf").write_text("\n".join([
        # started as root, mosquitto would become the user `mosquitto`, who cannot read this folder
        f"user {getpass.getuser()}",
        "per_listener_settings false", "allow_anonymous false", f"password_file {passwd}",
        f"acl_file {folder / 'acl'}", "persistence false", f"log_dest file {folder / 'mosquitto.log'}",
        "log_type error", "log_type warning", "log_type notice", f"listener {port} {host}",
        # a client's id is its user name: nobody takes another member's session (and fires its will).
        # A listener's setting: after its `listener` line, or it is silently not applied.
        "use_username_as_clientid true", "max_packet_size 1048576",
        # small messages at once, not held back for an acknowledgement (Nagle's algorithm): a simulated
        # world's round is a few of them to the coordinator and back, and would wait 40 ms each way
        "set_tcp_nodelay true", ""]))
    credentials = {"broker": f"{host}:{port}", "users": users}
    write_atomically(folder / "credentials.json", json.dumps(credentials, indent=1) + "\n")
    return users


def kept_passwords(folder: Path) -> dict[str, str]:
    """The passwords of the users in `folder`'s credentials.json, if it has a readable one."""
    try:
        users = json.loads((folder / "credentials.json").read_text()).get("users")
    except (OSError, ValueError, AttributeError):
        return {}
    if not isinstance(users, dict):
        return {}
    return {user: password for user, password in users.items()
            if isinstance(password, str) and len(password) >= 16}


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
        # as Mosquitto binds: a port left in TIME_WAIT by a broker just stopped is free for it
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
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

