"""The reference data sets: found in ../shared/data, $BWI_DATA or the user's data folder in that order;
named portably as data://NAME/...; missing, a mission says how to get them (exit 2) while `bwi
validate` passes; `bwi data get` downloads the repository's archive (here from a real HTTP server on
127.0.0.1 serving a tar.gz laid out as GitHub's), checks every file and installs all or nothing."""

from __future__ import annotations

import functools
import hashlib
import io
import os
import socket
import subprocess
import sys
import tarfile
import threading
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer

import pytest

import world.datasets as datasets
from app.cli import main
from tests.conftest import REPO, data_set
from world.datasets import DATASETS, DataSetMissing, find, locate, manifest

ISPY = DATASETS["ispy"]


@pytest.fixture
def nowhere(tmp_path, monkeypatch):
    """No data set anywhere: no ../shared/data, an empty $BWI_DATA and an empty user data folder."""
    monkeypatch.setattr(datasets, "SHARED", tmp_path / "shared")
    monkeypatch.setenv("BWI_DATA", str(tmp_path / "env"))
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))  # where platformdirs puts the user's data folder
    return tmp_path


def test_a_data_set_is_found_beside_the_checkout_then_in_bwi_data_then_in_the_users_data_folder(nowhere):
    places = [nowhere / "shared" / "ispy", nowhere / "env" / "ispy", nowhere / "xdg" / "bwibots" / "ispy"]
    assert datasets.places("ispy") == places
    with pytest.raises(DataSetMissing, match=r"data set ispy not found \(looked in .*shared/ispy, .*env/ispy, "
                                             r".*xdg/bwibots/ispy\): get it with `bwi data get ispy`"):
        locate("ispy")
    for place in reversed(places):
        place.mkdir(parents=True)
        assert find("ispy") == place
    assert datasets.data_path("data://ispy/data/etc") == places[0] / "data" / "etc"
    assert find("utexas_gdc") is None


