"""`bwi run` with argument strings a user might type (or mistype): whatever they are, the command
ends with an exit code (0, 1, 2 or usage) and a message, never a Python traceback."""

import contextlib
import io

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.cli import main

text = st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), max_size=12)
name = st.one_of(text, st.sampled_from(["alice", "Alice", "nobody", "l1_101", "charger", "d1_lab", "", "=", "@"]))
missions = st.sampled_from(["missions/square.yaml", "square", "squar", "missions/none.yaml", "missions",
                            "trees/square.yaml", "README.md", "", "-", "pyproject.toml"])
options = st.lists(st.one_of(
    st.tuples(st.just("--set"), st.builds(lambda k, v: f"{k}={v}", st.sampled_from(["side", "laps", "person", "x", ""]),
                                          name)),
    st.tuples(st.just("--set"), text),
    st.tuples(st.just("--seed"), st.one_of(text, st.integers(-5, 5).map(str))),
    st.tuples(st.just("--person"), st.builds(lambda a, b: f"{a}@{b}", name, name)),
    st.tuples(st.just("--start"), name),
    st.tuples(st.just("--plot"), st.builds(lambda n, s: n + s, text,
                                           st.sampled_from(["", ".png", ".gif", ".pdf", "/"]))),
    st.tuples(st.just("--building"), st.one_of(text, st.sampled_from(["default", "missions", "README.md"]))),
    st.tuples(st.just("--summary"), st.sampled_from(["text", "json", "xml"])),
    st.tuples(st.sampled_from(["--quiet", "--frobnicate", "--timings", "-x"])),
), max_size=4).map(lambda groups: [part for group in groups for part in group])


@settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mission=missions, rest=options)
def test_bwi_run_never_shows_a_traceback(repo, monkeypatch, tmp_path, mission, rest):
    monkeypatch.chdir(tmp_path)  # whatever it writes (a --plot picture) lands here, not in the checkout
    if mission and (repo / mission).exists():
        mission = str(repo / mission)
    argv = ["run", mission, *rest, "--trace", str(tmp_path / "t.jsonl"), "--set", "laps=1"]
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(argv)
        except SystemExit as exit_:  # argparse: usage and exit 2
            code = exit_.code
    assert code in (0, 1, 2), (argv, err.getvalue())
    assert "Traceback" not in err.getvalue()
    if code == 2:
        assert err.getvalue().strip(), argv  # bad input always says what was wrong


@pytest.mark.parametrize("argv", [["run"], ["run", "square", "--seed"], ["run", "square", "--summary", "xml"]])
def test_wrong_arguments_print_usage(argv, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2 and "usage: bwi run" in capsys.readouterr().err


def test_a_negative_seed_is_a_usage_error_not_a_traceback(write, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["run", "square", "--seed", "-1"])
    assert exit_.value.code == 2 and "invalid seed -1: a whole number, 0 or more" in capsys.readouterr().err
    mission = write("m.yaml", "tree: t.yaml\nseed: -3\n")
    write("t.yaml", "root:\n  wait: {seconds: 1}\n")
    assert main(["run", str(mission)]) == 2
    assert "m.yaml:2:7: seed must be 0 or more" in capsys.readouterr().err
