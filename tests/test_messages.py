"""Messages that must not mislead (issue 37, item 5), one test each: what a command suggests it
accepts, a cut trace read alike by replay and the view, floats in every notation, a misspelt
building or composite, an item the robot cannot get, an empty package name, what --quiet hides."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from app.cli import main
from app.sweep.plan import Sweep, check
from app.trees.loader import load_tree_text
from app.view.replay import read_recording
from tests.conftest import REPO
from world.diagnostics import LoadError

SQUARE = REPO / "missions" / "square.yaml"


def test_sweep_and_fleet_submit_suggest_only_what_they_accept(tmp_path, capsys):
    assert main(["sweep", "delivery", "--set", "person=zed", "--out", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err
    assert "choose with --set person=NAME, or put someone there with --person NAME@LOCATION" in err
    check(Sweep("delivery", [0], set={"person": "zed"}, people=["zed@l1_101"]), tmp_path)  # and it takes it
    assert main(["sweep", "delivery", "--person", "zed", "--out", str(tmp_path / "s")]) == 2
    assert "--person expects NAME@LOCATION, got 'zed'" in capsys.readouterr().err
    assert main(["fleet", "submit", "delivery", "--set", "person=zed",
                 "--credentials", str(tmp_path / "none.json")]) == 2
    err = capsys.readouterr().err
    assert "bwi_default has no person 'zed'" in err and "choose with --set person=NAME" in err
    assert "--person" not in err  # the robots run it in their own building: nobody can be put there


def test_replay_and_the_view_read_a_cut_trace_alike(tmp_path, capsys):
    whole = tmp_path / "whole.jsonl"
    assert main(["run", str(SQUARE), "--set", "laps=1", "--trace", str(whole), "--summary", "json"]) == 0
    capsys.readouterr()
    lines = whole.read_text().splitlines(keepends=True)
    cut = tmp_path / "cut.jsonl"
    cut.write_text("".join(lines[:-1]) + lines[-1][:40])
    assert main(["replay", str(cut)]) == 0
    out, err = capsys.readouterr()
    said = f"{cut}:{len(lines)}:"
    assert said in err and f"record cut short (the file ends inside it); read up to tick {len(lines) - 2}" in err
    assert f"tick {len(lines) - 2} " in out  # the last whole tick is shown
    assert [str(p) for p in read_recording(cut).problems] == err.strip().splitlines()
    assert main(["replay", str(cut), "--tick", str(len(lines) - 1)]) == 2
    assert f"outside the trace (0..{len(lines) - 2} read)" in capsys.readouterr().err
    (tmp_path / "other.jsonl").write_text('{"hello": 1}\n')
    assert main(["replay", str(tmp_path / "other.jsonl")]) == 2
    assert "other.jsonl:1:1: not a bwibots trace" in capsys.readouterr().err


@pytest.mark.parametrize("value", ["1e3", "1E+3", "1000", "inf", ".inf", "Infinity"])
def test_floats_in_every_notation_on_the_command_line(value, capsys):
    assert main(["run", str(SQUARE), "--set", "laps=1", "--set", f"time_allowed={value}", "--summary", "json"]) == 0
    assert json.loads(capsys.readouterr().out)["outcome"] == "succeeded"


def test_floats_in_every_notation_in_yaml_and_where_infinity_will_not_do(capsys):
    tree = load_tree_text("params: {limit: 1e3, far: {type: float, default: 2E-1}}\n"
                          "root:\n  timeout:\n    seconds: inf\n    child: {drive: {distance: '${far}'}}\n")
    assert tree.params["limit"].default == 1000.0 and tree.params["far"].default == 0.2
    assert tree.root.args["seconds"] == float("inf")
    with pytest.raises(LoadError) as caught:
        load_tree_text("root:\n  sequence:\n    - drive: {distance: inf}\n    - delay: {seconds: -inf, child: "
                       "{wait: {seconds: nan}}}\n", "t.yaml")
    text = str(caught.value)
    assert "t.yaml:3:25: port 'distance' of 'drive' cannot be infinite (got inf): inf means no limit only in a " \
           "timeout's seconds" in text
    assert "t.yaml:4:24: 'seconds' of 'delay' cannot be infinite (got -inf)" in text
    assert "port 'seconds' of 'wait' expects float, got str 'nan'" in text
    assert main(["run", str(SQUARE), "--set", "side=inf"]) == 2
    assert "port 'distance' of 'drive' cannot be infinite" in capsys.readouterr().err


def test_a_misspelt_building_is_named_with_the_nearest_and_what_a_building_may_be(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "delivery", "--building", "defalt"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"command line: building not found: 'defalt' is neither a shipped building (did you mean "
                   f"'default'?) nor a file ({tmp_path / 'defalt'}); a building is one of default, figure5, "
                   "ispy_lab, or the path of a BWI multimap, a floor's map YAML or a compact building file"]
    assert main(["world", "info", "figur5"]) == 2
    assert "(did you mean 'figure5'?)" in capsys.readouterr().err
    assert main(["world", "info", "figure5"]) == 0  # a shipped building's name is a building
    mission = tmp_path / "m.yaml"
    mission.write_text(f"building: defalt\ntree: {REPO / 'trees' / 'square.yaml'}\n")
    assert main(["validate", str(mission)]) == 2
    assert f"{mission}:1:11: building not found: 'defalt'" in capsys.readouterr().err


def test_a_misspelt_composite_hides_nothing_beneath_it(write):
    path = write("bad.yaml", "root:\n  sequnce:\n    children:\n      - drive: {distanse: 1.0}\n"
                             "      - my_own:\n          - turn: {degrees: abc}\n      - driv: {distance: x}\n")
    with pytest.raises(LoadError) as caught:
        load_tree_text(path.read_text(), str(path))
    got = [(d.line, d.col, d.message) for d in caught.value.diagnostics]
    assert got == [
        (2, 3, "unknown node type 'sequnce' (did you mean 'sequence', 'succeed', 'run_once'?)"),
        (4, 9, "skill 'drive' needs port 'distance' (metres to travel)"),
        (4, 17, "skill 'drive' has no port 'distanse' (did you mean 'distance', 'stalled'?)"),
        (5, 9, "unknown node type 'my_own' (did you mean 'put_down'?)"),
        (6, 29, "port 'degrees' of 'turn' expects float, got str 'abc'"),
        (7, 9, "unknown node type 'driv' (did you mean 'drive'?)"),
        (7, 26, "port 'distance' of 'drive' expects float, got str 'x'"),
    ]


def test_an_item_the_robot_cannot_get_is_refused_before_it_moves(tmp_path, capsys):
    trace = tmp_path / "t.jsonl"
    assert main(["run", "delivery", "--set", "item=unicorn", "--trace", str(trace)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and not trace.exists()
    assert ("command line: parameter 'item': bwi_default has no item 'unicorn'; items the robot can bring: "
            "calendar, coffee, sandwich, soda, tea; choose with --set item=NAME") in err
    assert main(["run", "delivery", "--set", "item=cofee"]) == 2
    assert "no item 'cofee' (did you mean 'coffee'?)" in capsys.readouterr().err
    # where the knowledge base says an item is to be had, the robot can get it
    mission = tmp_path / "m.yaml"
    mission.write_text(f"tree: {REPO / 'trees' / 'deliver.yaml'}\nknowledge: {{items: {{unicorn: l1_lab}}}}\n"
                       "params: {person: alice, item: unicorn}\n")
    assert main(["validate", str(mission)]) == 0


@pytest.mark.parametrize("name, why", [("", "the folder's name is empty"), ("  ", "the folder's name is empty"),
                                       ("9lab", "'9lab' cannot name a Python package")])
def test_an_empty_or_invalid_package_name_is_a_usage_error(name, why, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "x").write_text("a file: the folder is not empty")
    with pytest.raises(SystemExit) as exit_:
        main(["new", name])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: bwi new") and why in err and "exists" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x"]


def test_quiet_hides_the_status_line_not_the_summary(capsys):
    assert main(["run", str(SQUARE), "--set", "laps=1", "--quiet"]) == 0
    out, err = capsys.readouterr()
    assert out.startswith("mission square succeeded") and "m driven" in out and err == ""
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    assert "the summary is still printed" in " ".join(capsys.readouterr().out.split())


def test_a_path_given_as_a_building_still_loads(tmp_path, capsys, monkeypatch):
    figure4 = Path(__file__).parent / "buildings" / "figure4.yaml"
    monkeypatch.chdir(figure4.parent)
    assert main(["world", "info", "figure4.yaml"]) == 0
    assert "figure4" in capsys.readouterr().out
