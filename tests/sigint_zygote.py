"""A zygote for the Ctrl-C test (tests/test_ctrl_c.py): one process that imports bwibots once, then
for each trial forks a child that runs the real CLI (`app.cli.main`) and is sent SIGINT at the
trial's moment, so that 60 interrupted runs cost 60 forks rather than 60 interpreter starts.

The moment is the child's own: at the start of tick `tick` (-1: before the CLI starts), it arms a
timer of `cpu` seconds of its CPU time (ITIMER_PROF), whose handler sends the process SIGINT, as a
terminal's Ctrl-C would; the Python frame the signal found is noted, to show where the trials
landed. Nothing in the zygote starts a thread or keeps a pybullet world or a clingo Control when it
forks (it checks that it has one thread each time).

The trials run in two rounds. First every trial whose moment may come before or during delivery's
first plan (a tick of -1 or 0) and every trial of the other missions, forked from a zygote that has
planned nothing. Then the zygote makes delivery's first plan once (a throwaway runner's first tick, its
world closed before the next fork), and the delivery trials armed at tick 1 or later are forked from
it: their moment comes after that plan, so each finds it answered (world/answers.py), as a robot
running the mission a second time in one process does, instead of spending most of its CPU on a plan
no signal of theirs can land in. What they ask the planner later (the rest of the plan checked after
each action) they ask and clingo solves as ever. Results are printed in the trials' order.

Usage: python tests/sigint_zygote.py TRIALS.json -> one JSON line per trial on standard output:
{"index", "exit", "landed": [file:function of the frames, innermost first], "cpu", "wall": the
child's seconds}.
"""

from __future__ import annotations

import gc
import json
import os
import signal
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _warm() -> None:
    """Import what a run imports (lazily, in the CLI), make the default building's floor maps once (the
    children share them, as a fleet's robots do: hal/nav/shared.py) and have numba load the kernels a
    robot drives with (hal/sim/warm.py), so that a trial spends its time on its own run, not on
    what every run repeats before its first tick."""
    import numba
    import numpy as np
    import plingo.plingo_app  # noqa: F401  (dialog/prior.py's P-log, shopping's first tick)
    import rich.console  # noqa: F401  (the progress line)

    import app.cli.commands
    import app.cli.interrupt  # noqa: F401
    import app.run.examples  # noqa: F401
    import app.run.progress  # noqa: F401
    import app.run.runner  # noqa: F401
    import hal.sim.robot  # noqa: F401
    import missions  # noqa: F401
    import skills.shopping  # noqa: F401
    from app.run.robots import start_pose
    from hal.nav.floor_maps import FloorMaps
    from hal.sim.warm import warm_up
    from hal.sim.world import SimConfig
    from skills.base import load_plugins
    from world.loader import load_building

    app.cli.commands.parser()
    load_plugins()  # the installed packages' skills, found by their entry points
    numba.njit(lambda x: x + 1)(1)  # numba's compiler, once
    building = load_building("default")
    config = SimConfig()
    maps = FloorMaps(building, config.navigation, np.random.default_rng(0), config.lidar_range)
    _kept.extend(maps.get(floor) for floor in building.floors)
    # A throwaway robot in a world of its own, closed before the first fork: its pybullet client goes
    # with it, and what numba loaded stays.
    warm_up(building, start_pose(building))


_kept: list = []


def _plan_ahead() -> None:
    """Delivery's first plan, answered once here (world/answers.py keeps it for the children): the run of
    a throwaway runner to the end of its first tick, its world closed before the next fork."""
    from app.run.mission import load_mission
    from app.run.runner import Runner

    runner = Runner(load_mission(ROOT / "missions" / "delivery.yaml"), keep_trace=False, trace=False)
    try:
        runner.tick()
    finally:
        runner.backend.close()


def _after_the_first_plan(trial: dict) -> bool:
    return trial["mission"] == "delivery" and trial["tick"] >= 1


def _threads() -> int:
    return len(os.listdir("/proc/self/task"))


def _child(trial: dict) -> None:
    from app.cli import main
    from app.run.runner import Runner

    log = os.open(trial["log"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    os.dup2(log, 1)
    os.dup2(log, 2)
    landed: list[str] = []

    def fire(signum: int, frame) -> None:
        while frame is not None:
            landed.append(f"{os.path.relpath(frame.f_code.co_filename, ROOT)}:{frame.f_code.co_name}")
            frame = frame.f_back
        os.kill(os.getpid(), signal.SIGINT)

    def arm() -> None:
        signal.signal(signal.SIGPROF, fire)
        signal.setitimer(signal.ITIMER_PROF, max(trial["cpu"], 1e-4))

    if trial["tick"] < 0:
        arm()
    else:
        real = Runner.tick

        def tick(self):
            if self.ticks == trial["tick"]:
                arm()
            return real(self)

        Runner.tick = tick
    try:
        code = main(trial["argv"])
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    except BaseException:  # noqa: BLE001 - reported as it is: the test fails on it
        import traceback

        traceback.print_exc()
        code = 99
    signal.setitimer(signal.ITIMER_PROF, 0)
    Path(trial["log"] + ".landed").write_text(json.dumps(landed))
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def _fork(trial: dict) -> dict:
    """One trial in a child of this process: what it exited with, where the signal landed, its CPU and wall time."""
    if _threads() != 1:
        raise SystemExit(f"the zygote has {_threads()} threads: forking it would not be safe")
    pid = os.fork()
    if pid == 0:
        _child(trial)
    started = time.perf_counter()
    _, status, usage = os.wait4(pid, 0)
    wall = time.perf_counter() - started
    landed_file = Path(trial["log"] + ".landed")
    landed = json.loads(landed_file.read_text()) if landed_file.exists() else []
    return {"index": trial["index"], "exit": os.waitstatus_to_exitcode(status), "landed": landed,
            "cpu": round(usage.ru_utime + usage.ru_stime, 3), "wall": round(wall, 3)}


def main() -> None:
    trials = json.loads(Path(sys.argv[1]).read_text())
    _warm()
    gc.freeze()  # what the zygote holds is never collected in a child: its collections leave those pages unshared
    results = [_fork(trial) for trial in trials if not _after_the_first_plan(trial)]
    _plan_ahead()
    gc.freeze()
    results += [_fork(trial) for trial in trials if _after_the_first_plan(trial)]
    for result in sorted(results, key=lambda r: r["index"]):
        print(json.dumps(result), flush=True)


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    main()
