"""scripts/install-debian.sh as CI meets it: it says which packages it could not install and exits 1
(so the test command stops there instead of going green with whole subsystems skipped), and a package
the archive lacks does not keep the others out. Debian's own dpkg and apt-get are stood in for by
small scripts on PATH that keep what is "installed" in a file: the tests never install anything."""

import os
import subprocess
from pathlib import Path

from tests.conftest import REPO

SCRIPT = REPO / "scripts" / "install-debian.sh"


def shims(folder: Path, installed: set[str], archive_lacks: set[str] = frozenset(), apt: bool = True) -> dict:
    state = folder / "installed"
    state.write_text("".join(f"{p}\n" for p in installed))
    bin_ = folder / "bin"
    bin_.mkdir()
    (bin_ / "dpkg").write_text(f'#!/bin/sh\ngrep -qx "$2" {state}\n')
    if apt:
        (bin_ / "apt-get").write_text(
            "#!/bin/sh\n[ \"$1\" = update ] && exit 0\nshift 3\n"  # install -y -qq PKG...
            f"for p in \"$@\"; do case \" {' '.join(sorted(archive_lacks))} \" in *\" $p \"*) "
            "echo \"E: Unable to locate package $p\"; exit 100;; esac; done\n"
            f"for p in \"$@\"; do echo \"$p\" >> {state}; done\n")
    for tool in bin_.iterdir():
        tool.chmod(0o755)
    for tool in ("bash", "grep", "sort", "head", "tail", "mktemp", "rm", "id", "cat"):
        if (found := subprocess.run(["sh", "-c", f"command -v {tool}"], capture_output=True, text=True).stdout.strip()):
            (bin_ / tool).symlink_to(found)
    return {**os.environ, "PATH": str(bin_), "BWI_NO_BTCPP": "1"}  # the build of BT.CPP: tests/test_btcpp.py


def packages() -> list[str]:
    text = SCRIPT.read_text()
    listed = text[text.index("packages=(") + len("packages=("):text.index(")", text.index("packages=("))]
    return listed.split()


def run(env: dict) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", str(SCRIPT)], env=env, capture_output=True, text=True, timeout=60)


def test_nothing_to_do_when_everything_is_there(tmp_path):
    done = run(shims(tmp_path, set(packages())))
    assert done.returncode == 0 and done.stderr == ""


def test_a_package_the_archive_lacks_is_named_and_the_others_are_still_installed(tmp_path):
    env = shims(tmp_path, {"sox"}, archive_lacks={"chromium"})
    done = run(env)
    assert done.returncode == 1
    assert "could not install: chromium" in done.stderr and "E: Unable to locate package chromium" in done.stderr
    installed = set((tmp_path / "installed").read_text().split())
    assert installed == set(packages()) - {"chromium"}


def test_without_apt_it_names_what_is_missing_and_fails(tmp_path):
    done = run(shims(tmp_path, set(packages()) - {"mosquitto", "festival"}, apt=False))
    assert done.returncode == 1 and "no apt-get here" in done.stderr
    assert "festival" in done.stderr and "mosquitto" in done.stderr and "sox" not in done.stderr
