"""Write hal/descriptions/segbot_v2.urdf, the BWIBot (segbot v2) description the default robot's
mounts come from: utexas-bwi/segbot's segbot_description/robots/segbot_v2.urdf.xacro expanded by
the `xacro` package (PyPI, `pip install xacro`: a tool for this script only, not a dependency of
bwibots), without ROS: `$(find segbot_description)` resolves to the package's folder as found in a
segbot checkout, or in a bare clone of it (`git archive` of the commit asked for).

    python scripts/segbot_urdf.py --segbot DIR [--commit REV] [--check]

`use_full_gazebo_model` is false (the real robot: that argument only changes <gazebo> elements).
--check compares instead of writing (exit 1 if the expansion and the shipped file differ).
"""

from __future__ import annotations

import argparse
import io
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "hal" / "descriptions" / "segbot_v2.urdf"
PACKAGE = "segbot_description"
ROBOT = f"{PACKAGE}/robots/segbot_v2.urdf.xacro"


def checkout(segbot: Path, commit: str, into: Path) -> tuple[Path, str]:
    """The segbot repository's files at `commit` under `into` (a work tree is read as it is), and
    the commit they are."""
    git = ["git", "--git-dir", str(segbot / ".git" if (segbot / ".git").exists() else segbot)]
    sha = subprocess.run([*git, "rev-parse", commit], check=True, capture_output=True, text=True).stdout.strip()
    if (segbot / ROBOT).exists():
        return segbot, sha
    archive = subprocess.run([*git, "archive", sha, PACKAGE], check=True, capture_output=True).stdout
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")
    return into, sha


def expand(root: Path) -> str:
    import xacro
    import xacro.substitution_args as substitution

    # ROS 2's xacro finds a package through ament; ours are folders of the checkout.
    substitution._eval_find = lambda package: str(root / package)
    doc = xacro.process_file(str(root / ROBOT), mappings={"use_full_gazebo_model": "false"})
    return doc.toprettyxml(indent="  ").replace(f"{root}/", "")  # xacro names its source: not our temporary folder


def header(sha: str) -> str:
    return (f"<!-- Expanded from https://github.com/utexas-bwi/segbot {ROBOT} at commit {sha}\n"
            f"     by scripts/segbot_urdf.py (xacro, use_full_gazebo_model:=false). Every link and joint is as\n"
            f"     xacro wrote it. Copyright (c) 2014, The University of Texas at Austin; BSD licence: see\n"
            f"     LICENSE.segbot beside this file. -->\n")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--segbot", type=Path, required=True, help="a clone of utexas-bwi/segbot (bare or not)")
    parser.add_argument("--commit", default="HEAD")
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root, sha = checkout(args.segbot, args.commit, Path(tmp))
        text = expand(root)
    first, rest = text.split("\n", 1)  # the XML declaration must stay first
    text = f"{first}\n{header(sha)}{rest}"
    if args.check:
        same = OUT.exists() and OUT.read_text() == text
        print(f"{OUT}: {'as expanded' if same else 'differs from the expansion'}")
        return 0 if same else 1
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(text)
    print(f"wrote {OUT} ({len(text)} characters) from segbot {sha[:12]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