def test_a_mission_whose_data_set_is_absent_says_how_to_get_it_and_validate_still_passes(nowhere, capsys):
    assert main(["run", "ispy", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "ispy.yaml:11:9: world.ispy: data set ispy not found" in err and "bwi data get ispy" in err
    assert "Traceback" not in err
    gdc = "data://utexas_gdc/maps/real/3/3.yaml"
    assert main(["run", "delivery", "--building", gdc, "--quiet"]) == 2
    assert f"command line: building {gdc}: data set utexas_gdc not found" in capsys.readouterr().err
    assert main(["world", "info", "data://utexas_gdcc/maps/real/3/3.yaml"]) == 2
    assert "no data set 'utexas_gdcc' (did you mean 'utexas_gdc'?)" in capsys.readouterr().err
    assert main(["validate", str(REPO / "trees"), str(REPO / "missions")]) == 0
    out, err = capsys.readouterr()
    assert "file(s) OK" in out and "note: " in err and "data set ispy not found" in err


def test_bwi_data_says_where_each_data_set_comes_from_and_clear_keeps_them(nowhere, capsys):
    (nowhere / "env" / "ispy").mkdir(parents=True)
    (nowhere / "env" / "values").mkdir()
    (nowhere / "env" / "values" / "v.json").write_text("{}")
    assert main(["data"]) == 0
    out = capsys.readouterr().out
    assert f"https://github.com/{ISPY.repository}, commit {ISPY.commit} (BSD licence)" in out
    assert "utexas_gdc" in out and "not found" in out and "bwi data get utexas_gdc" in out
    assert f"found in {nowhere / 'env' / 'ispy'}, but 219 of its 219 files are missing" in out
    assert "values: 1 file(s)" in out
    assert main(["data", "--clear"]) == 0
    assert (nowhere / "env" / "ispy").is_dir() and not (nowhere / "env" / "values").exists()
    assert main(["data", "get", "ispyy"]) == 2
    assert "no data set 'ispyy' (did you mean 'ispy'?)" in capsys.readouterr().err


def _archive(tamper: str | None = None, cut: bool = False) -> bytes:
    """The I Spy repository's archive as GitHub serves it (one folder, <repo>-<commit>/), made from the
    data set's copy, with a file the data set leaves out; `tamper`: a file with one byte changed."""
    folder, buffer = data_set("ispy"), io.BytesIO()
    top = f"{ISPY.repository.split('/')[1]}-{ISPY.commit}"
    with tarfile.open(fileobj=buffer, mode="w:gz") as tar:
        for path, entry in manifest()["ispy"].items():
            data = (folder / path).read_bytes()
            if path == tamper:
                data = bytes([data[0] ^ 1]) + data[1:]
            info = tarfile.TarInfo(f"{top}/{entry['source']}")
            info.size = len(data)
            tar.addfile(info, io.BytesIO(data))
        extra = b"not part of the data set"
        info = tarfile.TarInfo(f"{top}/src/ispy.py")
        info.size = len(extra)
        tar.addfile(info, io.BytesIO(extra))
    data = buffer.getvalue()
    return data[:len(data) // 2] if cut else data


@pytest.fixture
def server(tmp_path):
    """A real HTTP server on a free 127.0.0.1 port serving tmp_path/site; serve(archive) -> its base URL."""
    site = tmp_path / "site"
    handler = functools.partial(type("Quiet", (SimpleHTTPRequestHandler,), {"log_message": lambda *a: None}),
                                directory=str(site))
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()

    def serve(archive: bytes) -> str:
        path = site / ISPY.repository / "archive" / f"{ISPY.commit}.tar.gz"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(archive)
        return f"http://127.0.0.1:{httpd.server_address[1]}"

    yield serve
    httpd.shutdown()
    httpd.server_close()
    thread.join()


@pytest.mark.data("ispy")
def test_get_downloads_the_archive_checks_every_file_and_installs_the_data_set(nowhere, server, capsys, monkeypatch):
    monkeypatch.setenv("BWI_DATA_ARCHIVES", server(_archive()))
    assert main(["data", "get", "ispy"]) == 0
    installed = nowhere / "env" / "ispy"
    out = capsys.readouterr().out
    assert f"/{ISPY.repository}/archive/{ISPY.commit}.tar.gz" in out and f"checked and installed in {installed}" in out
    files = sorted(p.relative_to(installed).as_posix() for p in installed.rglob("*") if p.is_file())
    assert files == sorted(manifest()["ispy"])  # every file of the data set, and nothing else
    for path, entry in manifest()["ispy"].items():
        assert hashlib.sha256((installed / path).read_bytes()).hexdigest() == entry["sha256"]
    assert sorted(p.name for p in (nowhere / "env").iterdir()) == ["ispy"]  # no staging folder left behind
    assert main(["data", "get", "ispy"]) == 0 and "already in" in capsys.readouterr().out
    assert main(["data"]) == 0 and f"found in {installed}\n" in capsys.readouterr().out
    assert main(["validate", str(REPO / "missions" / "ispy.yaml")]) == 0  # its data://ispy is found there
    assert "note" not in capsys.readouterr().err


@pytest.mark.data("ispy")
def test_a_tampered_file_is_named_and_nothing_is_installed(nowhere, server, capsys):
    old = nowhere / "env" / "ispy"
    (old / "data").mkdir(parents=True)
    (old / "data" / "mine.csv").write_text("an earlier copy")
    url = server(_archive(tamper="subjects_testing/object_utterances.csv"))
    assert main(["data", "get", "ispy", "--force", "--archives", url]) == 1
    err = capsys.readouterr().err
    assert "subjects_testing/object_utterances.csv: checksum mismatch" in err and "nothing was installed" in err
    assert [p.name for p in (nowhere / "env").iterdir()] == ["ispy"]  # the old copy, untouched; no staging
    assert [p.name for p in old.rglob("*")] == ["data", "mine.csv"]
    assert main(["data", "get", "ispy", "--archives", server(_archive(cut=True))]) == 1
    assert "not a whole tar.gz archive" in capsys.readouterr().err
    assert main(["data", "get", "ispy", "--archives", f"{url}/elsewhere"]) == 1
    assert f"cannot download {url}/elsewhere/{ISPY.repository}/archive/{ISPY.commit}.tar.gz: HTTP 404" \
        in capsys.readouterr().err
    assert [p.name for p in old.rglob("*")] == ["data", "mine.csv"]


def test_an_unreachable_server_names_the_url_and_says_to_copy_the_folder_by_hand(nowhere, capsys):
    with socket.socket() as s:  # a loopback port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    assert main(["data", "get", "ispy", "--archives", f"http://127.0.0.1:{port}"]) == 1
    err = capsys.readouterr().err
    assert f"cannot download http://127.0.0.1:{port}/{ISPY.repository}/archive/{ISPY.commit}.tar.gz" in err
    assert f"copy the folder ispy by hand to {nowhere / 'env' / 'ispy'}" in err and "Traceback" not in err
    assert not (nowhere / "env").exists() or not any((nowhere / "env").iterdir())


@pytest.mark.data("utexas_gdc", "ispy")
def test_the_shipped_manifest_is_the_copy_beside_the_project():
    done = subprocess.run([sys.executable, str(REPO / "scripts" / "data_manifest.py"), "--check",
                           "--from", str(data_set("ispy").parent)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr


@pytest.mark.parametrize("ci", [False, True])
def test_a_test_whose_data_set_is_absent_is_skipped_with_the_reason_or_fails_under_ci(tmp_path, ci):
    (tmp_path / "conftest.py").write_text(
        "from pathlib import Path\nimport world.datasets\n"
        f"world.datasets.SHARED = Path({str(tmp_path / 'shared')!r})\n"
        "from tests.conftest import pytest_collection_modifyitems, pytest_configure, pytest_runtest_setup  # noqa\n")
    (tmp_path / "test_needs.py").write_text(
        "import pytest\n\n@pytest.mark.data('ispy')\ndef test_needs_ispy():\n    pass\n")
    env = {**os.environ, "PYTHONPATH": str(REPO), "BWI_DATA": str(tmp_path / "env"),
           "XDG_DATA_HOME": str(tmp_path / "xdg"), "CI": "true" if ci else "false"}
    done = subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-rs", "test_needs.py"],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    if ci:
        assert done.returncode == 1 and "1 error" in done.stdout  # set-up fails: the test never runs
        assert "data set ispy not found (bwi data get ispy): under CI=true it must be there" in done.stdout
    else:
        assert done.returncode == 0 and "1 skipped" in done.stdout
        assert "SKIPPED [1] test_needs.py:3: data set ispy not found (bwi data get ispy)" in done.stdout


@pytest.mark.parametrize("ci", [False, True])
def test_a_test_whose_service_is_missing_is_skipped_with_the_reason_or_fails_under_ci(tmp_path, ci):
    (tmp_path / "conftest.py").write_text(
        "import tests.services\n"
        "tests.services.SERVICES['mosquitto'] = lambda: 'Mosquitto is not installed here'\n"
        "from tests.conftest import pytest_collection_modifyitems, pytest_configure, pytest_runtest_setup  # noqa\n")
    (tmp_path / "test_needs.py").write_text(
        "import pytest\n\n@pytest.mark.needs('mosquitto')\ndef test_needs_a_broker():\n    pass\n")
    env = {**os.environ, "PYTHONPATH": str(REPO), "CI": "true" if ci else "false"}
    done = subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-rs", "test_needs.py"],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    if ci:
        assert done.returncode == 1 and "1 error" in done.stdout
        assert "Mosquitto is not installed here: under CI=true it must be there" in done.stdout
    else:
        assert done.returncode == 0 and "1 skipped" in done.stdout
        assert "SKIPPED [1] test_needs.py:3: Mosquitto is not installed here" in done.stdout
