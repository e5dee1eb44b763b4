"""`bwi sweep` on a real Ray cluster (a head with 2 CPUs on loopback, tests/ray_support.py): the same
summaries as serial `bwi run`s, a worker killed mid-sweep, --resume after Ctrl-C, and bad input
refused before anything is launched."""

from __future__ import annotations

import io
import json
import os
import shutil
import signal
import subprocess
import sys
from contextlib import redirect_stdout
from pathlib import Path

import pytest

from app.cli import main
from app.sweep.head import start_ray_head
from app.sweep.pool import Job, PoolError, RayPool, map_jobs
from hal.net import free_port
from tests.conftest import REPO

SQUARE = REPO / "missions" / "square.yaml"
SEEDS = range(1, 7)
WAIT = 600.0  # seconds for a whole sweep on a slow machine: a wait for the process, never a sleep


@pytest.fixture(scope="module")
def ray_head():
    head = start_ray_head(cpus=2)
    yield head
    head.stop()


def summaries(folder: Path) -> dict[int, dict]:
    rows = [json.loads(line) for line in (folder / "results.jsonl").read_text().splitlines()]
    return {r["seed"]: {k: v for k, v in r["summary"].items() if k != "wall_seconds"} for r in rows}


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """What 6 `bwi run`s print, one after another, each with an empty data folder as a sweep's runs have."""
    out = {}
    for seed in SEEDS:
        text = io.StringIO()
        with redirect_stdout(text):
            assert main(["run", str(SQUARE), "--seed", str(seed), "--summary", "json",
                         "--data", str(tmp_path_factory.mktemp("data"))]) == 0
        out[seed] = {k: v for k, v in json.loads(text.getvalue()).items() if k != "wall_seconds"}
    return out


def test_a_sweep_on_ray_gives_the_summaries_of_serial_runs_and_a_report(ray_head, serial, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["sweep", str(SQUARE), "--seeds", "1-2", "--set", "laps=1", "--address", ray_head.address,
                 "--no-ship", "--out", str(out)]) == 0
    first = summaries(out)
    assert main(["sweep", str(SQUARE), "--seeds", "1-6", "--address", ray_head.address, "--no-ship",
                 "--grid", "laps=2", "--out", str(tmp_path / "two"), "--trace"]) == 0
    assert summaries(tmp_path / "two") == serial  # laps=2 is the mission's own value: the same runs
    assert all(first[s]["outcome"] == "succeeded" and first[s]["ticks"] < serial[s]["ticks"] for s in (1, 2))
    rows = [json.loads(line) for line in (tmp_path / "two" / "results.jsonl").read_text().splitlines()]
    assert [r["seed"] for r in rows] == list(SEEDS) and all(r["params"] == {"laps": 2} for r in rows)
    assert len({r["worker"] for r in rows}) >= 2  # both workers took runs
    trace = (tmp_path / "two" / "runs" / f"{rows[0]['key']}.trace.jsonl").read_text().splitlines()
    assert json.loads(trace[0])["seed"] == 1
    csv = (tmp_path / "two" / "results.csv").read_text().splitlines()
    assert csv[0].startswith("index,seed,laps,status,outcome") and len(csv) == 7
    capsys.readouterr()
    assert main(["sweep", "report", str(tmp_path / "two")]) == 0
    report = capsys.readouterr().out
    assert "laps" in report and "simulated s" in report and (tmp_path / "two" / "report.png").stat().st_size > 0


def test_by_default_a_sweep_starts_a_local_ray_of_its_own_with_its_token_in_its_own_folder(ray_head, serial, tmp_path):
    """The example, by its name, with no --address: a Ray of the sweep's own, not the cluster already up
    (`ray_head`; one Ray started per test is 13 s of the suite). Ray 2.61 makes a token for a cluster it
    starts and keeps it in ~/.ray/auth_token unless told where it is: a sweep's own Ray keeps it in its
    own folder, gone with it."""
    from world.storage import cache_dir

    home = tmp_path / "home"
    home.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_AUTH")}
    env.update(HOME=str(home), NUMBA_CACHE_DIR=str(cache_dir() / "numba"))  # the kernels compiled already
    done = subprocess.run([sys.executable, "-m", "app", "sweep", "square", "--seeds", "1-2", "--workers", "2",
                           "--out", str(tmp_path / "out"), "--quiet"], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=WAIT)
    assert done.returncode == 0, done.stderr
    assert summaries(tmp_path / "out") == {s: serial[s] for s in (1, 2)}
    assert not (home / ".ray").exists(), sorted(p.name for p in (home / ".ray").iterdir())
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["results.csv", "results.jsonl", "runs",
                                                                     "sweep.json"]


