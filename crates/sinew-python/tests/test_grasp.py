"""The grasping scenario of docs/mujoco.md (examples/grasp.py): the 3-digit grasp hand closes
on a cylinder in MuJoCo under the joint-space stiffness law, the support is removed, and the
cylinder stays held."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import sinew

pytest.importorskip("mujoco")
pytest.importorskip("matplotlib")

ROOT = Path(__file__).resolve().parents[3]
GRASP = ROOT / "crates" / "sinew-python" / "examples" / "grasp.py"


def test_the_cylinder_stays_held_with_every_tension_in_its_bounds(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, str(GRASP), "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert proc.returncode == 0, proc.stderr + proc.stdout
    # Held: less than 5 mm of motion over the 2 s after the settling time.
    assert summary["hold_window_s"][1] - summary["hold_window_s"][0] == pytest.approx(2.0)
    assert summary["object_motion_in_hold_window_m"] < 0.005
    assert summary["held"] is True and summary["faults"] == 0
    hand = sinew.Hand.load(ROOT / "hands" / "grasp" / "hand.urdf")
    for name, fig in summary["fingers"].items():
        f_min, f_max = hand[name].bounds
        assert fig["tension_min_n"] >= 0.9 * f_min and fig["tension_max_n"] <= 1.1 * f_max, name
        assert fig["tension_in_bounds_fraction"] >= 0.99, name
        # While the object is held, within the bounds to the drives' servo error (0.5 %).
        assert fig["tension_min_in_hold_window_n"] >= 0.995 * f_min, name
        assert fig["tension_max_in_hold_window_n"] <= f_max, name
        # Every digit touches the object and pushes on it.
        assert fig["contact_normal_force_end_n"] > 0.5, name
    # The contacts carry the weight (the support is gone) and squeeze beyond it.
    weight = summary["object_weight_n"]
    net = summary["net_contact_force_end_n"]
    assert sum(x * x for x in net) ** 0.5 == pytest.approx(weight, rel=0.05)
    assert summary["internal_force_end_n"] > weight
    assert (tmp_path / "grasp.png").stat().st_size > 20_000
    if summary.get("render"):
        assert (tmp_path / summary["render"]).read_bytes()[:4] == b"\x89PNG"
    else:
        assert summary["render_error"]
