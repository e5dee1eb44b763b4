"""`bwi sweep --address` that nobody answers at fails within its timeout with a clear error (issue 37):
on loopback only, a closed port, a listener that never speaks, and a listener whose backlog is full
(its SYNs are dropped, as an unroutable address's are). The real Ray head answering is in test_sweep."""

from __future__ import annotations

import socket
import time

import pytest

from app.cli import main
from app.sweep.probe import CONNECT_TIMEOUT, Unanswered, check_address
from hal.net import free_port
from tests.conftest import REPO

SQUARE = REPO / "missions" / "square.yaml"
HOST = "127.0.0.2"  # loopback, and an address Ray keeps as it is (it swaps 127.0.0.1 for the machine's)
SLACK = 30.0  # a generous bound on what the machine adds to the configured timeout (process start, imports)


@pytest.fixture
def silent():
    """A loopback listener that takes connections (the kernel does) and never says a word."""
    with socket.socket() as listener:
        listener.bind((HOST, 0))
        listener.listen(8)
        yield f"{HOST}:{listener.getsockname()[1]}"


@pytest.fixture
def full():
    """A loopback listener whose one-place backlog is taken: the next connection's SYN is dropped."""
    with socket.socket() as listener:
        listener.bind((HOST, 0))
        listener.listen(0)
        port = listener.getsockname()[1]
        taken = [socket.create_connection((HOST, port), timeout=5.0)]
        try:
            yield f"{HOST}:{port}"
        finally:
            for connection in taken:
                connection.close()


def test_a_closed_port_is_refused_at_once():
    address = f"{HOST}:{free_port(HOST)}"
    with pytest.raises(Unanswered, match=f"no Ray cluster answers at {address}: Connection refused"):
        check_address(address, 1.0)


def test_a_listener_that_says_nothing_is_not_a_ray_head(silent):
    started = time.monotonic()
    with pytest.raises(Unanswered, match="something took the connection but said nothing within 0.5 s"):
        check_address(silent, 0.5)
    assert time.monotonic() - started < 0.5 + SLACK


def test_dropped_connections_time_out_within_the_timeout(full):
    started = time.monotonic()
    with pytest.raises(Unanswered, match=f"no Ray cluster answers at {full}: nothing answered within 0.5 s"):
        check_address(full, 0.5)
    assert time.monotonic() - started < 0.5 + SLACK


def test_addresses_that_are_not_host_and_port_are_named():
    for address in ("nowhere", "host:port", "ray://:10001", f"{HOST}:70000"):
        with pytest.raises(Unanswered, match="is not HOST:PORT, ray://HOST:PORT or auto"):
            check_address(address)


def test_bwi_sweep_at_a_silent_address_fails_within_its_timeout_with_exit_2(silent, tmp_path, capsys):
    started = time.monotonic()
    assert main(["sweep", str(SQUARE), "--out", str(tmp_path / "out"), "--address", f"ray://{silent}"]) == 2
    assert time.monotonic() - started < CONNECT_TIMEOUT + SLACK
    err = capsys.readouterr().err
    assert err == (f"bwi sweep: no Ray cluster answers at ray://{silent}: something took the connection but said "
                   f"nothing within {CONNECT_TIMEOUT:g} s (a Ray head answers at once)\n")
    assert not (tmp_path / "out").exists()
