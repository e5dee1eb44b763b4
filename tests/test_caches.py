"""Caches live in the user's cache folder, not beside the installed sources: numba's compiled
kernels go to ~/.cache/bwibots/numba (platformdirs), or where the user's NUMBA_CACHE_DIR says."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[1]
COMPILE = """
import numpy as np
from hal.nav.planner import nearest
import numba
nearest(np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]]), 1.0, 0.5)  # compiles the kernel, and caches it
print(numba.config.CACHE_DIR)
"""


def kernels(folder: Path) -> dict[str, float]:
    """numba's cache files under `folder` ('planner._nearest-...nbi'), with their times."""
    return {str(p.relative_to(folder)): p.stat().st_mtime_ns for p in folder.rglob("*.nb[ic]")} \
        if folder.exists() else {}


def compile_in(tmp_path: Path, **env: str) -> str:
    environment = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    environment.update(XDG_CACHE_HOME=str(tmp_path / "cache"), HOME=str(tmp_path / "home"), **env)
    done = subprocess.run([sys.executable, "-c", COMPILE], cwd=ROOT, env=environment, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_numba_caches_its_kernels_in_the_users_cache_folder_not_the_package(tmp_path):
    sources = ROOT / "hal" / "nav" / "__pycache__"
    before = kernels(sources)
    assert compile_in(tmp_path) == str(tmp_path / "cache" / "bwibots" / "numba")
    cached = kernels(tmp_path / "cache" / "bwibots" / "numba")
    assert any("planner._nearest" in name and name.endswith(".nbi") for name in cached), cached
    assert kernels(sources) == before  # nothing written beside the sources
    assert not (tmp_path / "home").exists()


def test_a_numba_cache_dir_the_user_set_is_kept(tmp_path):
    mine = tmp_path / "mine"
    assert compile_in(tmp_path, NUMBA_CACHE_DIR=str(mine)) == str(mine)
    assert any("planner._nearest" in name for name in kernels(mine))
    assert not (tmp_path / "cache").exists()
