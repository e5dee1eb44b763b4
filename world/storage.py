"""Where learned data and caches live, and writing them so that nothing is lost.

They live in the user's data folder (platformdirs: ~/.local/share/bwibots on Linux), or in the
folder named by `BWI_DATA` or `bwi run --data DIR`; never inside a checkout. What can be made again
from the sources (numba's compiled kernels) lives in the user's cache folder (~/.cache/bwibots). A crash mid-write
leaves the old file whole: write to a temporary file in the same folder, flush it to disk, then
rename it over the old one (a rename within a folder is atomic on POSIX and Windows).
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

import platformdirs

from world.diagnostics import Diagnostic, LoadError

DATA_ENV = "BWI_DATA"
NUMBA_CACHE_ENV = "NUMBA_CACHE_DIR"


def data_dir(given: str | Path | None = None) -> Path:
    """The folder for learned data and caches: `given`, else $BWI_DATA, else the user's data folder."""
    if given:
        return Path(given).expanduser()
    if os.environ.get(DATA_ENV):
        return Path(os.environ[DATA_ENV]).expanduser()
    return user_data_folder()


def user_data_folder() -> Path:
    """The user's own data folder (platformdirs: ~/.local/share/bwibots on Linux), whatever $BWI_DATA says."""
    return Path(platformdirs.user_data_dir("bwibots", appauthor=False))


def cache_dir() -> Path:
    """The user's cache folder for what can be made again (platformdirs: ~/.cache/bwibots on Linux)."""
    return Path(platformdirs.user_cache_dir("bwibots", appauthor=False))


def use_numba_cache() -> None:
    """Have numba keep its compiled kernels in cache_dir()/numba, not in the `__pycache__` beside the
    installed sources (read-only for a system install, shared by every user of it), unless the user
    set NUMBA_CACHE_DIR. Numba reads the variable when first imported: call this before (the
    processes it starts, Ray's workers among them, inherit it)."""
    if os.environ.get(NUMBA_CACHE_ENV):
        return
    os.environ[NUMBA_CACHE_ENV] = str(cache_dir() / "numba")
    config = sys.modules.get("numba.core.config")
    if config is not None and not config.CACHE_DIR:  # another library imported numba first: tell it too
        config.CACHE_DIR = os.environ[NUMBA_CACHE_ENV]


def write_atomically(path: str | Path, data: str | bytes) -> None:
    """Write text (UTF-8) or bytes to `path` so that it is either the old file or the new one, whole: a
    new file, readable by its owner only from its first byte (mkstemp's mode, whatever the umask), put
    in the place of the old one (so whoever held the old one open reads none of the new)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(handle, "wb") as out:
            out.write(data.encode("utf-8") if isinstance(data, str) else data)
            out.flush()
            os.fsync(out.fileno())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def save_json(path: str | Path, data: Any) -> None:
    write_atomically(path, json.dumps(data, indent=1, sort_keys=True) + "\n")


def load_json(path: str | Path, default: Any) -> Any:
    """The data in `path`, or `default` when there is no file yet."""
    path = Path(path)
    if not path.exists():
        return default
    with path.open(encoding="utf-8") as f:
        return json.load(f)


def load_learned(path: str | Path, what: str, tables: tuple[str, ...] | None = None) -> dict[str, Any]:
    """A learned-data file: a JSON object (empty when there is none yet) whose mappings named in
    `tables` (None: the object itself) hold only numbers. Anything else raises LoadError naming the
    file, and the line and column where the JSON breaks."""
    path = Path(path)
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise LoadError([Diagnostic(str(path), exc.lineno, exc.colno, f"{what}: not JSON ({exc.msg})")]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise LoadError([Diagnostic(str(path), 1, 1, f"{what}: cannot be read: {exc}")]) from None
    if not isinstance(data, dict) or not all(_numbers(t) for t in (
            [data] if tables is None else [data.get(k, {}) for k in tables])):
        raise LoadError([Diagnostic(str(path), 1, 1, f"{what}: not what bwibots writes (a JSON object of numbers)")])
    return data


def _numbers(table: Any) -> bool:
    return isinstance(table, dict) and all(isinstance(v, int | float) and not isinstance(v, bool)
                                           for v in table.values())
