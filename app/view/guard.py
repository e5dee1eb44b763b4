"""Who may talk to the view, and how often a page may answer (issue 40).

- Names. A view answers to the names it was started for, each with its port: on loopback
  127.0.0.1, localhost and [::1]; with `--host NAME` that name only (NAME is the name or address
  the browsers use; `0.0.0.0` or `::` stand for this machine's own name). Every request whose Host
  header is another name gets 421 (a page of another site that had its name point here, DNS
  rebinding), and any request carrying an Origin that is not one of these names gets 403 (a
  browser always sends Origin on a websocket; a client that sends none is not a browser, cannot
  be made to act for someone, and meets the same Host and token checks as any other).
- Where it listens is apart from the name (`--bind`): by default the name itself when it is an
  address, 127.0.0.1 for a loopback name, every address (0.0.0.0) for any other name. So a view
  for `robot.test` can listen on 127.0.0.1 (a test, a reverse proxy) and still check its name.
- Token. A view that is not on loopback, by name or by address, needs the token it was made
  with. The URL bwi prints carries it once (`?token=`): that first load sets it as a cookie
  (HttpOnly, SameSite=Strict, Secure over TLS) and is sent on to the same URL without it, so
  the token stays out of the history and of any Referer. A client that is not a browser may send
  `?token=` with any request instead. The static files (scripts, styles) hold nothing secret and
  need no token; every request still has its Host checked.
- Requests another site's page makes (Sec-Fetch-Site not same-origin) other than navigating to a
  page are refused, and no page may be framed: another site cannot read a map, a picture or the
  touchscreen, nor put the touchscreen under a decoy to be clicked.
- Answers. A page may send ANSWERS answers in a burst and ANSWERS a second after that; the rest
  are dropped, each with its reason logged (logger `bwi.view`, like every refusal).
"""

from __future__ import annotations

import hmac
import ipaddress
import logging
import secrets
import socket
from dataclasses import dataclass, field

log = logging.getLogger("bwi.view")

LOOPBACK_NAMES = ("127.0.0.1", "localhost", "[::1]")
EVERY_ADDRESS = ("0.0.0.0", "::")
ANSWERS = 3  # a page's answers a second (and its burst): a person taps one per question
PAGES = ("/", "/screen/")  # where the token in the URL is exchanged for the cookie
OPEN = ("/static/", "/favicon.ico")  # no token needed: nothing secret there


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def is_address(host: str) -> bool:
    try:
        ipaddress.ip_address(host.strip("[]"))
        return True
    except ValueError:
        return False


def bind_address(host: str) -> str:
    """Where a view for the name `host` listens unless told (`--bind`)."""
    if is_loopback(host):
        return "127.0.0.1" if host == "localhost" else host.strip("[]")
    return host.strip("[]") if is_address(host) else "0.0.0.0"


def needs_token(host: str, bind: str | None = None) -> bool:
    return not (is_loopback(host) and is_loopback(bind or bind_address(host)))


def new_token(host: str, bind: str | None = None) -> str | None:
    """The token a view for `host` (listening on `bind`) needs: none on loopback, a fresh one elsewhere."""
    return secrets.token_urlsafe(18) if needs_token(host, bind) else None


def served_names(host: str) -> tuple[str, ...]:
    """The names a view started for `host` answers to (IPv6 addresses in brackets), the printed one first."""
    if is_loopback(host):
        first = f"[{host.strip('[]')}]" if ":" in host else host
        return tuple(dict.fromkeys((first, *LOOPBACK_NAMES)))
    if host in EVERY_ADDRESS:
        return tuple(dict.fromkeys(n.lower() for n in (socket.gethostname(), socket.getfqdn())))
    return (f"[{host.strip('[]')}]" if ":" in host else host.lower(),)


def same(given: str, token: str) -> bool:
    """Compared in constant time (as bytes: compare_digest refuses str that is not ASCII)."""
    return hmac.compare_digest(given.encode("utf-8", "replace"), token.encode())


@dataclass
class Gate:
    """What one running view accepts: its names and port, http or https, and its token (if any)."""

    names: tuple[str, ...]
    port: int
    tls: bool
    token: str | None

    @property
    def scheme(self) -> str:
        return "https" if self.tls else "http"

    @property
    def cookie(self) -> str:
        return f"bwi_view_{self.port}"  # cookies do not tell ports apart: one per view of this host

    def hosts(self) -> set[str]:
        default = 443 if self.tls else 80
        return {f"{name}:{self.port}" for name in self.names} | (set(self.names) if self.port == default else set())

    def host_refused(self, host: str | None) -> str:
        """Why a request with this Host header is refused ('' when it is not)."""
        if host is None:
            return "no Host header"
        if host.lower() not in self.hosts():
            return f"this view does not answer to the name {host[:100]!r}"
        return ""

    def origin_refused(self, origin: str | None) -> str:
        if origin is None:
            return ""
        if origin.lower() not in {f"{self.scheme}://{host}" for host in self.hosts()}:
            return f"a page of another site ({origin[:100]!r}) cannot talk to this view"
        return ""

    def token_refused(self, path: str, given: str | None, cookie: str | None) -> str:
        if self.token is None or path.startswith(OPEN):
            return ""
        if given is not None and same(given, self.token) or cookie is not None and same(cookie, self.token):
            return ""
        return "this view needs its token: open the URL bwi printed"

    def is_page(self, path: str) -> bool:
        return path == PAGES[0] or path.startswith(PAGES[1])


@dataclass
class AnswerLimit:
    """A page's answers: a bucket of ANSWERS, refilled at ANSWERS a second (times from the server's loop)."""

    per_second: float = ANSWERS
    left: float = ANSWERS
    at: float | None = None
    dropped: int = field(default=0)

    def allows(self, now: float) -> bool:
        if self.at is not None:
            self.left = min(self.per_second, self.left + (now - self.at) * self.per_second)
        self.at = now
        if self.left >= 1:
            self.left -= 1
            return True
        self.dropped += 1
        return False
