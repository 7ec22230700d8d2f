"""The interpreter never crashes: a seeded fuzz of every Python entry point (fuzz_driver.py),
one subprocess per group of entry points, so that a segfault or an abort fails the test
instead of killing pytest. Inside, every call may raise only ``Exception`` subclasses (a
pyo3 ``PanicException`` is a ``BaseException``: a failure), and what is returned must be
finite where the stub promises numbers.

``SINEW_FUZZ_CASES`` sets the number of cases per group (default 5000: about 20 s in all);
``SINEW_FUZZ_SEED`` the seed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

DRIVER = Path(__file__).resolve().parent / "fuzz_driver.py"
CASES = int(os.environ.get("SINEW_FUZZ_CASES", "5000"))
CATEGORIES = ["hand", "matrix", "distributor", "controller", "closed_loop", "scenario"]


def _describe(rc: int) -> str:
    if rc < 0:
        try:
            return f"killed by {signal.Signals(-rc).name}"
        except ValueError:
            return f"killed by signal {-rc}"
    return f"exit status {rc}"


@pytest.mark.parametrize("category", CATEGORIES)
def test_fuzz(category):
    timeout = 60 + 0.05 * CASES
    try:
        proc = subprocess.run(
            [sys.executable, str(DRIVER), category, "--cases", str(CASES)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            errors="replace",
            timeout=timeout,
            env={**os.environ, "PYTHONFAULTHANDLER": "1", "RUST_BACKTRACE": "1"},
        )
    except subprocess.TimeoutExpired as e:
        tail = (e.stderr or b"")[-3000:]
        if isinstance(tail, bytes):
            tail = tail.decode("utf-8", "replace")
        pytest.fail(f"the fuzz of {category} did not finish in {timeout:.0f} s (a call hangs?); last calls:\n{tail}")
    lines = proc.stdout.strip().splitlines()
    report = json.loads(lines[-1]) if lines and lines[-1].startswith("{") else None
    if report is None:
        tail = "\n".join(proc.stderr.splitlines()[-40:])
        pytest.fail(f"the fuzz of {category} crashed the interpreter ({_describe(proc.returncode)}); last lines:\n{tail}")
    failures = report["failures"]
    assert not failures, f"{len(failures)} failure(s) in {category}:\n" + "\n".join(failures[:30])
    assert proc.returncode == 0, _describe(proc.returncode)
    # The fuzz exercised something: many calls, and both outcomes.
    assert report["calls"] >= min(CASES, 50)
    assert sum(report["raised"].values()) > 0
