"""Ctrl-C, always: SIGINT at 60 seeded moments across missions that plan (clingo), drive (numba
kernels) and solve a CORPP policy in a fresh data folder, each a real `bwi run` that must exit 130
with the robot stopped and its trace complete; and the pieces: the handler, a cancelled solve."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import threading
import time
from collections import Counter
from pathlib import Path

import pytest

from app.cli.interrupt import ctrl_c_requesting
from world.search import Budget, Search
from world.stop import Stopped, StopRequest

ROOT = Path(__file__).resolve().parents[1]
TRIALS = 60  # 200, then 120, until the suite ran past its 12 minutes: each kind still lands >= 8 times
SEED = 37


def schedule(seed: int = SEED) -> list[dict]:
    """(mission, tick, cpu): the child arms a timer of `cpu` seconds of its CPU time at the start of
    that tick (-1: as the CLI starts). Shares and ranges keep the whole under a minute of CPU while
    the moments fall where the work is: delivery's first 50 ticks (its plan, monitoring after each
    action, driving: A*, the DWA's `_rollouts`/`_scores`, the lidar), shopping's first tick (the CORPP
    policy solved in a fresh data folder) and mail collection's first (a long clingo optimisation)."""
    rng = random.Random(seed)
    kinds = ["setup"] * 3 + ["delivery"] * 29 + ["shopping"] * 15 + ["mail_collection"] * 13
    rng.shuffle(kinds)
    out = []
    for kind in kinds:
        if kind == "setup":
            out.append(("delivery", -1, rng.uniform(0.0, 0.25)))
        elif kind == "delivery":
            out.append(("delivery", rng.randrange(0, 51), rng.uniform(0.0, 0.02)))
        elif kind == "shopping":
            out.append(("shopping", 0, rng.uniform(0.0, 0.5)))
        else:
            out.append(("mail_collection", 0, rng.uniform(0.0, 0.8)))
    return [{"mission": m, "tick": t, "cpu": round(c, 4)} for m, t, c in out]


def run_zygote(trials: list[dict], folder: Path) -> list[dict]:
    """Each trial forked from one process that imported bwibots once (tests/sigint_zygote.py)."""
    for i, trial in enumerate(trials):
        here = folder / f"t{i:03d}"
        here.mkdir()
        trial.update(index=i, log=str(here / "log"), trace=str(here / "trace.jsonl"),
                     argv=["run", trial["mission"], "--quiet", "--data", str(here / "data"),
                           "--trace", str(here / "trace.jsonl")])
    (folder / "trials.json").write_text(json.dumps(trials))
    # One thread in the zygote, so that forking it is safe: no BLAS or OpenCV thread pools.
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
           "MKL_NUM_THREADS": "1", "OPENCV_FOR_THREADS_NUM": "1"}
    done = subprocess.run([sys.executable, str(ROOT / "tests" / "sigint_zygote.py"), str(folder / "trials.json")],
                          env=env, capture_output=True, text=True, timeout=1800)
    assert done.returncode == 0, done.stderr[-3000:]
    return [json.loads(line) for line in done.stdout.splitlines()]


def problems(trial: dict, result: dict) -> list[str]:
    """What is wrong with one interrupted run ([] when it exited 130, stopped, with its trace whole)."""
    log = Path(trial["log"]).read_text()
    found = []
    if result["exit"] != 130:
        found.append(f"exit {result['exit']}")
    if "Traceback" in log or "Exception ignored" in log:
        found.append("a traceback: " + log[-800:])
    trace = Path(trial["trace"])
    if not trace.exists():  # Ctrl-C before the run began (the parser): nothing had moved, nothing to trace
        if "bwi: interrupted" not in log or any("runner.py" in f for f in result["landed"]):
            found.append("no trace")
        return found
    if "interrupted; the robot was stopped" not in log:
        found.append(f"said {log[-300:]!r}")
    text = trace.read_text()
    if not text.endswith("\n"):
        return [*found, "the trace's last line is cut short"]
    try:
        records = [json.loads(line) for line in text.splitlines()]
    except json.JSONDecodeError as error:
        return [*found, f"a trace line is not JSON: {error}"]
    if [r["tick"] for r in records] != list(range(len(records))):
        found.append("ticks missing or repeated")
    lifecycle = [e for r in records for e in r.get("events", ()) if e.get("kind") == "lifecycle"]
    last = records[-1].get("events", [])
    if not lifecycle or lifecycle[-1].get("to") != "aborted" or lifecycle[-1].get("reason") != "interrupted" \
            or lifecycle[-1] not in last:
        found.append(f"the last record does not abort 'interrupted': {lifecycle[-1:]}")
    velocities = [e for r in records for e in r.get("events", ()) if e.get("command") == "velocity"]
    if velocities and (velocities[-1]["linear"], velocities[-1]["angular"]) != (0.0, 0.0):
        found.append(f"last velocity command {velocities[-1]}")
    paths = [r["paths"]["bwibot"] for r in records if "bwibot" in r.get("paths", {})]
    if paths and paths[-1]:
        found.append("navigation still has a way to go")
    return found


