"""Whether a Ray head answers at a cluster's address, found out within a bound of time in all.

`ray.init(address=...)` gives a head that does not answer minutes (its GCS client waits 5 s, then 5 s
for pubsub, 30 s for the cluster's id, and retries), and a plain connect with a timeout spends that
timeout on each address a name resolves to (IPv6 then IPv4: twice). Here one deadline covers it all:
looking the name up, connecting to each of its addresses, and hearing the head's first words. A Ray
head's GCS and its Ray Client server both speak gRPC, that is HTTP/2, which answers a client's
connection preface with its SETTINGS frame at once; something that takes the connection and says
nothing, or says something else, is not a Ray head.
"""

from __future__ import annotations

import os
import socket
import threading
import time

CONNECT_TIMEOUT = 10.0  # seconds for a cluster's head to answer, all told
# HTTP/2's client connection preface, then an empty SETTINGS frame (RFC 9113, 3.4 and 6.5).
PREFACE = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + bytes([0, 0, 0, 4, 0, 0, 0, 0, 0])
SETTINGS = 4  # the frame type a server's preface starts with


class Unanswered(Exception):
    """No Ray head answers at the address (the message says what happened)."""


def check_address(address: str, timeout: float = CONNECT_TIMEOUT) -> None:
    """Raise Unanswered unless a Ray head answers at `address` (HOST:PORT, ray://HOST:PORT) within
    `timeout` seconds; `auto` (a cluster this machine is part of, found by Ray) is not checked."""
    if address == "auto":
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    host = host.strip("[]")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise Unanswered(f"--address: '{address}' is not HOST:PORT, ray://HOST:PORT or auto")
    deadline = time.monotonic() + timeout
    error = ""
    for family, kind, proto, _, where in _resolve(host, int(port), deadline, timeout):
        left = deadline - time.monotonic()
        if left <= 0:
            break
        with socket.socket(family, kind, proto) as connection:
            connection.settimeout(left)
            try:
                connection.connect(where)
            except TimeoutError:
                error = f"nothing answered within {timeout:g} s"
                continue
            except OSError as exc:
                error = exc.strerror or str(exc) or type(exc).__name__
                continue
            _hear_a_head(connection, address, deadline, timeout)
            return
    raise Unanswered(f"no Ray cluster answers at {address}: {error or f'nothing answered within {timeout:g} s'}")


def _resolve(host: str, port: int, deadline: float, timeout: float) -> list[tuple]:
    """getaddrinfo, which has no timeout of its own, given what is left of the deadline."""
    found: list[tuple] = []
    failed: list[str] = []

    def look_up() -> None:
        try:
            found.extend(socket.getaddrinfo(host, port, type=socket.SOCK_STREAM))
        except OSError as exc:
            failed.append(exc.strerror or str(exc))

    looking = threading.Thread(target=look_up, daemon=True)  # left behind if the name service hangs
    looking.start()
    looking.join(max(0.0, deadline - time.monotonic()))
    if looking.is_alive():
        raise Unanswered(f"no Ray cluster answers at {host}:{port}: the name '{host}' was not found within "
                         f"{timeout:g} s")
    if failed:
        raise Unanswered(f"no Ray cluster answers at {host}:{port}: the name '{host}' is not known ({failed[0]})")
    return found


def _hear_a_head(connection: socket.socket, address: str, deadline: float, timeout: float) -> None:
    """Raise Unanswered unless what took the connection speaks HTTP/2 (gRPC) before the deadline."""
    if os.environ.get("RAY_USE_TLS", "0").lower() in ("1", "true"):  # a TLS head speaks only after a handshake
        return
    try:
        connection.settimeout(max(0.01, deadline - time.monotonic()))
        connection.sendall(PREFACE)
        header = b""
        while len(header) < 9:
            part = connection.recv(9 - len(header))
            if not part:
                break
            header += part
    except TimeoutError:
        raise Unanswered(f"no Ray cluster answers at {address}: something took the connection but said nothing "
                         f"within {timeout:g} s (a Ray head answers at once)") from None
    except OSError as exc:
        raise Unanswered(f"no Ray cluster answers at {address}: {exc.strerror or exc}") from None
    if len(header) < 9 or header[3] != SETTINGS:
        raise Unanswered(f"no Ray cluster answers at {address}: what listens there does not speak gRPC, as a Ray "
                         "head does")
