"""The `bwi` command as a user runs it: exit codes, messages, files written."""

import json
import subprocess
import sys

import pytest

from app.cli import main


def bwi(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "app", *args], capture_output=True, text=True, cwd=cwd)


def test_validate_the_shipped_trees_and_missions(repo, capsys, monkeypatch):
    monkeypatch.chdir(repo)
    assert main(["validate", "trees", "missions"]) == 0
    assert "OK" in capsys.readouterr().out


def test_validate_reports_file_line_and_exits_2(write, capsys):
    bad = write("syntax.yaml", "root:\n  sequence: [\n")
    unknown = write("unknown.yaml", "root:\n  sequence:\n    - wiat: {seconds: 1}\n")
    assert main(["validate", str(bad), str(unknown), str(bad.parent / "missing.yaml")]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:3:1: YAML syntax error" in err
    assert f"{unknown}:3:7: unknown node type 'wiat' (did you mean 'wait'" in err  # the nearest first
    assert "missing.yaml:1:1: no such file or folder" in err
    assert "Traceback" not in err


def test_wrong_arguments_print_usage_and_exit_2(repo):
    for args in (["run"], ["frobnicate"], ["run", "missions/square.yaml", "--seed", "x"], []):
        result = bwi(*args, cwd=repo)
        assert result.returncode == 2, args
        assert "usage: bwi" in result.stderr and "Traceback" not in result.stderr


def test_run_writes_identical_traces_for_the_same_seed(repo, tmp_path):
    a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    first = bwi("run", "missions/square.yaml", "--seed", "7", "--trace", str(a), cwd=repo)
    second = bwi("run", "missions/square.yaml", "--seed", "7", "--trace", str(b), cwd=repo)
    assert first.returncode == second.returncode == 0, first.stderr
    assert "mission square succeeded" in first.stdout
    assert a.read_bytes() == b.read_bytes()
    header = json.loads(a.read_text().splitlines()[0])
    assert header["tick"] == 0 and header["seed"] == 7


def test_run_with_overrides_and_bad_input(repo, capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(repo)
    assert main(["run", "missions/square.yaml", "--set", "laps=1", "--set", "side=0.5", "--quiet"]) == 0
    assert capsys.readouterr().out.startswith("mission square succeeded")  # --quiet hides the status line only
    assert main(["run", "missions/square.yaml", "--set", "side=wide"]) == 2
    assert "command line: parameter 'side' expects float, got str 'wide'" in capsys.readouterr().err
    assert main(["run", "missions/square.yaml", "--building", str(tmp_path / "nowhere.yaml")]) == 2
    assert "building not found" in capsys.readouterr().err
    assert main(["run", "missions/nope.yaml"]) == 2
    assert "file not found" in capsys.readouterr().err


def test_a_mission_that_fails_exits_1(write, capsys):
    write("t.yaml", "root:\n  timeout: {seconds: 0.5, child: {running: }}\n")
    mission = write("m.yaml", "tree: t.yaml\n")
    assert main(["run", str(mission)]) == 1
    assert "failed (tree failed: timed out) after 6 ticks" in capsys.readouterr().out


def test_replay_shows_statuses_at_a_tick(repo, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(repo)
    trace = tmp_path / "t.jsonl"
    assert main(["run", "missions/square.yaml", "--trace", str(trace), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["replay", str(trace), "--tick", "40"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("tick 40  time 4.000 s  mission square")
    assert "--> drive [✓ SUCCESS]" in out and "--> turn [* RUNNING]" in out
    assert main(["replay", str(trace), "--tick", "100000"]) == 2
    assert "outside the trace" in capsys.readouterr().err


def test_render_formats(repo, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(repo)
    assert main(["render", "trees/square.yaml"]) == 0
    text = capsys.readouterr().out
    assert "[+] side_a (subtree)" in text and "--> drive" in text
    assert main(["render", "trees/square.yaml", "--format", "dot", "-o", str(tmp_path / "t.dot")]) == 0
    dot = (tmp_path / "t.dot").read_text()
    assert dot.startswith("digraph tree {") and "->" in dot
    assert main(["render", "trees/square.yaml", "--format", "svg", "-o", str(tmp_path / "t.svg")]) == 0
    import xml.etree.ElementTree as ET

    svg = ET.parse(tmp_path / "t.svg").getroot()
    assert svg.tag.endswith("svg") and len(svg.findall("{http://www.w3.org/2000/svg}rect")) == 23


def test_skills_listing(capsys):
    assert main(["skills", "--json"]) == 0
    out = capsys.readouterr().out
    # strict JSON, as the view sends it to a browser: no Infinity (an infinite default is written 'inf')
    listing = {s["name"]: s for s in json.loads(out, parse_constant=lambda word: pytest.fail(f"not JSON: {word}"))}
    assert {"wait", "drive", "turn", "log", "set", "check", "scripted"} <= set(listing)
    wait = listing["wait"]
    assert wait["doc"].startswith("RUNNING until")
    assert wait["ports"] == [{"name": "seconds", "direction": "in", "type": "float", "required": True,
                              "default": None, "doc": "how long to wait"}]
    assert main(["skills"]) == 0
    assert "drive: Drive straight" in capsys.readouterr().out


@pytest.mark.parametrize("folder", ["trees", "missions"])
def test_schema_accepts_the_shipped_files_and_rejects_mistakes(repo, tmp_path, folder):
    jsonschema = pytest.importorskip("jsonschema")
    import yaml

    assert main(["schema", "--out", str(tmp_path)]) == 0
    kind = "tree" if folder == "trees" else "mission"
    schema = json.loads((tmp_path / f"{kind}.schema.json").read_text())
    validator = jsonschema.Draft202012Validator(schema)
    for path in sorted((repo / folder).glob("*.yaml")):
        errors = list(validator.iter_errors(yaml.safe_load(path.read_text())))
        assert not errors, (path, errors[0].message)
    if folder == "trees":
        assert list(validator.iter_errors({"root": {"wiat": {"seconds": 1}}}))
        assert list(validator.iter_errors({"root": {"wait": {"secnds": 1}}}))
    else:
        assert list(validator.iter_errors({"tree": "x.yaml", "hal": "simulation"}))


def test_unwritable_output_is_an_input_error(repo, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(repo)
    (tmp_path / "a_file").write_text("")
    assert main(["run", "missions/square.yaml", "--trace", str(tmp_path / "a_file" / "t.jsonl")]) == 2
    err = capsys.readouterr().err
    assert "bwi run: " in err and "Traceback" not in err


def test_outputs_go_into_folders_made_for_them(repo, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(repo)
    assert main(["run", "missions/square.yaml", "--quiet", "--trace", str(tmp_path / "t" / "t.jsonl")]) == 0
    assert main(["render", "trees/square.yaml", "-o", str(tmp_path / "r" / "square.txt")]) == 0
    assert main(["world", "render", "default", "-o", str(tmp_path / "w" / "map.png")]) == 0
    assert all((tmp_path / p).is_file() for p in ("t/t.jsonl", "r/square.txt", "w/map.png"))


def test_interrupt_exits_130_after_stopping(write, capsys):
    import tests.test_runner  # noqa: F401  (registers the test_interrupt skill)

    write("t.yaml", "root:\n  test_interrupt: {at: 2}\n")
    mission = write("m.yaml", "tree: t.yaml\n")
    trace = mission.parent / "t.jsonl"
    assert main(["run", str(mission), "--trace", str(trace)]) == 130
    assert "interrupted; the robot was stopped" in capsys.readouterr().err
    last = json.loads(trace.read_text().splitlines()[-1])
    assert {"kind": "hal", "robot": "bwibot", "command": "velocity", "linear": 0.0, "angular": 0.0} in last["events"]
    assert last["events"][-1]["reason"] == "interrupted"


def test_version_and_what_set_does(capsys):
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0 and capsys.readouterr().out.startswith("bwi ")
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert "set one of the mission's params:" in help_text and "or 'charger'" in help_text
    assert "(.png, .svg or .pdf)" in help_text


def test_the_readme_shows_the_square_mission_as_it_is(repo):
    import yaml

    readme = (repo / "README.md").read_text()
    block = readme.split("# missions/square.yaml\n", 1)[1].split("```", 1)[0]
    shown = yaml.safe_load(block)
    actual = yaml.safe_load((repo / "missions" / "square.yaml").read_text())
    assert {k: v for k, v in actual.items() if k != "doc"} == shown
