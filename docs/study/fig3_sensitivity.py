#!/usr/bin/env python3
"""Fig. 3 and Fig. 4 of the paper against the plant's unknowns: a sensitivity study.

The Robonaut-2 plant in hands/robonaut2/hand.urdf rests on estimates (docs/simulation.md):
the drive, tendon stiffness, conduit friction, link inertias, joint damping, where the
tension gauges sit, how Table I's unprinted units are read, and sinew's taut guard. This
script varies each of them and measures, at every point, the paper's four observations:

* proximal order: the joint-space law settles the proximal step up sooner than the
  tendon-space law (Fig. 3: 1.7 s against 2.2 s);
* medial order: the same for the medial joint (0.97 s against 1.3 s);
* coupling: under a medial step alone, the joint-space law's proximal kick is at most 0.25 of
  the tendon-space law's ("eliminates the coupled transience");
* onset: Fig. 4's saturation begins at a proximal reference torque of 2.24 ± 0.15 in·lb;

and whether every run keeps its tendons taut (no sensed tension below 0.5 f_min, at least 99 %
of the ticks within [0.9 f_min, 1.1 f_max]).

It runs `sinew simulate --json` on copies of the shipped scenarios (step-response.toml with
its two paper laws only, coupling.toml, torque-ramp.toml) against a copy of the hand file in
which only the studied values differ. Two designs:

* one at a time: every level of every factor, the others as shipped, on both gauge sides;
* a random sample (seeded): every factor drawn at once, `--samples N` points;
* a refinement: `--refine N` points around the five points of the first two designs that meet
  all four observations and come closest to the taut targets.

Usage (from the repository root, after `cargo build --release -p sinew-cli`):

    python3 docs/study/fig3_sensitivity.py [--samples N] [--refine N] [--seed S] [--jobs J]
        [--out DIR] [--plot] [--hand FILE]

It writes DIR/points.csv (one row per point: the factors, the observations, the taut
figures) and DIR/summary.json, and with --plot DIR/fig3-sensitivity.png (needs matplotlib).
docs/reproduction.md, "Fig. 3 against the plant's unknowns", reports a run of it.
"""

from __future__ import annotations

import argparse
import concurrent.futures as futures
import csv
import json
import math
import os
import random
import re
import subprocess
import sys
import tempfile
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HAND = ROOT / "hands" / "robonaut2" / "hand.urdf"
SCENARIOS = ROOT / "hands" / "robonaut2" / "scenarios"
IN_LBF = 0.112_984_829_027_616_7  # N·m
FINGER = "index"
PAPER_ONSET_IN_LBF = (2.24, 0.15)
COUPLING_BOUND = 0.25

# The studied factors: name -> (shipped value, one-at-a-time levels, random-sample draw).
# Drive values go through the scenario's [plant] keys, the others through the hand file.
FACTORS: dict[str, tuple[object, list[object], object]] = {
    "actuator_mass_kg": (0.5, [0.1, 0.25, 0.5, 1.0, 2.0, 5.0], ("log", 0.1, 5.0)),
    "actuator_bandwidth_hz": (40.0, [20.0, 40.0, 80.0, 160.0], ("log", 20.0, 160.0)),
    "actuator_integral_hz": (10.0, [0.0, 2.5, 5.0, 10.0, 20.0], ("lin", 0.0, 20.0)),
    "tendon_stiffness_n_per_m": (
        20000.0,
        [5000.0, 10000.0, 20000.0, 40000.0, 80000.0],
        ("log", 5000.0, 80000.0),
    ),
    "conduit_mu": (0.1, [0.0, 0.02, 0.05, 0.1, 0.2], ("lin", 0.0, 0.2)),
    "wrap_rad": (math.pi, [math.pi / 2, math.pi, 2 * math.pi], ("lin", math.pi / 2, 2 * math.pi)),
    "inertia_scale": (1.0, [0.5, 0.75, 1.0, 1.25, 1.5], ("lin", 0.5, 1.5)),
    "joint_damping_scale": (1.0, [0.0, 0.5, 1.0, 2.0, 5.0], ("lin", 0.0, 5.0)),
    "tension_gauge": ("finger", ["finger", "actuator"], ("choice", "finger", "actuator")),
    "table_i_reading": (
        "assumed",
        ["assumed", "joint_gain_per_degree"],
        ("choice", "assumed", "joint_gain_per_degree"),
    ),
    "taut_guard": (True, [True, False], ("choice", True, False)),
}

