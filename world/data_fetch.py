"""`bwi data get`: download a reference data set from its repository, check it, install it.

The repository's archive at the data set's commit (GitHub serves one as a tar.gz) is read as it
arrives; only the files the manifest lists are taken out of it (the tar's own paths are never used
to write), each checked for size and sha256 as it is written into a staging folder beside the
target. Only a whole, checked data set is renamed into place, so a download cut short, a tampered
file or an unreachable server leaves the data folder as it was.
"""

from __future__ import annotations

import hashlib
import http.client
import os
import shutil
import tarfile
import tempfile
import urllib.error
import urllib.request
import zlib
from dataclasses import dataclass
from pathlib import Path

from world.datasets import DATASETS, DataSet, manifest

ARCHIVES_ENV = "BWI_DATA_ARCHIVES"  # another server laid out as GitHub's (a mirror; the tests' own)
GITHUB = "https://github.com"
TIMEOUT_S = 30.0


class FetchError(Exception):
    """A data set that could not be fetched; the message says why and what to do instead."""


@dataclass(frozen=True)
class Installed:
    folder: Path
    files: int
    size: int


def archives_base(given: str | None = None) -> str:
    return (given or os.environ.get(ARCHIVES_ENV) or GITHUB).rstrip("/")


def archive_url(data_set: DataSet, base: str | None = None) -> str:
    return f"{archives_base(base)}/{data_set.repository}/archive/{data_set.commit}.tar.gz"


def fetch(name: str, into: Path, base: str | None = None) -> Installed:
    """Download data set `name` and install it as `into`/NAME (replacing what is there); FetchError."""
    data_set, files = DATASETS[name], manifest()[name]
    url = archive_url(data_set, base)
    into.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{name}.download.", dir=into))
    try:
        _extract(url, files, staging / name, into / name)
        _install(staging / name, into / name, staging)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return Installed(into / name, len(files), sum(f["size"] for f in files.values()))


def _extract(url: str, files: dict[str, dict], folder: Path, target: Path) -> None:
    wanted = {entry["source"]: path for path, entry in files.items()}
    written: set[str] = set()
    try:
        with urllib.request.urlopen(url, timeout=TIMEOUT_S) as response, \
                tarfile.open(fileobj=response, mode="r|gz") as archive:
            for member in archive:
                # GitHub's archive holds the repository in one folder, <name>-<commit>/
                inside = member.name.partition("/")[2]
                if inside not in wanted or not member.isfile():
                    continue
                path = wanted[inside]
                source = archive.extractfile(member)
                assert source is not None
                _write_checked(source, folder / path, files[path], url, path)
                written.add(path)
    except urllib.error.HTTPError as error:
        raise FetchError(f"cannot download {url}: HTTP {error.code} {error.reason}; nothing was installed") from None
    except urllib.error.URLError as error:
        raise FetchError(f"cannot download {url}: {error.reason}. Without the network, copy the folder "
                         f"{target.name} by hand to {target} (or to ../shared/data)") from None
    except (tarfile.TarError, EOFError, zlib.error, http.client.HTTPException, OSError) as error:
        raise FetchError(f"{url}: the download is not a whole tar.gz archive ({type(error).__name__}: {error}); "
                         "nothing was installed, try again") from None
    if missing := sorted(set(files) - written):
        shown = ", ".join(missing[:3]) + (f" and {len(missing) - 3} more" if len(missing) > 3 else "")
        raise FetchError(f"{url}: the archive lacks {len(missing)} file(s) of the data set: {shown}; "
                         "nothing was installed")


def _write_checked(source, path: Path, entry: dict, url: str, name: str) -> None:
    digest, size = hashlib.sha256(), 0
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        out = path.open("wb")
    except OSError as error:
        raise _unwritable(path, error) from None
    with out:
        for block in iter(lambda: source.read(1 << 20), b""):  # a read that fails is the download's fault
            digest.update(block)
            size += len(block)
            try:
                out.write(block)
            except OSError as error:  # a full disk, say: the data folder's
                raise _unwritable(path, error) from None
    if size != entry["size"] or digest.hexdigest() != entry["sha256"]:
        raise FetchError(f"{url}: {name}: checksum mismatch (sha256 {digest.hexdigest()}, {size} bytes; the "
                         f"manifest says {entry['sha256']}, {entry['size']} bytes); nothing was installed")


def _unwritable(path: Path, error: OSError) -> FetchError:
    return FetchError(f"cannot write {path}: {error.strerror or error}; nothing was installed")


def _install(folder: Path, target: Path, staging: Path) -> None:
    """Put the checked `folder` at `target`; an old copy goes only once the new one can take its place."""
    for written in folder.rglob("*"):
        if written.is_file():
            with written.open("rb") as f:
                os.fsync(f.fileno())
    old = staging / "old"
    if target.exists():
        os.replace(target, old)  # a folder cannot be renamed over one that is not empty
    try:
        os.replace(folder, target)
    except OSError:
        if old.exists():
            os.replace(old, target)
        raise
