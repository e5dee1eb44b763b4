"""bwibots as a user outside this checkout has it: the built wheel installs into a fresh venv, the
example missions run by name from any folder, and `bwi new` makes a package whose own skill,
mission and trace test work once it is installed.

The venv sees the packages of the Python running the tests, so the heavy dependencies (pybullet,
clingo, ...) are not downloaded again: a .pth file in it names the folders that interpreter imports
them from. (`--system-site-packages` would not do: run from a user's venv, it sees the base
interpreter's packages, not the venv's.) bwibots itself and the new package are installed into the
venv from the wheel and the scaffold, and the test checks that the venv's copy, not the checkout, is
what runs.
"""

import os
import subprocess
import sys
import venv
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def sh(*args, cwd: Path, env: dict | None = None) -> subprocess.CompletedProcess:
    result = subprocess.run([str(a) for a in args], cwd=cwd, capture_output=True, text=True, env=env, timeout=600)
    assert result.returncode == 0, f"{args}\n{result.stdout}\n{result.stderr}"
    assert "Traceback" not in result.stderr
    return result


def package_folders() -> list[str]:
    """Where the Python running the tests imports its packages from: its sys.path, less the standard
    library (what it has with no site at all), this checkout and $PYTHONPATH. Folders that .pth files
    of its site-packages added are in it (a .pth line naming a folder does not read the .pth files
    there), while editable installs' import hooks are not: bwibots must come from the venv's wheel."""
    bare = subprocess.run([sys.executable, "-I", "-S", "-c", "import sys; print('\\n'.join(sys.path))"],
                          capture_output=True, text=True, check=True).stdout.splitlines()
    left_out = {*bare, *os.environ.get("PYTHONPATH", "").split(os.pathsep)}
    return [p for p in dict.fromkeys(sys.path) if p and p not in left_out and Path(p).is_dir()
            and not Path(p).resolve().is_relative_to(REPO)]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """A fresh venv with the wheel of this checkout installed, and a folder outside the checkout."""
    root = tmp_path_factory.mktemp("install")
    dist = root / "dist"
    sh(sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", dist, REPO, cwd=root)
    (wheel,) = dist.glob("bwibots-*.whl")
    env_dir = root / "venv"
    # No pip of its own (ensurepip took 7 s, and put an old setuptools there): pip and setuptools come
    # from the running interpreter's folders, as the heavy dependencies do, and pip installs into the venv.
    venv.create(env_dir, with_pip=False)
    python = env_dir / "bin" / "python"
    purelib = sh(python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))", cwd=root).stdout.strip()
    (Path(purelib) / "_running_interpreter.pth").write_text("\n".join(package_folders()) + "\n")
    sh(python, "-m", "pip", "install", "-q", "--no-deps", "--force-reinstall", wheel, cwd=root)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["PATH"] = f"{env_dir / 'bin'}{os.pathsep}{env['PATH']}"
    work = root / "work"
    work.mkdir()
    return python, env, work


def test_the_wheel_runs_the_example_mission_by_name_from_anywhere(installed):
    python, env, work = installed
    where = sh(python, "-c", "import app, missions; print(app.__file__); print(missions.__file__)", cwd=work, env=env)
    assert str(REPO) not in where.stdout and "venv" in where.stdout  # the installed copy, not the checkout
    run = sh(python.parent / "bwi", "run", "delivery", "--quiet", "--summary", "json", cwd=work, env=env)
    assert '"outcome": "succeeded"' in run.stdout
    examples = sh(python.parent / "bwi", "examples", cwd=work, env=env).stdout
    assert "delivery" in examples and "shopping" in examples and "square" in examples
    data = sh(python.parent / "bwi", "data", "list", "ispy", cwd=work, env=env).stdout  # its manifest ships too
    assert "219 files" in data and "thomason-jesse/perception_classifiers, commit 15321f73b571" in data
    assert list(work.iterdir()) == []  # nothing written where it ran


def test_bwi_new_makes_a_package_that_installs_tests_and_runs(installed):
    python, env, work = installed
    bwi = python.parent / "bwi"
    sh(bwi, "new", "mylab", cwd=work, env=env)
    sh(python, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation", "-e", work / "mylab", cwd=work,
       env=env)
    lab = work / "mylab"
    assert "greet: Say hello to someone" in sh(bwi, "skills", cwd=lab, env=env).stdout
    tests = sh(python, "-m", "pytest", "-q", "-p", "no:cacheprovider", cwd=lab, env=env)
    assert "1 passed" in tests.stdout
    run = sh(bwi, "run", "missions/hello.yaml", cwd=lab, env=env)
    assert "mission hello succeeded" in run.stdout and 'said: "Hello, lab!"' in run.stdout