# Table I's K_p joint entries (rad per N·m under the assumed reading, docs/controllers.md).
# The alternative reading takes the printed 0.05 as degrees per in·lbf.
TABLE_I_KP_JOINT = 0.05  # printed value
DEG = math.pi / 180.0


def shipped() -> dict[str, object]:
    return {k: v[0] for k, v in FACTORS.items()}


# ----------------------------------------------------------------------------------------
# Files for one point


def hand_text(point: dict[str, object], hand: Path = HAND) -> str:
    """The hand file `hand` with this point's tendon, conduit, inertia and damping values on
    the studied finger's links, joints and tendons (inertias and damping as factors of the
    file's own); every other byte as in the file."""
    text = hand.read_text()
    start = text.index(f'<sinew:finger name="{FINGER}"')
    end = text.index("</sinew:finger>", start)
    block = text[start:end]
    block = re.sub(r'stiffness="[^"]*"', f'stiffness="{point["tendon_stiffness_n_per_m"]:.6g}"', block)
    # μ = 0 is the scenario's frictionless conduits ([plant] conduit_friction = false); the
    # file keeps its value then.
    if float(point["conduit_mu"]) > 0.0:
        block = re.sub(
            r'conduit_friction="[^"]*"', f'conduit_friction="{point["conduit_mu"]:.6g}"', block
        )
    block = re.sub(r'wrap_angle="[^"]*"', f'wrap_angle="{point["wrap_rad"]:.6g}"', block)
    text = text[:start] + block + text[end:]

    scale = float(point["inertia_scale"])

    def scale_inertial(m: re.Match[str]) -> str:
        body = m.group(0)
        body = re.sub(
            r'(mass value=")([^"]*)(")',
            lambda v: f"{v.group(1)}{float(v.group(2)) * scale:.6g}{v.group(3)}",
            body,
        )
        return re.sub(
            r'(i(?:xx|yy|zz|xy|xz|yz)=")([^"]*)(")',
            lambda v: f"{v.group(1)}{float(v.group(2)) * scale:.6g}{v.group(3)}",
            body,
        )

    text = re.sub(
        rf'<link name="{FINGER}_[a-z_]*">\s*<inertial>.*?</inertial>',
        scale_inertial,
        text,
        flags=re.S,
    )
    damping = float(point["joint_damping_scale"])
    text = re.sub(
        rf'(<joint name="{FINGER}_[a-z]*" type="revolute">.*?<dynamics damping=")([^"]*)(")',
        lambda v: f"{v.group(1)}{float(v.group(2)) * damping:.6g}{v.group(3)}",
        text,
        flags=re.S,
    )
    return text


def toml_value(v: object) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(type(v))


def toml_text(doc: dict) -> str:
    """A TOML writer for the shapes scenario files use: scalars, inline tables, arrays of
    tables (one level of nesting, as `[[fingers.setpoints]]`)."""
    out: list[str] = []
    tables = {k: v for k, v in doc.items() if isinstance(v, dict)}
    arrays = {k: v for k, v in doc.items() if isinstance(v, list) and v and isinstance(v[0], dict)}
    for k, v in doc.items():
        if k not in tables and k not in arrays:
            out.append(f"{k} = {toml_value(v)}")
    for k, v in tables.items():
        out.append(f"\n[{k}]")
        out.extend(f"{kk} = {toml_value(vv)}" for kk, vv in v.items())
    for k, items in arrays.items():
        for item in items:
            out.append(f"\n[[{k}]]")
            nested = {kk: vv for kk, vv in item.items() if isinstance(vv, list) and vv and isinstance(vv[0], dict)}
            out.extend(f"{kk} = {toml_value(vv)}" for kk, vv in item.items() if kk not in nested)
            for kk, sub in nested.items():
                for s in sub:
                    out.append(f"\n[[{k}.{kk}]]")
                    out.extend(f"{a} = {toml_value(b)}" for a, b in s.items())
    return "\n".join(out) + "\n"


