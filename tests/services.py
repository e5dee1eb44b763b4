"""The outside programs some tests need (Mosquitto, ROS 1, Chromium, speech, the real BT.CPP), and whether this machine
has each. A test that needs one is marked `@pytest.mark.needs("mosquitto")`: where it is missing the
test is skipped with the reason and how to get it, except under CI=true (where scripts/install-debian.sh
has installed them all), where it fails: CI never goes green with a subsystem untested."""

from __future__ import annotations

import importlib.util
import shutil
from collections.abc import Callable
from pathlib import Path

INSTALL = "scripts/install-debian.sh installs it from Debian"


def _mosquitto() -> str:
    from app.fleet.broker import MOSQUITTO

    return "" if Path(MOSQUITTO).exists() else f"Mosquitto is not installed here ({INSTALL})"


def _ros() -> str:
    from hal.ros import ros_available
    from hal.ros.launch import ROSMASTER

    if not ros_available() or not Path(ROSMASTER).exists():
        return f"ROS 1 is not installed here ({INSTALL})"
    return ""


def chromium_path() -> str:
    return shutil.which("chromium") or "/usr/bin/chromium"


def _chromium() -> str:
    if importlib.util.find_spec("playwright") is None:
        return "Playwright is not installed (pip install -e '.[test]')"
    return "" if Path(chromium_path()).exists() else f"no chromium here ({INSTALL})"


def _speech() -> str:
    from dialog.speech import available

    why = available()
    return f"speech is not available here: {why}" if why else ""


def _btcpp() -> str:
    from tests.real_btcpp import BINARY

    return "" if BINARY.exists() else f"the real BT.CPP is not built here ({BINARY}: scripts/build-btcpp.sh builds it)"


SERVICES: dict[str, Callable[[], str]] = {"mosquitto": _mosquitto, "ros": _ros, "chromium": _chromium,
                                          "speech": _speech, "btcpp": _btcpp}
_missing: dict[str, str] = {}


def missing(name: str) -> str:
    """Why service `name` cannot be used here ('' when it can); asked once per run."""
    if name not in SERVICES:
        raise KeyError(f"no service {name!r} among {sorted(SERVICES)}")
    if name not in _missing:
        _missing[name] = SERVICES[name]()
    return _missing[name]


def need(name: str) -> None:
    """Skip the test (or the module, called at its top) when service `name` is missing; fail under CI=true."""
    import os

    import pytest

    if why := missing(name):
        if os.environ.get("CI") == "true":
            pytest.fail(f"{why}: under CI=true it must be there", pytrace=False)
        pytest.skip(why, allow_module_level=True)
