#!/usr/bin/env python3
"""Benchmark of ``Finger.torque_polytope`` against pycapacity's ``joint_torques_polytope``
(``pycapacity.human``) on the Robonaut-2 index finger, in the same run: median time per call
of each and the ratio. Prints one JSON object on stdout. Goal (reported, not enforced): at
least 1000× faster.

Both compute the facets by hyperplane shifting; pycapacity also converts them to vertices
(``hspace_to_vertex``) as part of the call, which is what it returns.

Usage: ``python bench/capability_bench.py [--repeat K]``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

import sinew

REPO = Path(__file__).resolve().parents[3]


def per_call(fn, calls: int, repeat: int) -> float:
    """Median over `repeat` batches of the time per call, s."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        times.append((time.perf_counter() - t0) / calls)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    from pycapacity.human import joint_torques_polytope

    finger = sinew.Hand.load(REPO / "hands" / "robonaut2" / "hand.urdf")["index"]
    R = finger.R
    lo, hi = finger.bounds
    m = R.shape[1]
    f_min, f_max = np.full(m, lo), np.full(m, hi)
    ours = per_call(finger.torque_polytope, 20_000, args.repeat)
    theirs = per_call(lambda: joint_torques_polytope(R, f_min, f_max), 20, args.repeat)
    ratio = theirs / ours
    print(
        json.dumps(
            {
                "finger": "robonaut2 index (3 joints, 4 tendons)",
                "sinew_torque_polytope_us": ours * 1e6,
                "pycapacity_joint_torques_polytope_us": theirs * 1e6,
                "ratio": ratio,
                "goal": 1000,
                "met": ratio >= 1000,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
