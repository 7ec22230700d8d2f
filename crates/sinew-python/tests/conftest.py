"""Shared fixtures of the sinew Python tests.

``repo`` is the repository root, found relative to this file (crates/sinew-python/tests/ →
three levels up), so the tests run from any checkout. ``reference`` (tests/reference.py, the
numpy reference implementation) is importable from every test module.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
if str(TESTS) not in sys.path:
    sys.path.insert(0, str(TESTS))

#: The repository root: crates/sinew-python/tests/conftest.py → parents[3].
REPO = Path(__file__).resolve().parents[3]


def hand_files() -> list[str]:
    """Every hand file of the repository (``hands/**/*.urdf``), relative to the root."""
    return sorted(p.relative_to(REPO).as_posix() for p in REPO.glob("hands/**/*.urdf"))


@pytest.fixture(scope="session")
def repo() -> Path:
    """The repository root."""
    return REPO


@pytest.fixture(scope="session")
def r2_hand_path(repo: Path) -> Path:
    return repo / "hands" / "robonaut2" / "hand.urdf"


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    # ``hand_file``: one test per hand file under hands/ (path relative to the root).
    if "hand_file" in metafunc.fixturenames:
        files = hand_files()
        metafunc.parametrize("hand_file", files, ids=files)
