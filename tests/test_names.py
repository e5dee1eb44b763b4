"""Names a mission uses are checked against the building before the robot moves: wrong ones are bad
input (exit 2) with the nearest names and the valid choices; `bwi world info` lists them all."""

import json
import subprocess
import sys

import pytest

from app.cli import main
from app.trees.values import name_problem

from .conftest import data_set

GDC = data_set("utexas_gdc") / "maps" / "simulation" / "multimap" / "combined.yaml"
needs_gdc = pytest.mark.data("utexas_gdc")


def run(repo, capsys, *args):
    code = main(["run", str(repo / "missions" / args[0]), *args[1:]])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_a_person_not_in_the_building_is_bad_input_with_the_choices(repo, capsys):
    code, out, err = run(repo, capsys, "delivery.yaml", "--set", "person=nobody")
    assert code == 2 and "mission delivery" not in out
    assert err.startswith("command line: parameter 'person': bwi_default has no person 'nobody'")
    assert "people: alice, bob, carol, dan, eve" in err and "--set person=NAME" in err
    code, _, err = run(repo, capsys, "delivery.yaml", "--set", "person=bobb")
    assert code == 2 and "(did you mean 'bob'?)" in err


def test_set_values_are_checked_on_the_command_line_not_in_the_tree(repo, capsys):
    code, _, err = run(repo, capsys, "delivery.yaml", "--set", "person=Alice")
    assert code == 2 and err.startswith("command line: parameter 'person': 'Alice' is not a person name")
    assert "(did you mean 'alice'?)" in err and "trees/deliver.yaml" not in err and "<string>" not in err
    code, _, err = run(repo, capsys, "delivery.yaml", "--set", "item=")
    assert code == 2 and err.strip() == "command line: parameter 'item': an empty item name"
    code, _, err = run(repo, capsys, "learn_mail.yaml", "--set", "goal=mailcollected(Zed)")
    assert code == 2 and "'Zed' starts with a capital letter" in err and "<string>" not in err
    assert err.startswith("command line: parameter 'goal'")


def test_a_goal_naming_nothing_is_refused_before_the_first_tick(repo, capsys):
    code, out, err = run(repo, capsys, "learn_mail.yaml", "--set", "goal=mailcollected(zed)")
    assert code == 2 and "mission" not in out
    assert "the goal names 'zed', which is nothing in figure5" in err


@needs_gdc
def test_missions_on_another_building_say_which_parameters_to_set(repo, capsys):
    code, _, err = run(repo, capsys, "delivery.yaml", "--building", str(GDC))
    assert code == 2
    assert "missions/delivery.yaml:" in err and "combined has no person 'alice'; there are no people" in err
    assert "--set person=NAME" in err and "--person NAME@LOCATION" in err
    code, _, err = run(repo, capsys, "mail_collection.yaml", "--building", str(GDC))
    assert code == 2 and "combined has no person 'carol'; there are no people" in err
    code, out, _ = run(repo, capsys, "delivery.yaml", "--building", str(GDC), "--person", "alice@l3_414b",
                       "--start", "l3_414a")
    assert code == 0 and "deliver(alice,coffee)" in out


def test_start_at_the_charger_or_a_place_that_exists(repo, capsys):
    code, out, _ = run(repo, capsys, "delivery.yaml", "--start", "charger")
    assert code == 0
    code, _, err = run(repo, capsys, "delivery.yaml", "--start", "chargr")
    assert code == 2 and "(did you mean 'charger'?)" in err and "places to start: charger, l1_101" in err


def test_world_info_lists_every_name(capsys):
    assert main(["world", "info", "default"]) == 0
    text = capsys.readouterr().out
    for line in ("rooms: l1_101, l1_102, l1_103, l1_104, l1_110", "corridors: l1_cor", "elevator cabs: l1_elev_east",
                 "people: alice (l1_101), bob (l1_110)", "elevator elev_east: floors 1, 2", "d1_103_lab (closed)",
                 "objects: o1_coffee_machine, o1_couch, o1_printer"):
        assert line in text, line
    assert main(["world", "info", "default", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert {"name": "alice", "office": "l1_101", "location": "l1_101"} in info["person_list"]
    assert {"name": "l1_cor", "kind": "corridor", "floor": "1"} in info["location_list"]
    assert {"name": "d1_103_lab", "floor": "1", "between": ["l1_103", "l1_lab"], "open": False} in info["door_list"]
    assert info["elevator_list"] == [{"name": "elev_east", "floors": ["1", "2"]}]


def test_validate_says_each_problem_once(repo, tmp_path, capsys):
    import shutil

    for folder in ("trees", "missions"):
        shutil.copytree(repo / folder, tmp_path / folder)
    deliver = tmp_path / "trees" / "deliver.yaml"
    deliver.write_text(deliver.read_text().replace("execute_plan: {goal", "execute_plan: {gaol"))
    assert main(["validate", str(tmp_path / "trees"), str(tmp_path / "missions" / "delivery.yaml")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == len(set(err)) and any("has no port 'gaol' (did you mean 'goal'?)" in e for e in err)


def test_names_are_spelt_as_the_planner_reads_them():
    assert name_problem("alice", "person") == "" and name_problem("l1_101", "location") == ""
    assert "did you mean 'coffee'" in name_problem("Coffee", "name")
    assert name_problem("2nd", "location").startswith("'2nd' is not a location name")
    assert "an argument is missing" in name_problem("served(alice,)", "goal")


def test_no_traceback_for_a_bad_set_value(repo):
    result = subprocess.run([sys.executable, "-m", "app", "run", "missions/delivery.yaml", "--set", "person=Al ice"],
                            capture_output=True, text=True, cwd=repo)
    assert result.returncode == 2 and "Traceback" not in result.stderr


def test_patrol_targets_are_doors_or_locations_of_the_building(repo, capsys):
    code, out, err = run(repo, capsys, "patrol.yaml", "--set", "targets=[d1_101, d1_10]")
    assert code == 2 and "mission patrol" not in out
    assert "bwi_default has no door or location 'd1_10' (did you mean 'd1_110'" in err
    code, _, err = run(repo, capsys, "patrol.yaml", "--set", "targets=[D1]")
    assert code == 2 and "'D1' is not a place name" in err
    code, _, err = run(repo, capsys, "patrol.yaml", "--set", "targets=d1_101")
    assert code == 2 and "parameter 'targets' expects list" in err
