"""BT.CPP XML read as BT.CPP 4 reads it: tinyxml2's tolerance, lone and unnamed trees, missing formats,
picking a tree of several, any name BT.CPP takes; refused where BT.CPP refuses, with its reason at the
line and column; BT.CPP's own examples and tests read or refused as BT.CPP does; and the way to YAML
keeping comments, descriptions, models and every tree."""

from __future__ import annotations

import io
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.cli.commands import main
from app.trees.btcpp.to_yaml import xml_to_yaml
from app.trees.btcpp.tolerance import tolerate
from app.trees.btcpp.verify import bad_port_name
from app.trees.btcpp.xml_source import parse_xml
from app.trees.loader import load_tree
from tests import btcpp_corpus as corpus
from world.diagnostics import LoadError

DATA = Path(__file__).parent / "data" / "btcpp"
FMT = 'BTCPP_format="4"'


def write(tmp_path: Path, text: str, name: str = "t.xml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def errors(path: Path | str) -> list[str]:
    with pytest.raises(LoadError) as caught:
        load_tree(path, placeholders=True)
    return [f"{Path(d.path).name}:{d.line}:{d.col}: {d.message}" for d in caught.value.diagnostics]


def bwi(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


# -- tinyxml2's tolerance -------------------------------------------------------------------------

def test_a_bare_ampersand_and_a_less_than_in_a_value_are_read_as_tinyxml2_reads_them():
    root = parse_xml('\n  <?xml version="1.0"?>\n// text beside the root\n<root a="x && y &foo; &amp; &#65; <b>">'
                     "<B>t & u</B></root>", "t.xml")
    assert root.attrs == {"a": "x && y &foo; & A <b>"} and root.children[0].text == "t & u"
    assert root.pos == (4, 1) and root.attr_pos == {"a": (4, 7)}


def test_positions_after_a_tolerated_value_are_those_of_the_file_as_written(tmp_path):
    path = write(tmp_path, f'<root {FMT}>\n  <BehaviorTree ID="t">\n    <Say text="a && b < c" txt="x"/>\n'
                           "  </BehaviorTree>\n</root>\n")
    assert "t.xml:3:28: skill 'say' has no port 'txt' (did you mean 'text'?)" in errors(path)
    assert load_tree(write(tmp_path, path.read_text().replace(' txt="x"', ""))).root.args["text"] == "a && b < c"
    # what tinyxml2 refuses stays refused, where it is
    assert errors(write(tmp_path, f'<root {FMT}>\n  <BehaviorTree ID="t" x=1/>\n</root>')) == [
        "t.xml:2:26: XML syntax error: not well-formed (invalid token)"]


# -- which tree, and of which format -------------------------------------------------------------

def test_a_lone_tree_needs_no_id_and_a_missing_format_is_a_warning(tmp_path, capsys):
    path = write(tmp_path, "<root>\n  <BehaviorTree>\n    <AlwaysSuccess/>\n  </BehaviorTree>\n</root>\n")
    tree = load_tree(path)
    assert tree.name == "BehaviorTree_0" and tree.root.kind == "succeed"  # BT.CPP's name for it
    said = capsys.readouterr().err
    assert "t.xml:1:1: warning: the first tag of the XML (<root>) should have BTCPP_format=\"4\"" in said
    three = write(tmp_path, '<root BTCPP_format="3"><BehaviorTree ID="a"><AlwaysFailure/></BehaviorTree></root>',
                  "three.xml")
    assert load_tree(three).root.kind == "fail"  # BT.CPP 4 reads a version 3 file as its own
    assert 'three.xml:1:7: warning: BTCPP_format="3": read as version 4' in capsys.readouterr().err
    # only alone in its file: beside a <TreeNodesModel> BT.CPP wants the ID
    alone = write(tmp_path, f"<root {FMT}>\n  <BehaviorTree>\n    <AlwaysSuccess/>\n  </BehaviorTree>\n"
                            "  <TreeNodesModel/>\n</root>", "beside.xml")
    assert errors(alone) == ["beside.xml:2:3: The tag <BehaviorTree> must have the attribute [ID] (only a file "
                             "that holds nothing else may leave it out)"]


SEVERAL = f"""<root {FMT}>
  <BehaviorTree ID="Main"><SubTree ID="Step"/></BehaviorTree>
  <BehaviorTree ID="Step"><AlwaysSuccess/></BehaviorTree>
  <BehaviorTree ID="Spare"><Say txt="x"/></BehaviorTree>
</root>
"""


def test_the_caller_picks_one_of_several_trees_by_file_and_id_or_option(tmp_path):
    path = write(tmp_path, SEVERAL)
    assert errors(path) == ["t.xml:1:1: t.xml has 3 trees and no main_tree_to_execute: pick one with t.xml#ID or "
                            "--tree ID (Main, Step, Spare)"]
    assert load_tree(f"{path}#Main").name == "Main"
    assert errors(f"{path}#Nope") == ["t.xml:1:1: t.xml has no tree 'Nope' (its trees: Main, Step, Spare)"]
    code, out, err = bwi("render", str(path), "--tree", "Step")
    assert code == 0 and "succeed" in out
    code, out, err = bwi("validate", f"{path}#Main")
    assert code == 0 and "1 file(s) OK" in out
    code, _, err = bwi("validate", str(path))  # every tree of the file, called or not, as BT.CPP checks them
    assert code == 2 and "t.xml:4:33: skill 'say' has no port 'txt'" in err
    code, _, err = bwi("convert", f"{path}#Main", "--tree", "Step", "--to", "yaml")
    assert code == 2 and "two trees picked: #Main and --tree Step" in err
    code, _, err = bwi("validate", str(tmp_path), "--tree", "Main")
    assert code == 2 and "--tree Main: no BT.CPP XML file is named" in err
    code, _, err = bwi("convert", str(tmp_path / "gone.xml#Main"), "--to", "yaml")
    assert code == 2 and "gone.xml:1:1: no such file" in err


def test_a_mission_is_not_converted_but_points_at_its_tree(repo, monkeypatch):
    monkeypatch.chdir(repo)
    code, out, err = bwi("convert", "missions/square.yaml", "--to", "xml")
    assert code == 2 and out == ""
    assert err.strip() == ("missions/square.yaml:1:1: this is a mission, not a tree; its tree is trees/square.yaml "
                           "(line 10): bwi convert trees/square.yaml --to xml")


# -- names ---------------------------------------------------------------------------------------

def test_any_name_bt_cpp_takes_becomes_a_path_unique_among_siblings(tmp_path):
    path = write(tmp_path, f"""<root {FMT}>
  <BehaviorTree ID="Überprüfung">
    <Sequence name="check . all">
      <AlwaysSuccess name="node.name"/>
      <AlwaysSuccess name="node.name"/>
      <AlwaysSuccess name="成功ノード"/>
      <AlwaysSuccess name="café au lait"/>
    </Sequence>
  </BehaviorTree>
</root>""")
    paths = [n.path for n in load_tree(path).root.walk()]
    assert paths == ["check_all", "check_all/node_name", "check_all/node_name_2", "check_all/succeed",
                     "check_all/cafe_au_lait"]
    two = SEVERAL.replace('<SubTree ID="Step"/>', '<Sequence><SubTree ID="Step" name="s"/><Inverter>'
                          '<SubTree ID="Step" name="s"/></Inverter></Sequence>')
    (found,) = errors(f"{write(tmp_path, two)}#Main")
    assert found.startswith("t.xml:2:95: Duplicate SubTree path detected: 's' (also at line 2)")


# -- refused as BT.CPP refuses ---------------------------------------------------------------------

@pytest.mark.parametrize("body, expected", [
    ('<BehaviorTree ID="t"><AlwaysSuccess/><AlwaysFailure/></BehaviorTree>',
     "2:1: The tag <BehaviorTree> with ID 't' must have exactly 1 child (it has 2)"),
    ('<BehaviorTree ID="Main Tree"><AlwaysSuccess/></BehaviorTree>',
     "2:15: Model name 'Main Tree' contains forbidden character ' '"),
    ('<BehaviorTree ID="Root"><AlwaysSuccess/></BehaviorTree>',
     "2:15: 'Root' is a reserved name and cannot be used as a node type"),
    ('<BehaviorTree ID="Sequence"><AlwaysSuccess/></BehaviorTree>',
     "2:15: The attribute [ID] of tag <BehaviorTree> must not use the name of a registered Node ('Sequence')"),
    ('<BehaviorTree ID="t"><Inverter/></BehaviorTree>',
     "2:22: The node 'Inverter' must have exactly 1 child (it has 0)"),
    ('<BehaviorTree ID="t"><Sequence/></BehaviorTree>', "2:22: The node 'Sequence' must have 1 or more children"),
    ('<BehaviorTree ID="t"><TryCatch><AlwaysSuccess/></TryCatch></BehaviorTree>',
     "2:22: The node 'TryCatch' must have at least 2 children"),
    ('<BehaviorTree ID="t"><Sleep msec="1"><AlwaysSuccess/></Sleep></BehaviorTree>',
     "2:22: The node 'Sleep' must not have any child (it has 1)"),
    ('<BehaviorTree ID="t"><Action/></BehaviorTree>', "2:22: The tag <Action> must have the attribute [ID]"),
    ('<BehaviorTree ID="t"><AlwaysSuccess/></BehaviorTree><TreeNodesModel/><TreeNodesModel/>',
     "2:70: Only a single node <TreeNodesModel> is supported"),
    ('<BehaviorTree ID="t"><AlwaysSuccess/></BehaviorTree><TreeNodesModel><SubTree ID="t">'
     '<input_port name="1port"/></SubTree></TreeNodesModel>', "2:97: Port name '1port' cannot start with a digit"),
    ('<BehaviorTree ID="t"><AlwaysSuccess/></BehaviorTree><TreeNodesModel><SubTree><input_port name="a"/>'
     "</SubTree></TreeNodesModel>", "2:69: Missing attribute 'ID' in SubTree element within TreeNodesModel"),
])
def test_what_bt_cpp_refuses_is_refused_with_its_reason_where_it_is(tmp_path, body, expected):
    assert errors(write(tmp_path, f"<root {FMT}>\n{body}\n</root>")) == [f"t.xml:{expected}"]


def test_a_port_name_is_checked_as_bt_cpp_4_10_checks_it():
    # validatePortName (src/xml_parsing.cpp): std::isdigit on the first byte, forbidden ASCII, reserved attributes
    assert [bad_port_name(n) for n in ("²x", "Tür", "my-port", "_x")] == [None] * 4
    assert bad_port_name("1port") == "Port name '1port' cannot start with a digit"
    assert bad_port_name("a.b") == "Port name 'a.b' contains forbidden character '.'"
    assert bad_port_name("_while") == "Port name '_while' is a reserved attribute name"


def test_a_root_that_is_not_root_is_refused(tmp_path):
    assert errors(write(tmp_path, "<tree/>")) == ["t.xml:1:1: The XML must have a root node called <root>"]


# -- BT.CPP's own XML --------------------------------------------------------------------------------

def outcomes(samples: list[corpus.Sample], folder: Path) -> list[tuple[corpus.Sample, str, str]]:
    corpus.write(samples, folder)
    with redirect_stderr(io.StringIO()):  # BT.CPP's format warnings
        return [(s, *corpus.classify(folder / s.name)) for s in samples]


def wrongly_refused(results: list[tuple[corpus.Sample, str, str]]) -> list[str]:
    """Refused for their structure where BT.CPP's test does not expect a throw (a text in no test: only
    for malformed XML, which tinyxml2 refuses too)."""
    return [why for s, kind, why in results if kind == corpus.REFUSED and not (
        s.throws or (s.throws is None and "XML syntax error" in why))]


def test_the_copied_bt_cpp_files_are_read_or_refused_as_bt_cpp_expects(tmp_path):
    copies = [corpus.Sample(p.name, 0, p.read_text(encoding="utf-8"), "Expected by its test: refused" in
                            p.read_text(encoding="utf-8")) for p in sorted(DATA.glob("*.xml"))]
    results = {s.source: (kind, why) for s, kind, why in outcomes(copies, tmp_path)}
    assert {name: kind for name, (kind, _) in results.items()} == {
        "dotted_name.xml": corpus.READ, "empty_tree.xml": corpus.REFUSED, "log_test.xml": corpus.READ,
        "lone_tree.xml": corpus.READ, "tree_named_root.xml": corpus.REFUSED}
    assert results["empty_tree.xml"][1].endswith(
        "empty_tree.xml:27:5: The tag <BehaviorTree> with ID 'ReceiveGuest' must have exactly 1 child (it has 0)")


@pytest.mark.skipif(not corpus.MIRROR.is_dir(), reason="no fetched BehaviorTree.CPP repository")
def test_every_xml_of_bt_cpp_examples_and_tests_is_read_or_refused_as_bt_cpp_does(tmp_path):
    results = outcomes(corpus.samples(), tmp_path)
    assert len(results) > 300
    assert wrongly_refused(results) == []
    read = [s for s, kind, _ in results if kind == corpus.READ]
    assert len(read) >= 60  # what needs no node of BT.CPP's we lack, nor one of the test's own
    assert all(s.throws is not None or kind != corpus.REFUSED or "XML syntax" in why for s, kind, why in results)


# -- to YAML ---------------------------------------------------------------------------------------

COMMENTED = f"""<?xml version="1.0"?>
<!-- written by hand -->
<root {FMT} main_tree_to_execute="Main">
  <!-- the main tree -->
  <BehaviorTree ID="Main" _description="Says hello, then waits">
    <Sequence>
      <!-- first say it -->
      <Say text="hello &amp; welcome" _description="the greeting"/>
      <SubTree ID="Wait"/>
      <!-- end of the sequence -->
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Wait"><Sleep msec="500"/></BehaviorTree>
  <!-- never called -->
  <BehaviorTree ID="Spare"><AlwaysFailure/></BehaviorTree>
  <TreeNodesModel>
    <Action ID="SaySomething"><description>Says it</description>
      <input_port name="message" type="std::string">what to say</input_port></Action>
    <Action ID="Say"><input_port name="text"/></Action>
  </TreeNodesModel>
</root>
"""


def shape(tree):
    return [(n.path, n.kind, {k: repr(v) for k, v in n.args.items()}) for n in tree.root.walk()]


def test_to_yaml_keeps_comments_descriptions_models_and_every_tree(tmp_path):
    path = write(tmp_path, COMMENTED)
    files = xml_to_yaml(path)
    assert list(files) == ["Main.yaml", "Wait.yaml", "Spare.yaml"]  # the one never called too
    assert files["Main.yaml"] == """\
# written by hand
# BT.CPP node models of the XML file's <TreeNodesModel> (not nodes of ours):
#   Action SaySomething: Says it
#     input message (type std::string): what to say
# the main tree
tree: Main
doc: Says hello, then waits
root:
  sequence:
    memory: true
    children:
    # first say it
    # description: the greeting
    - say:
        text: hello & welcome
    - subtree:
        file: Wait.yaml
    # end of the sequence
"""
    assert files["Spare.yaml"].startswith("# never called\ntree: Spare\n")
    out = tmp_path / "yaml"
    out.mkdir()
    for name, text in files.items():
        (out / name).write_text(text)
    assert shape(load_tree(out / "Main.yaml")) == shape(load_tree(path))
    assert shape(load_tree(out / "Spare.yaml")) == shape(load_tree(f"{path}#Spare"))


def test_convert_writes_the_picked_tree_where_told_and_the_others_beside_it(tmp_path):
    path = write(tmp_path, SEVERAL.replace('<Say txt="x"/>', "<AlwaysFailure/>"))
    code, out, err = bwi("convert", str(path), "--tree", "Step", "--to", "yaml", "-o", str(tmp_path / "y" / "s.yaml"))
    assert code == 0 and out.strip().endswith("s.yaml and Main.yaml, Spare.yaml beside it"), err
    assert "file: s.yaml" in (tmp_path / "y" / "Main.yaml").read_text()  # the main file under its new name
    code, out, err = bwi("validate", str(tmp_path / "y"))
    assert code == 0 and "3 file(s) OK" in out, err


def test_the_data_copies_carry_bt_cpp_licence():
    for path in DATA.glob("*.xml"):
        text = path.read_text(encoding="utf-8")
        assert "The MIT License (MIT)" in text and "Michele Colledanchise" in text, path.name


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet=st.sampled_from(list('<>&;"\'=/ \nabx?!-[]#')), max_size=60))
def test_the_tolerance_keeps_every_line_and_column(text):
    tolerated = tolerate(text)
    assert len(tolerated.text) == len(text)
    assert [i for i, c in enumerate(tolerated.text) if c == "\n"] == [i for i, c in enumerate(text) if c == "\n"]
    for written, read in zip(text, tolerated.text):  # a character kept, blanked, or standing for a '&' or '<'
        assert read in (written, " ") or (read, written) in ((tolerated.amp, "&"), (tolerated.lt, "<")), (written, read)


