"""`bwi data`: the reference data sets (where each comes from, whether and where it is found here;
`get` downloads them) and the learned data and caches in the data folder (`--clear` deletes those)."""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from world.datasets import DATASETS, find, manifest, places
from world.diagnostics import nearest

EXIT_OK, EXIT_FAILED, EXIT_INVALID = 0, 1, 2


def add_parser(sub: argparse._SubParsersAction) -> None:
    data = sub.add_parser("data", help="the reference data sets (where they come from, where they are; get fetches "
                          "them) and where learned data and caches are kept (--clear removes those)")
    data.add_argument("action", nargs="?", choices=["list", "get"], default="list",
                      help="list (the default): each data set's origin and where it is found, and the learned data; "
                           "get: download data sets (all, or those named) into the data folder")
    data.add_argument("names", nargs="*", metavar="NAME", help="data sets (utexas_gdc, ispy; default: all)")
    data.add_argument("--data", metavar="DIR", help="this folder instead of $BWI_DATA or the user's data folder")
    data.add_argument("--clear", action="store_true", help="delete the learned data kept there (dialog policies, "
                      "values); data sets stay")
    data.add_argument("--force", action="store_true", help="with get: download even where the data set is found")
    data.add_argument("--archives", metavar="URL", help="with get: fetch repository archives from this server, laid "
                      "out as GitHub's (default: $BWI_DATA_ARCHIVES, else https://github.com)")


def data(args: argparse.Namespace) -> int:
    for name in args.names:
        if name not in DATASETS:
            print(f"bwi data: no data set '{name}'{nearest(name, DATASETS)}; data sets: {', '.join(DATASETS)}",
                  file=sys.stderr)
            return EXIT_INVALID
    if args.action == "get":
        if args.clear:
            print("bwi data: --clear is for the learned data (bwi data --clear), not with get", file=sys.stderr)
            return EXIT_INVALID
        return get(args.names or list(DATASETS), args.data, args.archives, args.force)
    list_data_sets(args.names or list(DATASETS), args.data)
    return learned(args.data, args.clear)


def list_data_sets(names: list[str], given: str | None) -> None:
    print("data sets:")
    for name in names:
        data_set = DATASETS[name]
        files = manifest()[name]
        print(f"  {name}: {data_set.what}; {len(files)} files, {sum(f['size'] for f in files.values()) / 1e6:.1f} MB")
        print(f"    from {data_set.origin}")
        folder = find(name, given)
        if folder is None:
            print(f"    not found (looked in {', '.join(map(str, places(name, given)))}): bwi data get {name}")
        elif problem := incomplete(folder, name):
            print(f"    found in {folder}, but {problem} (bwi data get --force {name})")
        else:
            print(f"    found in {folder}")


def incomplete(folder: Path, name: str) -> str:
    """What is wrong with the copy in `folder` at a glance (files absent or of another size), or ''."""
    files = manifest()[name]
    wrong = [path for path, entry in files.items()
             if not (folder / path).is_file() or (folder / path).stat().st_size != entry["size"]]
    return f"{len(wrong)} of its {len(files)} files are missing or of another size (such as {wrong[0]})" \
        if wrong else ""


def get(names: list[str], given: str | None, archives: str | None, force: bool) -> int:
    from world.data_fetch import FetchError, archive_url, fetch
    from world.storage import data_dir

    into = data_dir(given)
    for name in names:
        folder = find(name, given)
        if folder is not None and not force and not incomplete(folder, name):
            print(f"{name}: already in {folder} (--force to download it again)")
            continue
        print(f"{name}: downloading {archive_url(DATASETS[name], archives)}", flush=True)
        try:
            installed = fetch(name, into, archives)
        except FetchError as error:
            print(f"bwi data get: {name}: {error}", file=sys.stderr)
            return EXIT_FAILED
        print(f"{name}: {installed.files} files ({installed.size / 1e6:.1f} MB) checked and installed in "
              f"{installed.folder}")
    return EXIT_OK


def learned(given: str | None, clear: bool) -> int:
    """Say where learned data and caches are and what is there; with `clear`, delete them."""
    from world.storage import data_dir

    folder = data_dir(given)
    print(f"data folder: {folder}")
    kept = sorted(p for p in folder.iterdir() if p.name not in DATASETS) if folder.is_dir() else []
    for entry in kept:
        files = [f for f in entry.rglob("*") if f.is_file()] if entry.is_dir() else [entry]
        size = sum(f.stat().st_size for f in files)
        print(f"  {entry.name}: {len(files)} file(s), {size / 1024:.0f} KiB")
    if not kept:
        print("  (nothing kept yet)")
    if clear and kept:
        for entry in kept:
            shutil.rmtree(entry) if entry.is_dir() else entry.unlink()
        print(f"cleared {folder} (data sets stay)")
    return EXIT_OK
