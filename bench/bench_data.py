"""The reference data a benchmark reads (world/datasets.py), or, where it is absent, why and how to get
it, and exit 2: `data_file("data://utexas_gdc/maps/real/3/3.yaml")`."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from world.datasets import DataSetError, data_path  # noqa: E402


def data_file(text: str) -> Path:
    try:
        return data_path(text)
    except DataSetError as error:
        print(f"{Path(sys.argv[0]).name}: {error}", file=sys.stderr)
        raise SystemExit(2) from None
