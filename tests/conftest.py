"""Shared test fixtures: the repository root, the reference data sets and the tests' data folder.

A test that needs a reference data set (world/datasets.py) is marked `@pytest.mark.data("utexas_gdc")`
and finds its files under `data_set("utexas_gdc")`: where the data set is absent it is skipped, with the
reason and how to get it, except under CI=true (where the data must be there), where it fails. A test
that needs an outside program (Mosquitto, ROS, Chromium, speech: tests/services.py) is marked
`@pytest.mark.needs("ros")`, skipped or failed in the same way.
"""

import os
import sys
from pathlib import Path

import pytest

from tests.services import missing
from world.datasets import DATASETS, find, places
from world.storage import cache_dir

REPO = Path(__file__).resolve().parents[1]


def _share_bytecode() -> None:
    """Compiled bytecode kept in the user's cache folder (~/.cache/bwibots/pycache), for this process
    and the ones it starts: xdist's workers, every `python -m app` a test runs, Ray's workers. With
    PYTHONDONTWRITEBYTECODE set (as on the build machines, to keep checkouts clean) each of the
    suite's hundreds of processes compiled every module of bwibots it imported again; a prefix keeps
    checkouts clean just the same (nothing is written beside the sources) and Python checks each
    cached file against its source's time and size as it always does."""
    if not os.environ.pop("PYTHONDONTWRITEBYTECODE", None):
        return
    prefix = os.environ.setdefault("PYTHONPYCACHEPREFIX", str(cache_dir() / "pycache"))
    sys.pycache_prefix = prefix
    sys.dont_write_bytecode = False


_share_bytecode()  # at import: before xdist starts its workers, which inherit the environment
_FOUND = {name: find(name) for name in DATASETS}  # before the tests' own $BWI_DATA (data_folder) is set


def data_set(name: str) -> Path:
    """The folder of data set `name` (where it would be, when it is absent: its tests are skipped)."""
    return _FOUND[name] or places(name)[0]


def pytest_configure(config):
    config.addinivalue_line("markers", "data(*names): needs these reference data sets (bwi data get NAME); "
                                       "skipped where absent, failed under CI=true")
    config.addinivalue_line("markers", "needs(*services): needs these outside programs (tests/services.py: "
                                       "mosquitto, ros, chromium, speech); skipped where missing, failed under CI=true")


def _absent(item) -> list[str]:
    names = [name for marker in item.iter_markers("data") for name in marker.args]
    assert all(name in DATASETS for name in names), f"{item.nodeid}: no data set among {names}"
    return [name for name in names if _FOUND[name] is None]


def _why(name: str) -> str:
    return f"data set {name} not found (bwi data get {name})"


def _unmet(item) -> str:
    """Why `item` cannot run here: a data set absent or a service missing ('' when it can)."""
    if absent := _absent(item):
        return _why(absent[0])
    for marker in item.iter_markers("needs"):
        for service in marker.args:
            if why := missing(service):
                return why
    return ""


# The files that take longest (pytest --durations, on 2 cores), run first: xdist hands whole files to its
# workers in the order they are collected (--dist loadfile; --no-loadscope-reorder, or xdist would order them
# by their number of tests, and the longest files, which have one or two, would start last), and one of these
# started last kept a worker busy for two minutes after the other had finished. Each worker is given two files
# at the start (the one it runs and the next), so the first four here are spread over two workers' first hands.
LONGEST_FIRST = ("test_patrol.py", "test_ctrl_c.py", "test_ros_missions.py", "test_fleet_missions.py",
                 "test_fleet_sim.py", "test_sweep.py", "test_determinism.py", "test_view_browser.py",
                 "test_shopping.py", "test_install.py", "test_ispy_missions.py", "test_resume.py", "test_faults.py",
                 "test_ros_nav2.py", "test_contract.py", "test_localization.py", "test_reader_fuzz.py",
                 "test_btcpp_errors.py", "test_nav2_gdc.py", "test_pictures.py", "test_speech.py", "test_delivery.py",
                 "test_outcomes.py")


def pytest_collection_modifyitems(items):
    """A skip mark on each test whose data set is absent: reported at the test, with the reason; and the
    longest files first."""
    if os.environ.get("CI") != "true":
        for item in items:
            if why := _unmet(item):
                item.add_marker(pytest.mark.skip(reason=why))
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: each file keeps its own order


@pytest.hookimpl(tryfirst=True)  # before the test's fixtures, which would read the data
def pytest_runtest_setup(item):
    if os.environ.get("CI") == "true" and (why := _unmet(item)):
        pytest.fail(f"{why}: under CI=true it must be there", pytrace=False)


@pytest.fixture(autouse=True, scope="session")
def data_folder(tmp_path_factory):
    """Learned data and caches of the tests go to a folder of their own, never the user's; the data
    sets found are linked there, so that code under test still finds one kept in the user's $BWI_DATA."""
    folder = link_data_sets(tmp_path_factory.mktemp("bwi_data"))
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("BWI_DATA", str(folder))
        yield folder


def link_data_sets(folder: Path) -> Path:
    """`folder`, with a link to each data set found (for a test that makes a data folder of its own)."""
    for name in DATASETS:
        if (there := _FOUND[name]) is not None and not (folder / name).exists():
            (folder / name).symlink_to(there, target_is_directory=True)
    return folder


@pytest.fixture
def repo() -> Path:
    return REPO


@pytest.fixture
def write(tmp_path):
    """write(name, text) -> path of a file created in a fresh temporary folder."""

    def _write(name: str, text: str) -> Path:
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        return path

    return _write