def scenario_text(name: str, point: dict[str, object], runs: list[str]) -> str:
    doc = tomllib.loads((SCENARIOS / f"{name}.toml").read_text())
    doc["hand"] = "hand.urdf"
    doc["plant"] = {
        "conduit_friction": float(point["conduit_mu"]) > 0.0,
        "tension_gauge": point["tension_gauge"],
        "actuator_mass_kg": float(point["actuator_mass_kg"]),
        "actuator_bandwidth_hz": float(point["actuator_bandwidth_hz"]),
        "actuator_integral_hz": float(point["actuator_integral_hz"]),
    }
    new_runs = []
    for controller in runs:
        run: dict[str, object] = {"controller": controller, "taut_guard": bool(point["taut_guard"])}
        if controller == "joint_space" and point["table_i_reading"] == "joint_gain_per_degree":
            # 0.05 deg/(in·lbf) in rad/(N·m).
            run["gains"] = {"k_p_rad_per_nm": [TABLE_I_KP_JOINT * DEG / IN_LBF]}
        new_runs.append(run)
    doc["runs"] = new_runs
    # The studied finger only.
    doc["fingers"] = [f for f in doc["fingers"] if f["name"] == FINGER]
    return toml_text(doc)


# ----------------------------------------------------------------------------------------
# One point


@dataclass
class Result:
    point: dict[str, object]
    figures: dict[str, float | None] = field(default_factory=dict)
    error: str | None = None


def simulate(sinew: Path, folder: Path, name: str) -> dict:
    out = subprocess.run(
        [str(sinew), "simulate", str(folder / f"{name}.toml"), "--json", "--out", str(folder / name)],
        capture_output=True,
        text=True,
        check=False,
    )
    if out.returncode != 0:
        raise RuntimeError(f"{name}: {out.stderr.strip()}")
    return json.loads(out.stdout)


def finger(run: dict) -> dict:
    return next(f for f in run["fingers"] if f["name"] == FINGER)


def joint(step: dict, name: str) -> dict:
    return next(j for j in step["joints"] if j["name"] == f"{FINGER}_{name}")


def taut(run: dict) -> tuple[bool, float, float]:
    f = finger(run)
    ok = (
        f["slack_ticks"] == 0
        and f["tension_min_n"] >= 0.5 * f["f_min_n"]
        and f["tension_in_bounds_fraction"] >= 0.99
    )
    return ok, f["tension_min_n"] / f["f_min_n"], f["tension_in_bounds_fraction"]