DIE_ONCE = '''
import os
import signal

from py_trees.common import Status
from skills.base import Skill
from skills.ports import PortInformation


class DieOnce(Skill, tag="die_once"):
    """The first run anywhere to tick this kills its own process, as the kernel's OOM killer would."""

    INPUT_PORTS = {"marker": PortInformation(str, description="a file: there once someone has died")}
    OUTPUT_PORTS = {}

    def update(self):
        try:
            os.close(os.open(self.get_input("marker"), os.O_CREAT | os.O_EXCL))
        except FileExistsError:
            return Status.SUCCESS
        os.kill(os.getpid(), signal.SIGKILL)
'''


def test_a_worker_killed_mid_sweep_costs_one_retry_and_every_run_is_done(ray_head, serial, tmp_path, monkeypatch):
    import py_trees.ports

    # the run below, in this process, imports die_once.py and registers its skill: gone again after the
    # test (py_trees keeps its registry in a module global), or later tests would see it among the skills
    monkeypatch.setattr(py_trees.ports, "_REGISTRY", dict(py_trees.ports._REGISTRY))
    lab = tmp_path / "lab"  # the folder shipped to the workers: mission, trees and the skill module
    lab.mkdir()
    for name in ("square.yaml", "drive_side.yaml"):
        shutil.copy(REPO / "trees" / name, lab / name)
    (lab / "die_once.py").write_text(DIE_ONCE)
    (lab / "tree.yaml").write_text(
        "tree: dies\nparams: {marker: {type: str}}\nroot:\n  sequence:\n    children:\n"
        "      - wait: {seconds: 2}\n      - die_once: {marker: '${marker}'}\n"
        "      - subtree: {file: square.yaml, params: {side: 1.5, laps: 2}}\n")
    mission = SQUARE.read_text().replace("tree: ../trees/square.yaml", "tree: tree.yaml\nmodules: [die_once.py]")
    (lab / "mission.yaml").write_text(mission.replace("params:\n  side: 1.5\n  laps: 2\n", "params: {}\n"))
    monkeypatch.chdir(lab)
    marker = tmp_path / "died"
    assert main(["sweep", "mission.yaml", "--seeds", "1-6", "--set", f"marker={marker}", "--address",
                 ray_head.address, "--out", str(tmp_path / "out")]) == 0
    assert marker.exists()  # a worker did die
    rows = [json.loads(line) for line in (tmp_path / "out" / "results.jsonl").read_text().splitlines()]
    assert [r["status"] for r in rows] == ["done"] * 6 and sorted(r["attempts"] for r in rows) == [1] * 5 + [2]
    assert all(r["summary"]["outcome"] == "succeeded" for r in rows)
    (retried,) = [r for r in rows if r["attempts"] == 2]  # its second try is the run, whole, as if alone
    text = io.StringIO()
    with redirect_stdout(text):
        assert main(["run", "mission.yaml", "--seed", str(retried["seed"]), "--set", f"marker={marker}",
                     "--summary", "json", "--data", str(tmp_path / "data")]) == 0
    alone = json.loads(text.getvalue())
    assert {k: v for k, v in retried["summary"].items() if k != "wall_seconds"} == \
        {k: v for k, v in alone.items() if k != "wall_seconds"}


def test_resume_after_an_interrupted_sweep_runs_only_the_missing_runs(ray_head, serial, tmp_path):
    out = tmp_path / "out"
    command = [sys.executable, "-m", "app", "sweep", str(SQUARE), "--seeds", "1-6", "--address", ray_head.address,
               "--no-ship", "--out", str(out)]
    sweep = subprocess.Popen(command, stderr=subprocess.PIPE, text=True, cwd=REPO)
    for line in sweep.stderr:  # interrupt it once two runs are in
        if line.startswith("run 2/6"):
            sweep.send_signal(signal.SIGINT)
            break
    rest = sweep.communicate(timeout=WAIT)[1]
    assert sweep.returncode == 130 and "--resume" in rest, rest
    kept = {f.name: f.stat().st_mtime_ns for f in (out / "runs").glob("*.json")}
    assert 2 <= len(kept) < 6
    refused = subprocess.run(command, capture_output=True, text=True, cwd=REPO, timeout=WAIT)
    assert refused.returncode == 2 and "add --resume" in refused.stderr
    resumed = subprocess.run(command + ["--resume"], capture_output=True, text=True, cwd=REPO, timeout=WAIT)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{len(kept)} already done, running {6 - len(kept)}" in resumed.stderr
    assert resumed.stderr.count("\nrun ") == 6 - len(kept)
    assert {f.name: f.stat().st_mtime_ns for f in (out / "runs").glob("*.json") if f.name in kept} == kept
    assert summaries(out) == serial


