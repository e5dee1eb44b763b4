"""Shared test fixtures: the repository root and the shared BWI data folder."""

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data"


@pytest.fixture(autouse=True, scope="session")
def data_folder(tmp_path_factory):
    """Learned data and caches of the tests go to a folder of their own, never the user's."""
    with pytest.MonkeyPatch.context() as mp:
        folder = tmp_path_factory.mktemp("bwi_data")
        mp.setenv("BWI_DATA", str(folder))
        yield folder


@pytest.fixture
def repo() -> Path:
    return REPO


@pytest.fixture
def write(tmp_path):
    """write(name, text) -> path of a file created in a fresh temporary folder."""

    def _write(name: str, text: str) -> Path:
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        return path

    return _write