def test_a_tree_read_twice_under_one_id_is_the_last_one_read_as_in_bt_cpp(tmp_path, capsys):
    write(tmp_path, f'<root {FMT}><BehaviorTree ID="Main"><AlwaysFailure/></BehaviorTree></root>', "lib.xml")
    path = write(tmp_path, f'<root {FMT}>\n  <include path="lib.xml"/>\n  <BehaviorTree ID="Main"><AlwaysSuccess/>'
                           "</BehaviorTree>\n</root>")
    assert load_tree(path).root.kind == "succeed"  # BT.CPP reads the included file first
    assert "t.xml:3:17: warning: a second tree with the ID 'Main' (the other in" in capsys.readouterr().err


def test_a_mission_picks_a_tree_of_a_bt_cpp_file_by_its_id(tmp_path):
    from app.run.mission import load_mission

    write(tmp_path, SEVERAL, "lib.xml")
    write(tmp_path, "mission: m\nbuilding: default\ntree: lib.xml#Main\n", "m.yaml")
    assert load_mission(tmp_path / "m.yaml").tree.name == "Main"
    write(tmp_path, "mission: m\nbuilding: default\ntree: lib.xml\n", "n.yaml")
    with pytest.raises(LoadError) as caught:
        load_mission(tmp_path / "n.yaml")
    assert [f"{Path(d.path).name}:{d.line}:{d.col}: {d.message}" for d in caught.value.diagnostics] == [
        "n.yaml:3:7: lib.xml has 3 trees and no main_tree_to_execute: pick one with lib.xml#ID (Main, Step, Spare)"]
