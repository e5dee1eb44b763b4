"""Another commit's tree, to run a benchmark's own code there in the same session (`with AtCommit(rev) as
there: there.rtf(...)`): exported with `git archive` to a temporary folder, with `shared/data` beside it
as a worktree has it (data:// paths and the trees that built paths to ../shared resolve there too).
Each run is a fresh process of that tree's Python modules alone (PYTHONPATH is the export)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

from bench_data import data_file

ROOT = Path(__file__).resolve().parents[1]
RUN_RTF = ("import json, sys; sys.path.insert(0, 'bench'); import sim_speed; "
           "print(json.dumps(sim_speed.rtf(sys.argv[1], int(sys.argv[2]), float(sys.argv[3]))))")


class AtCommit:
    """Commit `rev` of this checkout's repository, exported while the `with` lasts."""

    def __init__(self, rev: str):
        self.rev = rev
        found = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}"],
                               capture_output=True, text=True)
        if found.returncode != 0:
            print(f"{Path(sys.argv[0]).name}: no commit {rev!r} in {ROOT}'s repository", file=sys.stderr)
            raise SystemExit(2)
        self.commit = found.stdout.strip()
        self._folder: tempfile.TemporaryDirectory | None = None
        self.tree = Path()

    def __enter__(self) -> AtCommit:
        self._folder = tempfile.TemporaryDirectory(prefix=f"at_{self.commit[:9]}_")
        top = Path(self._folder.name)
        self.tree = top / "tree"
        self.tree.mkdir()
        archive = subprocess.Popen(["git", "-C", str(ROOT), "archive", "--format=tar", self.commit],
                                   stdout=subprocess.PIPE)
        with tarfile.open(fileobj=archive.stdout, mode="r|") as tar:
            tar.extractall(self.tree, filter="data")
        if archive.wait() != 0:
            raise RuntimeError(f"git archive {self.commit} failed")
        (top / "shared").mkdir()
        (top / "shared" / "data").symlink_to(data_file("data://utexas_gdc").parent)
        return self

    def __exit__(self, *exc: object) -> None:
        assert self._folder is not None
        self._folder.cleanup()

    def rtf(self, source: str, robots: int, seconds: float) -> dict:
        """That tree's bench/sim_speed.py `rtf(source, robots, seconds)`, in a fresh process there."""
        env = {**os.environ, "PYTHONPATH": str(self.tree)}
        done = subprocess.run([sys.executable, "-c", RUN_RTF, source, str(robots), str(seconds)], cwd=self.tree,
                              env=env, capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"sim_speed.rtf at {self.rev} failed:\n{done.stderr[-2000:]}")
        return json.loads(done.stdout.strip().splitlines()[-1])