def test_a_job_that_raises_is_tried_twice_then_reported_and_the_others_go_on(ray_head):
    pool = RayPool(address=ray_head.address)
    try:
        outcomes = {o.key: o for o in pool.run(int, [Job("three", ("3",)), Job("x", ("x",))])}
    finally:
        pool.close()
    assert outcomes["three"].value == 3 and outcomes["three"].attempts == 1
    assert outcomes["x"].attempts == 2 and outcomes["x"].error.startswith("ValueError: invalid literal")
    assert map_jobs(int, [("1",), ("2",)], address=ray_head.address) == map_jobs(int, [("1",), ("2",)]) == [1, 2]
    with pytest.raises(PoolError, match="1 of 2 jobs failed; the first: ValueError"):
        map_jobs(int, [("1",), ("x",)])


@pytest.mark.parametrize("args, message", [
    (["--seeds", "5-1"], "the range 5-1 runs backwards"),
    (["--grid", "lapz=1,2"], "tree 'square' has no parameter 'lapz'"),
    (["--set", "side=wide"], "side"),
    (["--grid", "building=nowhere.yaml"], "building not found"),
    (["--grid", "seed=1,2"], "seeds are given with --seeds"),
    (["--workers", "0"], "invalid number of workers"),
])
def test_bad_input_is_refused_before_anything_is_launched(args, message, tmp_path, capsys):
    try:
        code = main(["sweep", str(SQUARE), "--out", str(tmp_path / "out"), *args])
    except SystemExit as exc:  # argparse's own: usage, exit 2
        code = exc.code
    assert code == 2 and message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_an_other_sweeps_folder_is_refused_and_a_silent_cluster_is_named(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "sweep.json").write_text(json.dumps({"format": 1, "sweep": {"mission": "patrol", "seeds": [1]}}))
    assert main(["sweep", str(SQUARE), "--out", str(out), "--resume"]) == 2
    assert "holds another sweep (it differs in mission, seeds)" in capsys.readouterr().err
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "todo.txt").write_text("x")
    assert main(["sweep", str(SQUARE), "--out", str(tmp_path / "notes")]) == 2
    assert "is not empty and holds no sweep" in capsys.readouterr().err
    nobody = f"127.0.0.2:{free_port('127.0.0.2')}"
    assert main(["sweep", str(SQUARE), "--out", str(tmp_path / "new"), "--address", nobody]) == 2
    assert f"no Ray cluster answers at {nobody}" in capsys.readouterr().err
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize("parameters", [0, 2, 5])
def test_the_reports_plot_is_a_grid_of_a_picture_not_a_strip(tmp_path, parameters):
    import itertools

    import cv2

    from app.sweep.report import METRICS, groups, plot

    grid = {"laps": [1, 2, 3], "side": [1.0, 1.5], "speed": [0.3, 0.5], "start": ["l1_lab"], "rate": [10, 20]}
    names = list(grid)[:parameters]
    rows = [{"params": dict(zip(names, values)), "status": "done",
             "summary": {"outcome": "succeeded", "mission_seconds": 10.0 + seed, "distance_m": 3.0 * seed,
                         "replans": seed % 2, "questions": [], "ticks": 100 + seed}}
            for values in itertools.product(*(grid[n] for n in names)) for seed in range(2)]
    plot(groups(rows), str(tmp_path / "report.png"))
    height, width, _ = cv2.imread(str(tmp_path / "report.png")).shape
    assert 0.75 <= width / height <= 2.0, (width, height)
    svg = tmp_path / "report.svg"
    plot(groups(rows), str(svg))
    text = svg.read_text()
    assert all(text.count(label) == max(1, parameters) for label in ("driven m", "replans"))  # a panel each
    assert text.count("succeeded (share)") == max(1, parameters) and len(METRICS) == 6