def where(landed: list[str]) -> str:
    """Which long work the signal found the child in (by the frames it interrupted)."""
    frames = " ".join(landed)
    for kind, marks in (("clingo", ("world/search.py", "world/planner.py", "clingo/")),
                        ("corpp", ("dialog/pomdp.py",)),
                        ("numba caller", ("hal/nav/", "hal/sim/scans.py", "hal/sim/world.py:cast"))):
        if any(mark in frames for mark in marks):
            return kind
    return "elsewhere"


def test_ctrl_c_at_60_seeded_moments_always_exits_130_with_the_robot_stopped_and_the_trace_complete(tmp_path):
    trials = schedule()
    assert len(trials) == TRIALS and trials == schedule()  # the same moments every time
    started = time.perf_counter()
    results = run_zygote(trials, tmp_path)
    seconds = time.perf_counter() - started
    assert [r["index"] for r in results] == list(range(TRIALS))
    bad = {i: p for i, (t, r) in enumerate(zip(trials, results)) if (p := problems(t, r))}
    landed = Counter(where(r["landed"]) for r in results)
    print(f"\n{TRIALS} interrupted runs in {seconds:.0f} s ({sum(r['cpu'] for r in results):.0f} s of their CPU); "
          f"landed: {dict(landed)}")
    assert not bad, {i: (trials[i]["mission"], trials[i]["tick"], trials[i]["cpu"], p) for i, p in bad.items()}
    # The moments reached the work that could not pass a KeyboardInterrupt on.
    assert landed["clingo"] >= 8 and landed["corpp"] >= 8 and landed["numba caller"] >= 8, landed  # 15, 14, 25 here


def test_the_first_ctrl_c_requests_the_stop_and_a_second_interrupts():
    stop = StopRequest()
    before = signal.getsignal(signal.SIGINT)
    with ctrl_c_requesting(stop):
        signal.raise_signal(signal.SIGINT)
        assert stop.requested and stop.why == "interrupted"  # nothing was raised
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGINT)
    assert signal.getsignal(signal.SIGINT) is before


def test_long_work_gives_up_when_asked():
    stop = StopRequest()
    stop.check()
    stop.request()
    with pytest.raises(Stopped, match="interrupted"):
        stop.check()


PIGEONS = ["pigeon(1..13)", "hole(1..12)", "1 { in(P,H) : hole(H) } 1 :- pigeon(P)",
           ":- in(P,H), in(Q,H), P < Q"]  # no solution, and clasp takes minutes to be sure of it


def test_ctrl_c_cancels_a_clingo_solve_under_way_through_its_handle():
    stop = StopRequest()
    search = Search(PIGEONS, Budget.deterministic(10**9))
    search.budget.stop = stop
    ctrl_c = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))  # a Ctrl-C from outside, mid-solve
    with ctrl_c_requesting(stop):
        ctrl_c.start()
        started = time.perf_counter()
        found = search.models(0, "ignore", 1)
        seconds = time.perf_counter() - started
        ctrl_c.join()
    assert stop.requested and found == [] and search.budget.stopped and not search.budget.left()
    assert 0 < search.budget.used < 10**9  # it was solving, and stopped long before its budget
    assert seconds < 30
    assert search.models(0, "ignore", 1) == []  # once stopped, nothing more is solved


def test_a_planner_call_after_the_stop_reports_it_was_stopped():
    from app.run.mission import load_mission
    from app.run.runner import Runner

    stop = StopRequest()
    runner = Runner(load_mission(ROOT / "missions" / "delivery.yaml"), stop=stop)
    try:
        events = []
        runner.context.planner.emit = events.append
        stop.request()
        plan = runner.context.planner.plan("served(alice,coffee)")
        assert not plan.found and plan.reason == "the planner was stopped (interrupted)"
        assert events[-1]["stopped"] is True
        runner.tick()  # the tick it came in ends the run: robot stopped, aborted
        assert runner.lifecycle.state == "aborted" and runner.lifecycle.reason == "interrupted"
    finally:
        runner.backend.close()


def test_ctrl_c_in_bwi_chat_exits_130_without_a_traceback(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    chat = subprocess.Popen([sys.executable, "-m", "app", "chat", "--lexicon", str(tmp_path)],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        said = ""
        while not said.endswith("you: "):  # waiting for the person's line: where Ctrl-C comes
            letter = chat.stdout.read(1)
            assert letter, chat.stderr.read()
            said += letter
        chat.send_signal(signal.SIGINT)
        _, err = chat.communicate(timeout=60)
    finally:
        chat.kill()
    assert chat.returncode == 130 and "Traceback" not in err and "interrupted" in err, err
