"""The tests run from the repository's root (the scenarios' paths are relative to it) and
use the `cfbs` binary built there (`CFBS_BIN`, else `target/release/cfbs`) for the round
trips with the command line."""

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    monkeypatch.chdir(ROOT)


@pytest.fixture
def cli():
    path = Path(os.environ.get("CFBS_BIN", ROOT / "target" / "release" / "cfbs"))
    assert path.is_file(), f"{path}: build the command line first (cargo build --release)"
    return str(path)
