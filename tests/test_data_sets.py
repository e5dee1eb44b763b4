"""The reference data sets: found in ../shared/data, $BWI_DATA or the user's data folder in that order;
named portably as data://NAME/...; missing, a mission says how to get them (exit 2) while `bwi
validate` passes; `bwi data get` downloads the repository's archive (here from a real HTTP server on
127.0.0.1 serving a tar.gz laid out as GitHub's), checks every file and installs all or nothing."""

from __future__ import annotations

import functools
import hashlib
import io
import os
import socket
import subprocess
import sys
import tarfile
import threading
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import pytest

import world.datasets as datasets
from app.cli import main
from tests.conftest import REPO, data_set
from world.datasets import DATASETS, DataSetMissing, find, locate, manifest

ISPY = DATASETS["ispy"]


@pytest.fixture
def nowhere(tmp_path, monkeypatch):
    """No data set anywhere: no ../shared/data, an empty $BWI_DATA and an empty user data folder."""
    monkeypatch.setattr(datasets, "SHARED", tmp_path / "shared")
    monkeypatch.setenv("BWI_DATA", str(tmp_path / "env"))
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))  # where platformdirs puts the user's data folder
    return tmp_path


def test_a_data_set_is_found_beside_the_checkout_then_in_bwi_data_then_in_the_users_data_folder(nowhere):
    places = [nowhere / "shared" / "ispy", nowhere / "env" / "ispy", nowhere / "xdg" / "bwibots" / "ispy"]
    assert datasets.places("ispy") == places
    with pytest.raises(DataSetMissing, match=r"data set ispy not found \(looked in .*shared/ispy, .*env/ispy, "
                                             r".*xdg/bwibots/ispy\): get it with `bwi data get ispy`"):
        locate("ispy")
    for place in reversed(places):
        place.mkdir(parents=True)
        assert find("ispy") == place
    assert datasets.data_path("data://ispy/data/etc") == places[0] / "data" / "etc"
    assert find("utexas_gdc") is None


@pytest.mark.data("utexas_gdc", "ispy")
def test_the_shipped_manifest_is_the_copy_beside_the_project():
    done = subprocess.run([sys.executable, str(REPO / "scripts" / "data_manifest.py"), "--check",
                           "--from", str(data_set("ispy").parent)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr


@pytest.mark.parametrize("ci", [False, True])
def test_a_test_whose_data_set_is_absent_is_skipped_with_the_reason_or_fails_under_ci(tmp_path, ci):
    (tmp_path / "conftest.py").write_text(
        "from pathlib import Path\nimport world.datasets\n"
        f"world.datasets.SHARED = Path({str(tmp_path / 'shared')!r})\n"
        "from tests.conftest import pytest_configure, pytest_runtest_setup  # noqa: F401\n")
    (tmp_path / "test_needs.py").write_text(
        "import pytest\n\n@pytest.mark.data('ispy')\ndef test_needs_ispy():\n    pass\n")
    env = {**os.environ, "PYTHONPATH": str(REPO), "BWI_DATA": str(tmp_path / "env"),
           "XDG_DATA_HOME": str(tmp_path / "xdg"), "CI": "true" if ci else "false"}
    done = subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-rs", "test_needs.py"],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    if ci:
        assert done.returncode == 1 and "1 error" in done.stdout  # set-up fails: the test never runs
        assert "data set ispy not found (bwi data get ispy): under CI=true the data must be there" in done.stdout
    else:
        assert done.returncode == 0 and "1 skipped" in done.stdout
        assert "data set ispy not found (bwi data get ispy)" in done.stdout
