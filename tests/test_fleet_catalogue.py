"""A robot's catalogue (app/fleet/catalogue.py): the shipped missions and those of its own folder, read
(and their modules imported) when it starts; a bid binds a task's params to an entry without reading
a mission file or importing anything; what goes back over the fleet carries no path. `bwi fleet
submit` takes a mission's name, never a file."""

from pathlib import Path

import pytest

from app.cli import main
from app.fleet.bidding import task_cost
from app.fleet.catalogue import Catalogue, tell
from app.run.examples import example_missions
from hal.interfaces import Pose2D
from tests.conftest import REPO

CHARGER = Pose2D(27.0, 11.0, 0.0, "1")


@pytest.fixture
def own(tmp_path):
    """A robot's own folder: a mission whose module counts its imports in a file."""
    (tmp_path / "count.py").write_text(f"open({str(tmp_path / 'imports')!r}, 'a').write('x')\n")
    (tmp_path / "mine.yaml").write_text(f"mission: mine\nmodules: [count.py]\ntree: {REPO / 'trees/square.yaml'}\n")
    (tmp_path / "broken.yaml").write_text("mission: broken\ntree: nowhere.yaml\n")
    return tmp_path


def test_the_catalogue_is_the_shipped_missions_and_the_robot_s_own_read_once(own):
    catalogue = Catalogue.read("r1", own)
    assert set(catalogue.names()) == set(example_missions()) | {"mine"}
    assert "broken" in catalogue.skipped and "/" not in catalogue.skipped["broken"]
    assert (own / "imports").read_text() == "x"  # at the start: the robot's own choice
    for _ in range(3):
        assert task_cost(catalogue, "mine", {"laps": 1}, CHARGER).cost == 0.0  # no goal to plan for
    assert (own / "imports").read_text() == "x"  # bids import nothing
    catalogue.load("mine", {})  # the winner loads its mission to run it
    assert (own / "imports").read_text() == "xx"


def test_a_bid_says_what_is_wrong_with_a_task_without_a_path(own):
    catalogue = Catalogue.read("r1", own)
    assert task_cost(catalogue, "evil", {}, CHARGER).reason == "no mission 'evil' in r1's catalogue"
    bad = task_cost(catalogue, "delivery", {"persn": "carol"}, CHARGER)
    assert bad.cost is None and "persn" in bad.reason and "/" not in bad.reason
    assert task_cost(catalogue, "delivery", {"person": "carol"}, CHARGER).cost > 0
    assert tell(f"FileNotFoundError: {own / 'x.yaml'} and mine.yaml") == "FileNotFoundError: <file> and <file>"


@pytest.mark.parametrize("mission", ["missions/delivery.yaml", "delivery.yaml", "/etc/passwd", "../x"])
def test_submit_takes_a_mission_s_name_never_a_path(mission, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["fleet", "submit", mission, "--credentials", str(Path("nowhere.json"))])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and "is not a mission's name" in err and "never a file" in err


def test_a_robot_given_no_folder_of_missions_says_so(tmp_path, capsys):
    credentials = tmp_path / "credentials.json"
    credentials.write_text('{"broker": "127.0.0.1:1", "users": {"r1": "x"}}')
    assert main(["fleet", "robot", "--name", "r1", "--missions", str(tmp_path / "nowhere"),
                 "--credentials", str(credentials)]) == 2
    assert "nowhere: no such folder of missions" in capsys.readouterr().err
