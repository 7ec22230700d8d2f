"""sinew against MuJoCo on the same hand file, in simulated seconds per wall second (one core).

Two comparisons (docs/performance.md, "Against MuJoCo"):

1. Each engine at its recommended settings: sinew's closed loop with the implicit integrator
   at 1 ms (one physics step per 1 kHz control tick: sensors, controllers, physics) against
   MuJoCo's ``implicitfast`` at 2 ms on the exported hand (``Hand.to_mjcf(actuator=
   "elastic")``: fixed tendons with tendon servos, contacts off), with the default
   semi-implicit 0.1 ms closed loop beside it.
2. Both at 0.1 ms: the bare physics step of the reference hand, sinew's from
   ``cargo run --release -p sinew-sim --example step_timing`` (the hand step line; it needs
   cargo), MuJoCo's ``mj_step`` on the export at 0.1 ms.

Every figure is the best of ``--repeats`` timed runs after a warm-up (the machine is shared:
the minimum is the least disturbed run); the ratios are taken within one run of this script.
MuJoCo steps with its ctrl held at the drive positions of the start (a hold, as sinew's
closed loop holds its setpoint); sinew's closed loop steps every finger to 30 % of its range.

    python bench/mujoco_compare.py [--hand PATH] [--seconds S] [--repeats N] [--json]
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

import sinew

ROOT = Path(__file__).resolve().parents[3]


def best_wall(fn, repeats: int) -> float:
    """The smallest wall time of ``repeats`` calls of ``fn`` after one warm-up call, s."""
    fn()
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def sinew_closed_loop(hand: sinew.Hand, seconds: float, repeats: int, integrator: str) -> dict:
    """Simulated s per wall s of sinew's closed loop (a fresh loop per run, stepped)."""
    def run() -> None:
        loop = sinew.ClosedLoop(hand, integrator=integrator)
        for name in loop.finger_names:
            loop.set_position(name, [0.3] * len(loop.q(name)))
        loop.tick(int(round(seconds / loop.control_period)))

    probe = sinew.ClosedLoop(hand, integrator=integrator)
    wall = best_wall(run, repeats)
    return {
        "integrator": integrator,
        "dt_s": probe.dt,
        "substeps": probe.substeps,
        "simulated_s_per_wall_s": seconds / wall,
    }


def mujoco_model(hand: sinew.Hand, timestep: float):
    """The exported hand with contacts off, and its data holding the start posture."""
    xml = hand.to_mjcf("elastic", timestep=timestep, integrator="implicitfast", collision="none")
    model = mujoco.MjModel.from_xml_string(xml)
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    # Hold: each drive at its tendon's length plus a small pre-stretch (a few newtons).
    data.ctrl[:] = data.ten_length[: model.nu] + 2e-4
    return model, data


def mujoco_rate(hand: sinew.Hand, timestep: float, seconds: float, repeats: int) -> dict:
    """Simulated s per wall s of ``mj_step`` (nstep in C, no Python per step)."""
    model, data = mujoco_model(hand, timestep)
    steps = int(round(seconds / timestep))

    def run() -> None:
        mujoco.mj_step(model, data, nstep=steps)

    wall = best_wall(run, repeats)
    assert np.all(np.isfinite(data.qpos)), "MuJoCo diverged"
    return {
        "timestep_s": timestep,
        "integrator": "implicitfast",
        "simulated_s_per_wall_s": seconds / wall,
        "us_per_step": 1e6 * wall / steps,
    }


def sinew_bare_step(repeats: int) -> float | None:
    """The best µs per reference-hand step of the Rust ``step_timing`` example (None without
    cargo)."""
    best = None
    for _ in range(repeats):
        try:
            out = subprocess.run(
                ["cargo", "run", "-q", "--release", "-p", "sinew-sim", "--example", "step_timing", "200000"],
                cwd=ROOT,
                capture_output=True,
                text=True,
                check=True,
            ).stdout
        except (OSError, subprocess.CalledProcessError) as e:
            print(f"mujoco_compare: step_timing skipped: {e}", file=sys.stderr)
            return None
        m = re.search(r"reference hand \(\d+ fingers\): ([0-9.]+) µs per hand step", out)
        if m:
            v = float(m.group(1))
            best = v if best is None else min(best, v)
    return best


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--hand", default=str(ROOT / "hands" / "robonaut2" / "hand.urdf"))
    p.add_argument("--seconds", type=float, default=2.0, help="simulated seconds per run")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    hand = sinew.Hand.load(a.hand)

    out: dict = {"hand": Path(a.hand).name, "mujoco_version": mujoco.__version__}
    out["sinew_implicit_1ms"] = sinew_closed_loop(hand, a.seconds, a.repeats, "implicit")
    out["sinew_semi_implicit_0_1ms"] = sinew_closed_loop(hand, a.seconds, a.repeats, "semi_implicit")
    out["mujoco_implicitfast_2ms"] = mujoco_rate(hand, 2e-3, a.seconds, a.repeats)
    out["mujoco_implicitfast_0_1ms"] = mujoco_rate(hand, 1e-4, a.seconds / 4, a.repeats)
    rate = lambda k: out[k]["simulated_s_per_wall_s"]  # noqa: E731
    out["ratio_recommended"] = rate("sinew_implicit_1ms") / rate("mujoco_implicitfast_2ms")
    out["ratio_closed_loop_0_1ms"] = rate("sinew_semi_implicit_0_1ms") / rate("mujoco_implicitfast_0_1ms")
    bare = sinew_bare_step(a.repeats)
    if bare is not None:
        out["sinew_bare_hand_step_0_1ms_us"] = bare
        out["ratio_bare_step_0_1ms"] = out["mujoco_implicitfast_0_1ms"]["us_per_step"] / bare

    if a.json:
        print(json.dumps(out, indent=2))
    else:
        for k, v in out.items():
            print(f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
