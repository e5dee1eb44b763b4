"""Every file reader beyond trees and missions (tests/test_loader_fuzz.py), fed a real file mutated at
random: lines dropped, doubled or cut, characters swapped for YAML's and JSON's own. Each read gives a
result or its reader's own error naming the file (a LoadError at a line and column), never a
traceback. Learned data is where a power cut or a hand edit would leave damage."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dialog.grounding.game import CorruptWords, load_words
from dialog.language.learning import CorruptLexicon, load, load_kept
from dialog.people_db import load_people
from world.diagnostics import LoadError
from world.knowledge import KnowledgeBase
from world.loader import load_building
from world.people_file import with_people
from world.sarsa import Sarsa

from .conftest import REPO, data_set

SPECIALS = list(":-[]{}\"',#\t \n0a.&*!|>%@`\\") + ["\u00e9", "\x00", "null", "- ", ": "]
FUZZ = settings(max_examples=60, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


@st.composite
def mutated(draw, text: str) -> str:
    """`text` after one to four random edits."""
    for _ in range(draw(st.integers(1, 4))):
        lines = text.splitlines(keepends=True) or [""]
        i = draw(st.integers(0, len(lines) - 1))
        edit = draw(st.sampled_from(["drop", "double", "cut", "swap", "insert"]))
        if edit == "drop":
            del lines[i]
        elif edit == "double":
            lines.insert(i, lines[i])
        elif edit == "cut":
            lines = lines[:i] + [lines[i][:draw(st.integers(0, len(lines[i])))]]
        else:
            line = lines[i]
            at = draw(st.integers(0, len(line)))
            lines[i] = line[:at] + draw(st.sampled_from(SPECIALS)) + line[at + (edit == "swap"):]
        text = "".join(lines)
    return text


def located(error: LoadError, path: Path) -> None:
    assert error.diagnostics and all(d.line >= 1 and d.col >= 1 for d in error.diagnostics)
    assert any(str(path) in d.path or d.path.startswith("<") for d in error.diagnostics), error


def read_or_located(path: Path, text: str, read) -> None:
    """Write `text` to `path` and read it: a result, or a LoadError that says where."""
    path.write_text(text, encoding="utf-8")
    try:
        read(path)
    except LoadError as error:
        located(error, path)


COMPACT = (REPO / "world" / "buildings" / "figure5.yaml").read_text()


@FUZZ
@given(text=mutated(COMPACT))
def test_a_damaged_compact_building(text, tmp_path):
    read_or_located(tmp_path / "b.yaml", text, lambda p: load_building(str(p)))


MAP = data_set("utexas_gdc") / "maps" / "real" / "3ne"
MAP_FILES = ("3ne.yaml", "doors.yaml", "locations.yaml", "objects.yaml")


@pytest.mark.data("utexas_gdc")
@settings(FUZZ, max_examples=30)
@given(name=st.sampled_from(MAP_FILES), data=st.data())
def test_a_damaged_bwi_map_folder(name, data, tmp_path):
    folder = tmp_path / "3ne"
    shutil.rmtree(folder, ignore_errors=True)
    shutil.copytree(MAP, folder)  # into the test's tmp folder, never the project
    path = folder / name
    path.write_text(data.draw(mutated((MAP / name).read_text())), encoding="utf-8")
    if name != "3ne.yaml":  # buildings are read once per version of their main file: make it a new one
        (folder / "3ne.yaml").write_text((MAP / "3ne.yaml").read_text(), encoding="utf-8")
    try:
        load_building(str(folder / "3ne.yaml"))
    except LoadError as error:
        located(error, path)


PEOPLE = (REPO / "dialog" / "data" / "people.yaml").read_text()


@FUZZ
@given(text=mutated(PEOPLE))
def test_a_damaged_people_database(text, tmp_path):
    read_or_located(tmp_path / "people.yaml", text, load_people)


PEOPLE_FILE = "people:\n  alice: {office: l3_508, full_name: Alice Ames, nicknames: [al], title: the secretary}\n" \
              "  bob: {office: l3_512}\nitems:\n  coffee: {aliases: [java, a latte]}\n  tea: {}\n"


@FUZZ
@given(text=mutated(PEOPLE_FILE))
def test_a_damaged_people_file(text, tmp_path):
    read_or_located(tmp_path / "people.yaml", text, lambda p: with_people(load_building(), p))


VALUES = json.dumps({"goal": "g", "episodes": 3, "q": {"s0 approach(d1)": -4.5, "s1 gothrough(d1)": -2.0},
                     "durations": {"s0 approach(d1)": 4.5}, "visits": {"s0 approach(d1)": 2},
                     "parameters": {"alpha": 0.2}}, indent=1)
COSTS = json.dumps({"approach(d1)": 4.5, "gothrough(d1)": 2.0}, indent=1)


@FUZZ
@given(values=mutated(VALUES), costs=mutated(COSTS))
def test_damaged_learned_values_and_costs(values, costs, tmp_path):
    read_or_located(tmp_path / "values.json", values, Sarsa.load)
    read_or_located(tmp_path / "costs.json", costs,
                    lambda p: KnowledgeBase.from_building(load_building(), "l1_101").load_costs(p))


LEXICON = json.dumps({"version": 1, "entries": [{"word": "java", "category": "N", "meaning": "coffee"}],
                      "weights": {"lex:java": 1.0}}, indent=1)
WORDS = json.dumps({"format": 1, "explorations": {"cup": [[0.1, 0.2]]}, "labels": {"red": {"cup": [True]}}})


@FUZZ
@given(lexicon=mutated(LEXICON), words=mutated(WORDS))
def test_a_damaged_lexicon_and_i_spy_words(lexicon, words, tmp_path):
    path = tmp_path / "lexicon.json"
    path.write_text(lexicon, encoding="utf-8")
    try:
        load(path)
    except CorruptLexicon as error:
        assert str(path) in str(error)
    learned, why = load_kept(path)  # what a mission does: the bootstrap lexicon, and why
    assert learned is not None and (not why or str(path) in why)
    path = tmp_path / "ispy.json"
    path.write_text(words, encoding="utf-8")
    try:
        load_words(path)
    except CorruptWords as error:
        assert str(path) in str(error)


def test_a_learning_mission_puts_unreadable_values_aside_and_says_so(tmp_path):
    from app.run.mission import load_mission
    from app.run.runner import Runner
    from world.sarsa import values_file

    mission = load_mission(REPO / "missions" / "learn_mail.yaml", overrides={"values": str(tmp_path)})
    damaged = values_file(tmp_path, mission.params["goal"])
    damaged.write_text('{"q": {"s a": "not a number"}}', encoding="utf-8")
    runner = Runner(mission)
    result = runner.run()
    (_, event), = result.trace.events("learned_data_unreadable")
    assert event["file"] == str(damaged) and Path(event["kept_as"]).read_text() == '{"q": {"s a": "not a number"}}'
    assert result.outcome == "succeeded" and json.loads(damaged.read_text())["episodes"] == 1
    assert any("could not be read" in n for n in runner.summary.notes)


def test_a_mission_whose_learned_costs_are_damaged_is_refused_with_where(write, capsys):
    from app.cli import main

    write("lab/costs.json", '{"approach(d1_lab)": 4.5,')
    mission = (REPO / "missions" / "delivery.yaml").read_text().replace("tree: ../trees/", f"tree: {REPO}/trees/")
    path = write("lab/m.yaml", mission.replace("knowledge:\n", "knowledge:\n  costs: costs.json\n", 1))
    assert main(["run", str(path), "--quiet"]) == 2
    assert "costs.json:1:26: learned costs: not JSON" in capsys.readouterr().err


def _journal_text() -> str:
    from app.run.journal import Journal
    from app.run.summary import Exchange, Summary
    from hal.interfaces import Pose2D

    kb = KnowledgeBase({"loc(l1_cor)", "served(alice,coffee)"}, notinside={("bob", "l1_110")},
                       told={("bob", "l1_110"): "carol"}, learned={"approach(d1_lab)": 7.5})
    summary = Summary(actions=["approach(d1_lab)"], failed=[("x", "y")], asked_what=[Exchange("Hello?", "yes", "bob")],
                      said=["Hi."], replans=1, distance=3.5)
    journal = Journal("/m.yaml", 3, {"person": "alice"}, "default")
    journal.record(12.5, kb, {"bwibot": Pose2D(1.0, 2.0, 0.5, "1")}, summary)
    return json.dumps({"format": "bwi-journal/1", **__import__("dataclasses").asdict(journal)}, indent=1)


JOURNAL = _journal_text()


@FUZZ
@given(text=mutated(JOURNAL))
def test_a_damaged_journal(text, tmp_path):
    from app.run.journal import Journal
    from app.run.summary import Summary

    def resume(path: Path) -> None:
        journal = Journal.load(path)
        journal.restore(KnowledgeBase(set()), Summary())  # what it read is usable
        journal.pose("bwibot")
        journal.faults_still_to_come([{"kind": "kidnap", "at": 20.0, "robot": "", "args": {}}])

    read_or_located(tmp_path / "journal.json", text, resume)
