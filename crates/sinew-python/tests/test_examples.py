"""The tour of docs/python.md (examples/tour.py) runs on a hand that is not Robonaut-2 and
writes its plots; what it prints is checked against the library."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sinew

ROOT = Path(__file__).resolve().parents[3]
TOUR = ROOT / "crates" / "sinew-python" / "examples" / "tour.py"


def test_tour_runs_and_writes_its_plots(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    hand = ROOT / "hands" / "examples" / "gripper_3finger.urdf"
    proc = subprocess.run(
        [sys.executable, str(TOUR), str(hand), "--out", str(tmp_path), "--seconds", "0.4"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    for name in ("python-sweep.png", "python-step.png"):
        png = tmp_path / name
        assert png.stat().st_size > 10_000, f"{name} is missing or empty"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # The printed model is the library's.
    finger = sinew.Hand.load(hand)[0]
    assert f"joints {finger.joints}" in proc.stdout
    assert f"condition number {finger.condition_number:.2f}" in proc.stdout
    # The closed loop's final error line parses and is small: the finger reached its setpoint.
    line = next(l for l in proc.stdout.splitlines() if l.startswith("closed loop"))
    err = float(line.split("final error ")[1].split(" rad")[0])
    assert np.isfinite(err) and err < 0.05, line
