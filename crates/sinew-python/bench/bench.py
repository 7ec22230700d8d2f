#!/usr/bin/env python3
"""Benchmark of sinew's Python bindings: prints one JSON object on stdout.

* ``Distributor.distribute_batch`` throughput on the Sec. II-D grid (Robonaut-2 index finger,
  f_min = 2 lbf, f_max = 40 lbf, τ_i on 151 values −50..100 in·lbf per joint: 151³ =
  3 442 951 points) for each method — ``paper_first`` (paper, 0 iterations),
  ``paper_capped`` (paper, 1 iteration), ``exact`` — against the vectorised numpy reference of
  the same algorithm (tests/reference.py) in the same run, and the ratio;
* ``sinew sweep`` on the same grid, per point (the CLI's own ``elapsed_s`` and
  ``points_per_second`` per method, from ``--json``), run with
  ``cargo run --release -p sinew-cli -- sweep …`` from the repository root, or with the
  binary given by ``--sinew PATH``, on as many threads as the batch (``RAYON_NUM_THREADS``,
  which sizes the sweep's rayon pool);
* the per-call overhead of ``Distributor.distribute`` and ``FingerController.tick`` from
  Python (median over batches of calls, µs).

Targets (reported with ``met`` flags, not enforced): batch ≥ 30× the numpy reference and
within 1.2× of ``sinew sweep`` per point, both into fresh arrays and with ``out=``; per call
< 2 µs. "Fresh" is a call without ``out=`` after the previous result was dropped: the
distributor then writes into those arrays again; the first such call of a shape pays for new
result pages, and its time is reported as ``first_s``. The ratios are printed to stderr as they are measured, each from one run.

Usage: ``python bench/bench.py [--quick] [--repeat K] [--sinew PATH] [--no-sweep]``
(``--quick``: 51 points per joint instead of 151). Progress goes to stderr.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
#: crates/sinew-python/bench/bench.py → the repository root.
REPO = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(HERE.parent / "tests"))

import reference as ref  # noqa: E402
import sinew  # noqa: E402
from sinew import units  # noqa: E402

#: (report name, method, iterations), as `sinew sweep` names them.
METHODS = [("paper_first", "paper", 0), ("paper_capped", "paper", 1), ("exact", "exact", 1)]
TORQUE_RANGE_INLBF = (-50.0, 100.0)
BOUNDS_LBF = (2.0, 40.0)
TARGET_SPEEDUP_VS_NUMPY = 30.0
TARGET_RATIO_VS_SWEEP = 1.2
TARGET_PER_CALL_US = 2.0


def log(*args) -> None:
    print(*args, file=sys.stderr, flush=True)


def grid(points: int) -> np.ndarray:
    """The K³ grid (N·m), with sinew.units, as `sinew sweep --units imperial`."""
    lo, hi = TORQUE_RANGE_INLBF
    values = units.inch_lbf_to_newton_metres(lo + (hi - lo) * np.arange(float(points)) / (points - 1))
    g = np.meshgrid(values, values, values, indexing="ij")
    return np.stack([x.ravel() for x in g], axis=1)


def timed(fn, repeat: int):
    """(last result, list of (wall, CPU) times in s) of `repeat` calls; CPU time is the
    process's, all threads together."""
    times = []
    out = None
    for _ in range(repeat):
        out = None  # free the previous result first
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        times.append((time.perf_counter() - t0, time.process_time() - c0))
    return out, times


def throughput(times, points: int) -> dict:
    """Best wall time and its rate; also the least CPU time per point (every thread's), which
    other processes on the machine disturb less than the wall time."""
    wall = [w for w, _ in times]
    best = min(wall)
    return {
        "best_s": best,
        # The first run: for fresh arrays the one that faults in new result pages (later runs
        # reuse the arrays the previous one returned, once dropped).
        "first_s": wall[0],
        "median_s": statistics.median(wall),
        "runs": len(times),
        "points_per_second": points / best,
        "ns_per_point": 1e9 * best / points,
        "cpu_ns_per_point": 1e9 * min(c for _, c in times) / points,
    }


