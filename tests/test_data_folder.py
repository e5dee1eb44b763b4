"""Learned data and caches live in the data folder (BWI_DATA, --data, or the user's), never in the
checkout; `bwi data` says where and clears it."""


from app.cli import main
from app.run.progress import StatusLine
from dialog.pomdp import Model, solve
from world.storage import data_dir


def test_the_data_folder_comes_from_the_option_the_environment_or_the_user(tmp_path, monkeypatch):
    assert data_dir(tmp_path / "given") == tmp_path / "given"
    monkeypatch.setenv("BWI_DATA", str(tmp_path / "env"))
    assert data_dir() == tmp_path / "env"
    monkeypatch.delenv("BWI_DATA")
    assert data_dir().name == "bwibots"  # platformdirs: ~/.local/share/bwibots on Linux


def test_learned_values_go_to_the_data_folder_and_bwi_data_clears_them(repo, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # wherever the user runs it: nothing lands there
    data = tmp_path / "data"
    assert main(["run", str(repo / "missions" / "learn_mail.yaml"), "--data", str(data), "--quiet"]) in (0, 1)
    kept = list((data / "values").iterdir())
    assert len(kept) == 1 and kept[0].suffix == ".json"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data"]
    assert not (repo / "learned").exists()
    capsys.readouterr()
    assert main(["data", "--data", str(data)]) == 0
    out = capsys.readouterr().out
    assert f"data folder: {data}" in out and "values: 1 file(s)" in out
    assert main(["data", "--data", str(data), "--clear"]) == 0
    assert not (data / "values").exists() and "cleared" in capsys.readouterr().out


def test_policy_solving_reports_its_progress_and_the_status_line_shows_it():
    model = Model((["coffee", "tea"], ["l1", "l2"], ["ann", "bob"]), penalty=20.0)
    import numpy as np

    seen = []
    solve(model, [np.full(len(model.states), 1 / len(model.states))], points=40, iterations=8,
          progress=lambda done, total: seen.append((done, total)))
    assert seen[0] == (0, 8) and seen[-1] == (8, 8) and all(t == 8 for _, t in seen)
    line = StatusLine(None, enabled=False)
    line.progress("solving", 3, 8)  # shown only on a terminal; never raises elsewhere
    assert line.text() == "starting"


def test_on_a_terminal_long_work_shows_what_it_is_doing_with_a_bar():
    import io

    from rich.console import Console

    screen = io.StringIO()
    line = StatusLine(None, console=Console(file=screen, force_terminal=True, width=120))
    line.progress("solving the dialog policy (CORPP)", 15, 60)
    line.close()
    shown = screen.getvalue()
    assert "solving the dialog policy (CORPP)" in shown and "[######" in shown and "15/60" in shown