def evaluate(sinew: Path, point: dict[str, object], hand: Path = HAND) -> Result:
    res = Result(point)
    with tempfile.TemporaryDirectory(prefix="fig3-") as tmp:
        folder = Path(tmp)
        (folder / "hand.urdf").write_text(hand_text(point, hand))
        for name, runs in (
            ("step-response", ["tendon_space", "joint_space"]),
            ("coupling", ["tendon_space", "joint_space"]),
            ("torque-ramp", ["joint_space"]),
        ):
            (folder / f"{name}.toml").write_text(scenario_text(name, point, runs))
        try:
            step = simulate(sinew, folder, "step-response")
            coupling = simulate(sinew, folder, "coupling")
            ramp = simulate(sinew, folder, "torque-ramp")
        except RuntimeError as e:
            res.error = str(e)
            return res
    fig = res.figures
    ts, js = (finger(r) for r in step["runs"])
    # A settling time is measured around the value a joint settles to, so a joint that barely
    # moves "settles" at once: the orders count only where both laws follow the step
    # (`reached_setpoint`: ending within 10 % of it, sinew_scenario::metrics::REACH_BAND).
    tracked = True
    for j in ("proximal", "medial"):
        for label, f in (("ts", ts), ("js", js)):
            up = joint(f["steps"][1], j)
            fig[f"{j}_settling_{label}_s"] = up["settling_time_s"]
            fig[f"{j}_settling_down_{label}_s"] = joint(f["steps"][2], j)["settling_time_s"]
            fig[f"{j}_error_{label}_rad"] = up["steady_state_error_rad"]
            tracked &= bool(up["reached_setpoint"])
    cts, cjs = (finger(r) for r in coupling["runs"])
    for f in (cts, cjs):
        tracked &= bool(joint(f["steps"][1], "medial")["reached_setpoint"])
    fig["tracked"] = tracked
    fig["kick_ts_rad"] = joint(cts["steps"][1], "proximal")["peak_deviation_rad"]
    fig["kick_js_rad"] = joint(cjs["steps"][1], "proximal")["peak_deviation_rad"]
    fig["kick_down_ts_rad"] = joint(cts["steps"][2], "proximal")["peak_deviation_rad"]
    fig["kick_down_js_rad"] = joint(cjs["steps"][2], "proximal")["peak_deviation_rad"]
    onset = finger(ramp["runs"][0])["scaling_onset"]
    fig["onset_in_lbf"] = onset["reference_torque_nm"] / IN_LBF if onset else None

    def ratio(a: float | None, b: float | None) -> float | None:
        # A run that never settles is slower than any that does.
        if a is None and b is None:
            return None
        if a is None:
            return math.inf
        if b is None:
            return 0.0
        return a / b

    fig["proximal_ratio"] = ratio(fig["proximal_settling_js_s"], fig["proximal_settling_ts_s"])
    fig["medial_ratio"] = ratio(fig["medial_settling_js_s"], fig["medial_settling_ts_s"])
    fig["coupling_ratio"] = ratio(fig["kick_js_rad"], fig["kick_ts_rad"])
    fig["coupling_down_ratio"] = ratio(fig["kick_down_js_rad"], fig["kick_down_ts_rad"])
    tauts = [taut(r) for r in step["runs"] + coupling["runs"] + ramp["runs"]]
    fig["taut"] = all(t[0] for t in tauts)
    fig["lowest_tension_over_f_min"] = min(t[1] for t in tauts)
    fig["lowest_in_band_fraction"] = min(t[2] for t in tauts)
    fig["proximal_order"] = (
        tracked and fig["proximal_ratio"] is not None and fig["proximal_ratio"] < 1.0
    )
    fig["medial_order"] = tracked and fig["medial_ratio"] is not None and fig["medial_ratio"] < 1.0
    fig["coupling_ok"] = (
        tracked and fig["coupling_ratio"] is not None and fig["coupling_ratio"] <= COUPLING_BOUND
    )
    o = fig["onset_in_lbf"]
    fig["onset_ok"] = o is not None and abs(o - PAPER_ONSET_IN_LBF[0]) <= PAPER_ONSET_IN_LBF[1]
    fig["all_four"] = bool(
        fig["proximal_order"] and fig["medial_order"] and fig["coupling_ok"] and fig["onset_ok"]
    )
    fig["all_four_taut"] = fig["all_four"] and fig["taut"]
    return res


# ----------------------------------------------------------------------------------------
# Designs


def one_at_a_time() -> list[dict[str, object]]:
    points: list[dict[str, object]] = []
    seen: set[str] = set()
    for gauge in ("finger", "actuator"):
        for name, (_, levels, _) in FACTORS.items():
            for level in levels:
                p = shipped()
                p["tension_gauge"] = gauge
                p[name] = level
                key = json.dumps(p, sort_keys=True)
                if key not in seen:
                    seen.add(key)
                    p["design"] = "one_at_a_time"
                    p["varied"] = name
                    points.append(p)
    return points


def random_sample(count: int, seed: int) -> list[dict[str, object]]:
    rng = random.Random(seed)
    points = []
    for _ in range(count):
        p: dict[str, object] = {}
        for name, (_, _, draw) in FACTORS.items():
            kind = draw[0]
            if kind == "log":
                p[name] = math.exp(rng.uniform(math.log(draw[1]), math.log(draw[2])))
            elif kind == "lin":
                p[name] = rng.uniform(draw[1], draw[2])
            else:
                p[name] = rng.choice(draw[1:])
        p["design"] = "random"
        p["varied"] = "all"
        points.append(p)
    return points


def taut_score(r: Result) -> float:
    """How close a point comes to the taut targets (≥ 1 when it meets both): the lowest
    tension over 0.5 f_min, and the lowest in-band fraction over 0.99, whichever is worse."""
    f = r.figures
    return min(f["lowest_tension_over_f_min"] / 0.5, f["lowest_in_band_fraction"] / 0.99)