def per_call_us(fn, calls: int, batches: int) -> dict:
    """Median (and 10th / 90th percentile) over `batches` of the mean time of `calls` calls."""
    for _ in range(min(calls, 1000)):  # warm-up
        fn()
    samples = []
    for _ in range(batches):
        t0 = time.perf_counter_ns()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter_ns() - t0) / calls / 1e3)
    samples.sort()
    return {
        "median_us": statistics.median(samples),
        "p10_us": samples[len(samples) // 10],
        "p90_us": samples[(9 * len(samples)) // 10],
        "calls": calls * batches,
    }


def run_sweep(args, points: int, threads: int) -> dict:
    """`sinew sweep … --json` on `threads` threads, best elapsed per method over `args.repeat`
    runs."""
    lo, hi = TORQUE_RANGE_INLBF
    sweep_args = [
        "sweep", "hands/robonaut2/hand.urdf", "--finger", "index", "--units", "imperial",
        "--f-min", f"{BOUNDS_LBF[0]:g}", "--f-max", f"{BOUNDS_LBF[1]:g}",
        f"--torque-range={lo:g},{hi:g}", "--points", str(points), "--json",
    ]
    if args.sinew:
        # Relative to where the benchmark was started (the sweep itself runs from the root).
        cmd = [os.path.abspath(args.sinew)] + sweep_args
    else:
        cmd = ["cargo", "run", "--quiet", "--release", "-p", "sinew-cli", "--"] + sweep_args
    best: dict = {}
    reports = []
    for i in range(max(1, args.repeat)):
        log(f"sweep run {i + 1}: {shlex.join(cmd)}")
        env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
        p = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, env=env)
        if p.returncode != 0:
            raise RuntimeError(f"{shlex.join(cmd)} failed ({p.returncode}):\n{p.stderr[-2000:]}")
        report = json.loads(p.stdout)
        reports.append(report)
        if report.get("points") != points**3:
            raise RuntimeError(f"sweep reported {report.get('points')} points, expected {points**3}")
        for name, m in report["methods"].items():
            if name not in best or m["elapsed_s"] < best[name]["elapsed_s"]:
                best[name] = {
                    "elapsed_s": m["elapsed_s"],
                    "points_per_second": m["points_per_second"],
                    "ns_per_point": 1e9 * m["elapsed_s"] / report["points"],
                    "out_of_bounds": m.get("out_of_bounds"),
                    "max_tension_lbf": m.get("max_tension"),
                    "min_tension_lbf": m.get("min_tension"),
                }
    return {"command": shlex.join(cmd), "threads": threads, "runs": len(reports), "methods": best}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="51 points per joint instead of 151")
    p.add_argument("--points", type=int, default=None, help="grid points per joint (overrides --quick)")
    p.add_argument("--repeat", type=int, default=5, help="timed runs of each batch and sweep (best is reported)")
    p.add_argument("--numpy-repeat", type=int, default=1, help="timed runs of the numpy reference")
    p.add_argument("--threads", type=int, default=None, help="threads of distribute_batch (default: all cores)")
    p.add_argument("--sinew", default=None, help="path to a built `sinew` binary instead of `cargo run --release`")
    p.add_argument("--no-sweep", action="store_true", help="skip `sinew sweep`")
    p.add_argument("--calls", type=int, default=2000, help="calls per batch for the per-call timings")
    p.add_argument("--batches", type=int, default=None, help="batches of calls (default 200, 50 with --quick)")
    args = p.parse_args()
    points = args.points or (51 if args.quick else 151)
    batches = args.batches or (50 if args.quick else 200)
    if args.repeat < 1 or args.numpy_repeat < 1 or points < 2:
        p.error("--repeat, --numpy-repeat must be ≥ 1 and --points ≥ 2")

    hand = sinew.Hand.load(REPO / "hands" / "robonaut2" / "hand.urdf")
    finger = hand["index"]
    f_min, f_max = units.lbf_to_newtons(BOUNDS_LBF[0]), units.lbf_to_newtons(BOUNDS_LBF[1])
    taus = grid(points)
    n_points = len(taus)
    # distribute_batch(threads=None) uses one thread per available core (rayon's default pool).
    threads = args.threads if args.threads is not None else len(os.sched_getaffinity(0))
    log(f"grid: {points}^3 = {n_points} points; {os.cpu_count()} CPUs")

    result: dict = {
        "grid": {
            "points_per_joint": points,
            "points": n_points,
            "torque_range_inlbf": list(TORQUE_RANGE_INLBF),
            "bounds_lbf": list(BOUNDS_LBF),
            "finger": "hands/robonaut2/hand.urdf:index",
        },
        "repeat": args.repeat,
        "threads": threads,
        "methods": {},
    }

    tol = 1e-9 * f_max
    for name, method, iterations in METHODS:
        d = sinew.Distributor(finger, f_min=f_min, f_max=f_max, method=method, iterations=iterations)
        d.distribute_batch(taus[: min(n_points, 100_000)], threads=args.threads)  # warm-up
        (f, alpha, t), times = timed(lambda: d.distribute_batch(taus, threads=args.threads), args.repeat)
        batch = throughput(times, n_points)
        log(
            f"{name}: distribute_batch {batch['ns_per_point']:.2f} ns/point "
            f"(first run {1e9 * batch['first_s'] / n_points:.2f}: new result pages)"
        )
        # The same into preallocated arrays (out=), as repeated sweeps would run: no fresh
        # 0.1 GB of result pages to fault in per call.
        buffers = (np.empty_like(f), np.empty_like(alpha), np.empty_like(t))
        _, otimes = timed(
            lambda: d.distribute_batch(taus, threads=args.threads, out=buffers), args.repeat
        )
        batch_out = throughput(otimes, n_points)
        assert np.array_equal(buffers[0], f) and np.array_equal(buffers[1], alpha)
        del buffers
        log(f"{name}: distribute_batch(out=) {batch_out['ns_per_point']:.2f} ns/point")
        ref.distribute(finger.A, finger.a, f_min, f_max, taus[: min(n_points, 100_000)], method, iterations)
        (rf, ralpha, rt), ntimes = timed(
            lambda: ref.distribute(finger.A, finger.a, f_min, f_max, taus, method, iterations),
            args.numpy_repeat,
        )
        numpy_t = throughput(ntimes, n_points)
        log(f"{name}: numpy reference {numpy_t['ns_per_point']:.2f} ns/point")
        log(
            f"{name}: CPU ns/point batch {batch['cpu_ns_per_point']:.1f} / out= "
            f"{batch_out['cpu_ns_per_point']:.1f}, numpy {numpy_t['cpu_ns_per_point']:.1f}"
        )
        out = ref.out_of_bounds(f, f_min, f_max, tol)
        result["methods"][name] = {
            "method": method,
            "iterations": iterations if method == "paper" else None,
            "distribute_batch": batch,
            "distribute_batch_out": batch_out,
            "numpy_reference": numpy_t,
            "speedup_vs_numpy": numpy_t["best_s"] / batch["best_s"],
            "speedup_vs_numpy_out": numpy_t["best_s"] / batch_out["best_s"],
            # The same in CPU time (all threads): the work per point, whatever the load.
            "cpu_ratio_vs_numpy": numpy_t["cpu_ns_per_point"] / batch["cpu_ns_per_point"],
            "cpu_ratio_vs_numpy_out": numpy_t["cpu_ns_per_point"] / batch_out["cpu_ns_per_point"],
            # Agreement of the two implementations over the whole grid.
            "max_abs_diff_tension_N": float(np.max(np.abs(f - rf))),
            "max_abs_diff_alpha": float(np.max(np.abs(alpha - ralpha))),
            "out_of_bounds": int(out.sum()),
            "out_of_bounds_numpy": int(ref.out_of_bounds(rf, f_min, f_max, tol).sum()),
            "max_tension_lbf": units.newtons_to_lbf(float(f.max())),
            "min_tension_lbf": units.newtons_to_lbf(float(f.min())),
        }
        del f, alpha, t, rf, ralpha, rt, out

    if not args.no_sweep:
        try:
            sweep = run_sweep(args, points, threads)
        except (OSError, RuntimeError, ValueError) as e:
            sweep = {"error": str(e), "methods": {}}
            log(f"sweep failed: {e}")
        result["sweep"] = sweep
        for name, m in result["methods"].items():
            s = sweep.get("methods", {}).get(name)
            if s:
                m["sweep"] = s
                m["batch_vs_sweep_per_point"] = m["distribute_batch"]["ns_per_point"] / s["ns_per_point"]
                m["batch_out_vs_sweep_per_point"] = (
                    m["distribute_batch_out"]["ns_per_point"] / s["ns_per_point"]
                )
                log(
                    f"{name}: × numpy {m['speedup_vs_numpy']:.1f} / {m['speedup_vs_numpy_out']:.1f} (fresh / out=);"
                    f" ÷ sweep on {threads} threads {m['batch_vs_sweep_per_point']:.2f} /"
                    f" {m['batch_out_vs_sweep_per_point']:.2f}"
                )

    # Per-call overheads from Python.
    d = sinew.Distributor(finger, method="exact")
    tau = np.array([0.5, -0.3, 0.8])
    per_call = {"Distributor.distribute": per_call_us(lambda: d.distribute(tau), args.calls, batches)}
    d_paper = sinew.Distributor(finger, method="paper", iterations=1)
    per_call["Distributor.distribute (paper)"] = per_call_us(lambda: d_paper.distribute(tau), args.calls, batches)
    ctl = sinew.FingerController(finger)
    q = np.zeros(finger.n)
    x = np.zeros(finger.n + 1)
    fs = np.full(finger.n + 1, 2.0 * finger.f_min)
    xd = np.zeros(finger.n + 1)
    qd = np.full(finger.n, 0.1)
    ctl.tick(q, x, fs, xd, q_d=qd)
    per_call["FingerController.tick"] = per_call_us(lambda: ctl.tick(q, x, fs, xd, q_d=qd), args.calls, batches)
    result["per_call"] = per_call
    for k, v in per_call.items():
        log(f"{k}: {v['median_us']:.3f} µs/call")

    targets = []
    for name, m in result["methods"].items():
        targets.append({
            "target": f"{name}: distribute_batch ≥ {TARGET_SPEEDUP_VS_NUMPY:g}× numpy reference",
            "measured": m["speedup_vs_numpy"],
            "met": m["speedup_vs_numpy"] >= TARGET_SPEEDUP_VS_NUMPY,
        })
        targets.append({
            "target": f"{name}: distribute_batch(out=) ≥ {TARGET_SPEEDUP_VS_NUMPY:g}× numpy reference",
            "measured": m["speedup_vs_numpy_out"],
            "met": m["speedup_vs_numpy_out"] >= TARGET_SPEEDUP_VS_NUMPY,
        })
        for key, what in (("batch_vs_sweep_per_point", "distribute_batch"),
                          ("batch_out_vs_sweep_per_point", "distribute_batch(out=)")):
            if key in m:
                targets.append({
                    "target": f"{name}: {what} within {TARGET_RATIO_VS_SWEEP:g}× of sinew sweep per point",
                    "measured": m[key],
                    "met": m[key] <= TARGET_RATIO_VS_SWEEP,
                })
    for k in ("Distributor.distribute", "FingerController.tick"):
        targets.append({
            "target": f"{k} < {TARGET_PER_CALL_US:g} µs per call",
            "measured": per_call[k]["median_us"],
            "met": per_call[k]["median_us"] < TARGET_PER_CALL_US,
        })
    result["targets"] = targets
    result["all_targets_met"] = all(t["met"] for t in targets)
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = None
    result["environment"] = {
        "sinew": sinew.__version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "platform": platform.platform(),
        "cpus": os.cpu_count(),
        "load_average_1min": load,
    }
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
