"""The dialog study's building (scripts/study_building.py) from a tiny corpus written here in the
study's layout and GDC floor 3's real map: its kinds, people, items and north, and that it loads and
understands a command."""

import importlib.util
import os
import pickle
import sys
from pathlib import Path

import pytest

from dialog.language.agent import DialogAgent
from dialog.language.learning import Learner
from world.diagnostics import LoadError
from world.loader import load_building

needs_data = pytest.mark.data("utexas_gdc")
SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "study_building.py"

DIRECTORY = """<tr><td><img src="images/people/B.png"></td><td>Robert "Bob" Brown</td></tr>
<tr><td><img src="images/people/S.png"></td><td>Dr. Sybil Smalt</td></tr>
<tr><td><img src="images/people/W.png"></td><td>Walter Ward, Supervisor</td></tr>"""
FACTS = """# location types
kitchen(3520)
lab(3414b)
office(3422)
office(3430)
office(3510)
printer(3506)
possesses(b, 3510)
possesses(s, 3430)
possesses(w, 3422)
northof(3416, 3414)
eastof(3416, 3410)
northof(3414, 3416)
"""


@pytest.fixture
def script():
    spec = importlib.util.spec_from_file_location("study_building", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules["study_building"] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    yield module
    del sys.modules["study_building"]


def corpus(root: Path, annotations: object = None) -> Path:
    files = {"www/index.php": DIRECTORY, "ispy_setting/static_facts.txt": FACTS,
             "ispy_setting/parsing_resources/ont.txt": "can:<i,t>\nmug:<i,t>\nthing:<i,t>\nred:<i,t>\n",
             "ispy_setting/parsing_resources/mturk_lex.txt":
                 "can :- N : can\nmug :- N : mug\nthing :- N : thing\nred :- N/N : lambda P:<i,t>.(and(red, P))\n"}
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    (root / "www/images/objects").mkdir(parents=True)
    for n in range(4):
        (root / f"www/images/objects/oidx_{n}.jpg").write_bytes(b"")
    source = root / "ispy_setting/perception_resources/source"
    source.mkdir(parents=True)
    (source / "predicates.pickle").write_bytes(pickle.dumps(["can", "mug", "thing", "red"], protocol=2))
    marks = annotations if annotations is not None else {0: [1, 0, 1, 1], 1: [0, 1, 1, 0], 2: [0, 0, 1, 0],
                                                         3: [0, 0, 0, 0]}
    (source / "full_annotations.pickle").write_bytes(pickle.dumps(marks, protocol=2))
    return root


@needs_data
def test_the_study_building_has_the_studys_words_on_gdc3(script, tmp_path):
    out = tmp_path / "study.yaml"
    building, fraction, dropped = script.write(corpus(tmp_path / "gda"), out)
    assert load_building(out) is building and building.north == 270.0
    rooms = building.locations
    assert (rooms["l3_520"].kind, rooms["l3_520"].names) == ("kitchen", ["3520"])
    assert rooms["l3_506"].kind == "printer room" and rooms["l3_414b"].kind == "lab"
    assert rooms["l3_400"].kind == "corridor" and rooms["l3_elev_east"].kind == "elevator"
    assert rooms["l3_436"].kind == "room" and rooms["l3_436"].names == []  # no fact about it in this corpus
    walter, bob, sybil = (building.people[n] for n in ("walter", "robert", "sybil"))
    assert (walter.office, walter.full_name, walter.title) == ("l3_422", "Walter Ward", "Supervisor")
    assert (bob.office, bob.nicknames, sybil.title) == ("l3_510", ["Bob", "B"], "Dr.")
    # A noun true of half the objects or more ("thing") names none of them; one true of fewer does.
    assert {n: i.aliases for n, i in building.items.items()} == {
        "oidx_0": ["can"], "oidx_1": ["mug"], "oidx_2": [], "oidx_3": []}
    assert fraction == pytest.approx(2 / 3)  # north 270: the third fact says the opposite of the first
    assert script.agreement(script.read_facts(tmp_path / "gda/ispy_setting/static_facts.txt"), building, 90) == \
        pytest.approx(1 / 3)
    assert len(dropped) <= 2 and len(building.doors) > 60  # the map's doors and its openings without one
    learner = Learner(building)
    agent = DialogAgent(learner.parser, learner.grounder)
    agent.hear("go to the kitchen")
    assert agent.belief.best("location")[0][0] == "l3_520"


@needs_data
def test_a_pickle_with_anything_but_plain_numbers_is_refused(script, tmp_path, capsys):
    class Loud:  # os.system, not print: Ray, once imported in this process, puts its own print in builtins
        def __reduce__(self):
            return (os.system, ("echo ran",))

    root = corpus(tmp_path / "gda", annotations={0: [Loud()]})
    assert all(entry is None for entry in script.items(root).values())
    assert f"refusing {os.system.__module__}.system" in capsys.readouterr().err


@needs_data
def test_the_script_says_what_it_wrote_and_a_missing_corpus_is_exit_2(script, tmp_path, capsys):
    out = tmp_path / "study.yaml"
    assert script.main(["--corpus", str(corpus(tmp_path / "gda")), "--out", str(out)]) == 0
    said = capsys.readouterr().out
    assert "9 people" not in said and "3 people, 4 items; north 270: 0.67" in said
    assert script.main(["--corpus", str(tmp_path / "none"), "--out", str(out)]) == 2
    assert "not the dialog study's folder" in capsys.readouterr().err


def test_a_compact_building_may_say_where_north_is(tmp_path):
    text = "building: n\n{north}floors:\n  \"1\":\n    rooms:\n      a: {{rect: [0, 0, 4, 4]}}\n"
    (tmp_path / "plain.yaml").write_text(text.format(north=""))
    (tmp_path / "turned.yaml").write_text(text.format(north="north: 270\n"))
    (tmp_path / "bad.yaml").write_text(text.format(north="north: west\n"))
    assert load_building(tmp_path / "plain.yaml").north == 90.0
    assert load_building(tmp_path / "turned.yaml").north == 270.0
    with pytest.raises(LoadError, match=r"bad.yaml:2:\d+: north must be a number"):
        load_building(tmp_path / "bad.yaml")