def refine(results: list[Result], count: int, seed: int, centres: int = 5) -> list[dict[str, object]]:
    """Points around the `centres` points that meet all four observations and come closest to
    the taut targets: continuous factors scaled by e^U(−0.3, 0.3) within their ranges, the
    discrete ones kept."""
    rng = random.Random(seed + 1)
    best = sorted(
        (r for r in results if r.error is None and r.figures.get("all_four")),
        key=taut_score,
        reverse=True,
    )[:centres]
    points = []
    for i in range(count if best else 0):
        centre = best[i % len(best)].point
        p: dict[str, object] = {}
        for name, (_, _, draw) in FACTORS.items():
            if draw[0] == "choice":
                p[name] = centre[name]
                continue
            lo, hi = draw[1], draw[2]
            v = float(centre[name])
            v = v * math.exp(rng.uniform(-0.3, 0.3)) if v > 0 else rng.uniform(0, 0.1 * hi)
            p[name] = min(max(v, lo), hi)
        p["design"] = "refine"
        p["varied"] = "all"
        points.append(p)
    return points


COLUMNS_FACTORS = list(FACTORS)
COLUMNS_FIGURES = [
    "proximal_settling_ts_s", "proximal_settling_js_s", "medial_settling_ts_s",
    "medial_settling_js_s", "proximal_settling_down_ts_s", "proximal_settling_down_js_s",
    "medial_settling_down_ts_s", "medial_settling_down_js_s", "proximal_error_ts_rad",
    "proximal_error_js_rad", "medial_error_ts_rad", "medial_error_js_rad", "tracked",
    "kick_ts_rad", "kick_js_rad",
    "kick_down_ts_rad", "kick_down_js_rad", "onset_in_lbf", "proximal_ratio", "medial_ratio",
    "coupling_ratio", "coupling_down_ratio", "lowest_tension_over_f_min",
    "lowest_in_band_fraction", "taut", "proximal_order", "medial_order", "coupling_ok",
    "onset_ok", "all_four", "all_four_taut",
]


def write_csv(path: Path, results: list[Result]) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["design", "varied", *COLUMNS_FACTORS, *COLUMNS_FIGURES, "error"])
        for r in results:
            w.writerow(
                [r.point["design"], r.point["varied"]]
                + [r.point[c] for c in COLUMNS_FACTORS]
                + [r.figures.get(c) for c in COLUMNS_FIGURES]
                + [r.error or ""]
            )


def summarise(results: list[Result]) -> dict:
    def count(rs: list[Result], key: str) -> int:
        return sum(1 for r in rs if r.figures.get(key))

    out: dict[str, object] = {}
    for design in ("one_at_a_time", "random", "refine"):
        rs = [r for r in results if r.point["design"] == design and r.error is None]
        if not rs:
            continue
        out[design] = {
            "points": len(rs),
            "failed": sum(1 for r in results if r.point["design"] == design and r.error),
            **{k: count(rs, k) for k in (
                "taut", "tracked", "proximal_order", "medial_order", "coupling_ok", "onset_ok",
                "all_four", "all_four_taut")},
        }
    ok = [r for r in results if r.error is None]
    # The points closest to all four: fewest observations missed, then the medial margin.
    def misses(r: Result) -> tuple:
        f = r.figures
        return (
            -sum(bool(f[k]) for k in ("proximal_order", "medial_order", "coupling_ok", "onset_ok", "taut")),
            f["medial_ratio"] if f["medial_ratio"] is not None else math.inf,
        )

    best = sorted(ok, key=misses)[:10]
    out["closest"] = [
        {**{k: r.point[k] for k in COLUMNS_FACTORS}, **{k: r.figures[k] for k in COLUMNS_FIGURES}}
        for r in best
    ]
    return out


