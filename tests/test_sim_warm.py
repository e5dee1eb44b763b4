"""Warming the simulation: after `warm_up`, no compiled part is left to compile mid-run."""

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

# In a process of its own: this one has long compiled everything. After the warm-up, a robot of
# another world drives across the lab for 20 s; numba must not compile (or load) anything meanwhile.
PROBE = """
import math
from pathlib import Path
from numba.core import event
from hal.interfaces import Pose2D
from hal.sim import SimBackend
from hal.sim.warm import warm_up
from world.loader import load_building

lab = load_building(Path("tests/contract/lab.yaml"))
with event.install_recorder("numba:compiler_lock") as warming:
    warm_up(lab, Pose2D(9.0, 5.5, math.pi, "1"))
backend = SimBackend(lab, [("r", Pose2D(9.0, 5.5, math.pi, "1"))], 7, lambda event: None)
request = backend.robots[0].navigator.go_to(Pose2D(2.0, 3.0, 0.0, "1"))
with event.install_recorder("numba:compiler_lock") as running:
    for _ in range(200):
        backend.step(0.1)
print(len(warming.buffer), len(running.buffer), request.status)
"""


def test_warm_up_compiles_every_kernel_a_robot_uses():
    out = subprocess.run([sys.executable, "-c", PROBE], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    warming, running, status = out.stdout.split()
    assert int(warming) > 0 and int(running) == 0
    assert status == "done"  # it drove: it used the kernels it found compiled
