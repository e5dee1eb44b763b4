"""Write world/datasets.json, the manifest `bwi data get` checks a download against: every file of each
reference data set (relative path, size, sha256, and where it is in the data set's repository), from
a copy known to be good (default: ../shared/data).

    python scripts/data_manifest.py [--from DIR] [--check]

--check compares instead of writing (exit 1 if the copy and the shipped manifest differ).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from world.datasets import DATASETS, MANIFEST, SHARED  # noqa: E402


def sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def files_of(folder: Path, name: str) -> dict[str, dict]:
    data_set = DATASETS[name]
    return {rel: {"size": p.stat().st_size, "sha256": sha256(p), "source": data_set.source_of(rel)}
            for p in sorted(folder.rglob("*")) if p.is_file()
            for rel in [p.relative_to(folder).as_posix()]}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--from", dest="source", type=Path, default=SHARED,
                        help="the data folder (default: %(default)s)")
    parser.add_argument("--check", action="store_true", help="compare with the shipped manifest instead of writing")
    args = parser.parse_args()
    missing = [n for n in DATASETS if not (args.source / n).is_dir()]
    if missing:
        print(f"data_manifest: {args.source} has no {', '.join(missing)}", file=sys.stderr)
        return 2
    made = {name: files_of(args.source / name, name) for name in DATASETS}
    text = json.dumps(made, indent=1, sort_keys=True) + "\n"
    if args.check:
        same = MANIFEST.is_file() and MANIFEST.read_text(encoding="utf-8") == text
        print(f"{MANIFEST}: {'matches' if same else 'differs from'} {args.source}")
        return 0 if same else 1
    MANIFEST.write_text(text, encoding="utf-8")
    print(f"wrote {MANIFEST}: " + ", ".join(f"{n} {len(f)} files" for n, f in made.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
