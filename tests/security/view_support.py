"""A live run with its view on 127.0.0.1 and a question waiting for the person here: what the view's
attack tests and its fuzzing surface aim at.

The robot drives the square mission (laps without end, so it ticks as long as it is told to); the
person's keyboard is the one the touchscreen types into, with a question asked on it, as on a
robot over ROS whose screen is this computer's (hal/terminal.py: the robot ticks while it waits).
The question stands apart from the run, so whatever a page answers, the robot's ticks are the
same as without a view: an answer taken is a line on the keyboard, for the test to read."""

from __future__ import annotations

import datetime
import ipaddress
import threading
from dataclasses import replace
from pathlib import Path

from app.run.mission import Limits, load_mission
from app.run.runner import Runner
from app.view.live import LiveFeed, Watched
from app.view.server import ViewServer
from hal.interfaces import Question
from hal.keyboard import Keyboard

REPO = Path(__file__).resolve().parents[2]
NAMES = "MAP robot.test 127.0.0.1, MAP evil.example 127.0.0.1"  # Chromium's --host-resolver-rules


def endless_square() -> Runner:
    mission = load_mission(REPO / "missions" / "square.yaml", {"laps": 1_000_000, "time_allowed": 1e9})
    return Runner(replace(mission, limits=Limits(seconds=1e9, ticks=10**9)), keep_trace=True)


class ViewedRun:
    """The run, its feed, its server (started) and the question asked (`asked`); `stop()` ends them."""

    def __init__(self, host: str = "127.0.0.1", token: str | None = None, tls: tuple[str, str] | None = None):
        self.runner = endless_square()
        self.keyboard = Keyboard()
        self.feed = LiveFeed(replace(Watched.of(self.runner), keyboard=self.keyboard))
        if host == "127.0.0.1" and tls is None:
            self.server = ViewServer(self.feed, "127.0.0.1", 0)
        else:  # a name browsers use, served from 127.0.0.1 (tests never leave it)
            self.server = ViewServer(self.feed, host, 0, token, bind="127.0.0.1", tls=tls)
        self.server.start()
        self.port = self.server.port
        self.asked = self.keyboard.ask("bwibot", "bwibot", Question("Take it?", "favour"), "screen")

    def answers(self) -> list[str]:
        """The answers taken (typed on the keyboard) since last asked."""
        typed = []
        while (line := self.keyboard.take()) is not None:
            typed.append(line[1])
        return typed

    def answered(self, within: float = 60.0) -> str | None:
        """The next answer taken, waiting for it up to `within` seconds (None if none came)."""
        got: list[str | None] = []
        waiting = threading.Thread(target=lambda: got.append(self.keyboard.wait()), daemon=True)
        waiting.start()
        waiting.join(within)
        return got[0] if got else None

    def stop(self) -> None:
        self.server.stop()
        self.runner.backend.close()


def self_signed(folder: Path, name: str = "robot.test") -> tuple[str, str]:
    """A throwaway certificate for `name` and 127.0.0.1, and its key: (cert.pem, key.pem) in `folder`."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import NameOID

    key = ec.generate_private_key(ec.SECP256R1())
    subject = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, name)])
    now = datetime.datetime.now(datetime.timezone.utc)
    cert = (x509.CertificateBuilder().subject_name(subject).issuer_name(subject).public_key(key.public_key())
            .serial_number(x509.random_serial_number()).not_valid_before(now - datetime.timedelta(days=1))
            .not_valid_after(now + datetime.timedelta(days=1))
            .add_extension(x509.SubjectAlternativeName([x509.DNSName(name),
                                                        x509.IPAddress(ipaddress.ip_address("127.0.0.1"))]),
                           critical=False)
            .add_extension(x509.BasicConstraints(ca=True, path_length=None), critical=True)
            .sign(key, hashes.SHA256()))
    cert_file, key_file = folder / "cert.pem", folder / "key.pem"
    cert_file.write_bytes(cert.public_bytes(serialization.Encoding.PEM))
    key_file.write_bytes(key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                                           serialization.NoEncryption()))
    return str(cert_file), str(key_file)