def plot(path: Path, results: list[Result]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    oat = [r for r in results if r.point["design"] == "one_at_a_time" and r.error is None]
    names = [n for n in FACTORS if n != "tension_gauge"]
    cols = 5
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.8 * rows + 0.9), squeeze=False)
    series = [
        ("proximal_ratio", "proximal: JS / TS settling time", "tab:blue"),
        ("medial_ratio", "medial: JS / TS settling time", "tab:orange"),
        ("coupling_ratio", "coupling: JS / TS proximal kick", "tab:green"),
    ]
    top = 3.0
    for ax, name in zip(axes.flat, names):
        for gauge, ls in (("finger", "-"), ("actuator", "--")):
            # The shipped point lies on every factor's line.
            rs = [
                r for r in oat
                if r.point["tension_gauge"] == gauge
                and all(r.point[k] == FACTORS[k][0] for k in FACTORS if k not in ("tension_gauge", name))
            ]
            levels = FACTORS[name][1]
            xs = list(range(len(levels)))
            for key, _, colour in series:
                ys, marks = [], []
                for lv in levels:
                    match = [r for r in rs if r.point[name] == lv]
                    f = match[0].figures if match else {}
                    v = f.get(key)
                    ys.append(min(v, top) if v is not None else float("nan"))
                    marks.append(f)
                ax.plot(xs, ys, ls, color=colour, lw=1)
                for x, y, f in zip(xs, ys, marks):
                    if not f:
                        continue
                    if not f["tracked"]:
                        ax.plot(x, y, "x", color=colour, ms=5)
                    else:
                        face = colour if f["taut"] else "white"
                        ax.plot(x, y, "o" if gauge == "finger" else "s", ms=4,
                                mfc=face, mec=colour)
            ax.set_xticks(xs)
            ax.set_xticklabels(
                [f"{v:.3g}" if isinstance(v, float) else str(v).replace("joint_gain_per_degree", "per deg")
                 for v in levels],
                fontsize=7,
            )
        ax.axhline(1.0, color="grey", lw=0.8)
        ax.axhline(COUPLING_BOUND, color="tab:green", lw=0.8, ls=":")
        ax.set_ylim(0, top)
        ax.set_title(name, fontsize=9)
        ax.tick_params(labelsize=7)
    for ax in axes[:, 0]:
        ax.set_ylabel("JS / TS (clipped at 3)", fontsize=8)
    for ax in list(axes.flat)[len(names):]:
        ax.axis("off")
    handles = [Line2D([], [], color=c, lw=1.5, label=label) for _, label, c in series]
    handles += [
        Line2D([], [], color="k", ls="-", marker="o", ms=4, label="gauges at the finger (shipped)"),
        Line2D([], [], color="k", ls="--", marker="s", ms=4, label="gauges at the drive"),
        Line2D([], [], color="k", ls="", marker="o", mfc="white", ms=4, label="hollow: a tendon leaves the taut targets"),
        Line2D([], [], color="k", ls="", marker="x", ms=5, label="x: a law does not follow the step"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(
        "Fig. 3 against the plant's unknowns, one factor at a time, the rest as shipped. The paper: "
        "settling ratios below 1 (grey), coupling at most 0.25 (green dotted)",
        fontsize=10,
    )
    fig.tight_layout(rect=(0, 0.09, 1, 0.95))
    fig.savefig(path, dpi=110)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=200, help="random points (default 200)")
    ap.add_argument("--seed", type=int, default=1, help="random sample's seed (default 1)")
    ap.add_argument(
        "--refine", type=int, default=200,
        help="points around the best of the first pass (default 200)",
    )
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="parallel simulations")
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "fig3-sensitivity")
    ap.add_argument("--sinew", type=Path, default=ROOT / "target" / "release" / "sinew")
    ap.add_argument("--plot", action="store_true", help="write fig3-sensitivity.png")
    ap.add_argument(
        "--hand", type=Path, default=HAND,
        help="the hand file to vary (default: the shipped Robonaut-2 file; an older version, "
        "e.g. from `git show REV:hands/robonaut2/hand.urdf`, repeats an earlier study)",
    )
    args = ap.parse_args()
    if args.samples < 0:
        ap.error("--samples must be ≥ 0")
    if args.refine < 0:
        ap.error("--refine must be ≥ 0")
    if not args.hand.exists():
        ap.error(f"--hand: {args.hand} does not exist")
    if not args.sinew.exists():
        ap.error(f"--sinew: {args.sinew} does not exist (cargo build --release -p sinew-cli)")
    args.out.mkdir(parents=True, exist_ok=True)
    results: list[Result] = []

    def run(points: list[dict[str, object]]) -> None:
        with futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            for i, r in enumerate(pool.map(lambda p: evaluate(args.sinew, p, args.hand), points)):
                results.append(r)
                if (i + 1) % 20 == 0:
                    print(f"{i + 1}/{len(points)} points", file=sys.stderr)

    run(one_at_a_time() + random_sample(args.samples, args.seed))
    # The second pass searches around the first pass's best points.
    run(refine(results, args.refine, args.seed))
    write_csv(args.out / "points.csv", results)
    summary = summarise(results)
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2))
    if args.plot:
        plot(args.out / "fig3-sensitivity.png", results)
    print(json.dumps({k: v for k, v in summary.items() if k != "closest"}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
