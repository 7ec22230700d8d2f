#!/usr/bin/env python3
"""Fig. 3 and the coupling, zoomed on each step: the tendon-space against the joint-space law.

`sinew simulate` plots every run of a scenario on its whole time axis, which hides a 0.2 s
transient on an 8 s axis. This script reads the CSVs that `sinew simulate` writes and draws
only the paper's two laws, in windows around each step, one panel per joint and step.

Usage (from the repository root, after `cargo build --release -p sinew-cli`):

    target/release/sinew simulate hands/robonaut2/scenarios/step-response.toml --out out/step-response
    target/release/sinew simulate hands/robonaut2/scenarios/coupling.toml --out out/coupling
    python3 docs/figures/fig3_zoom.py out/step-response out/coupling docs/figures

It writes fig3-zoom.png (step-response) and coupling-zoom.png (needs matplotlib).
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

LAWS = [("tendon_space", "tendon-space law (eq. 18)", "tab:blue"),
        ("joint_space", "joint-space law (eq. 22)", "tab:red")]
JOINTS = ["index_yaw", "index_proximal", "index_medial"]
WINDOW_S = 0.6  # shown after each step
BEFORE_S = 0.05


def read(folder: Path, scenario: str, law: str) -> dict[str, list[float]]:
    path = folder / f"{scenario}-{law}-index.csv"
    with path.open() as fh:
        rows = list(csv.DictReader(fh))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def figure(folder: Path, scenario: str, steps: list[float], out: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = {law: read(folder, scenario, law) for law, _, _ in LAWS}
    fig, axes = plt.subplots(len(JOINTS), len(steps), figsize=(4.2 * len(steps), 2.3 * len(JOINTS)),
                             squeeze=False, sharex="col")
    for col, t0 in enumerate(steps):
        for row, joint in enumerate(JOINTS):
            ax = axes[row][col]
            for law, label, colour in LAWS:
                d = data[law]
                idx = [i for i, t in enumerate(d["t_s"]) if t0 - BEFORE_S <= t <= t0 + WINDOW_S]
                t = [(d["t_s"][i] - t0) * 1e3 for i in idx]
                ax.plot(t, [math.degrees(d[f"q_{joint}_rad"][i]) for i in idx], color=colour,
                        lw=1.2, label=label)
            d = data[LAWS[0][0]]
            idx = [i for i, t in enumerate(d["t_s"]) if t0 - BEFORE_S <= t <= t0 + WINDOW_S]
            ax.plot([(d["t_s"][i] - t0) * 1e3 for i in idx],
                    [math.degrees(d[f"q_d_{joint}_rad"][i]) for i in idx],
                    color="k", lw=0.8, ls="--", label="setpoint")
            ax.set_title(f"{joint.removeprefix('index_')}, step at {t0:g} s", fontsize=9)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
            if col == 0:
                ax.set_ylabel("deg", fontsize=8)
            if row == len(JOINTS) - 1:
                ax.set_xlabel("ms after the step", fontsize=8)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0.04, 1, 0.96))
    fig.savefig(out, dpi=110)


def main() -> int:
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    step, coupling, out = (Path(a) for a in sys.argv[1:])
    figure(step, "step-response", [0.5, 4.5], out / "fig3-zoom.png",
           "Fig. 3: q_d = (0, 45, 90)° and back, Table I gains, the shipped plant")
    figure(coupling, "coupling", [0.5, 3.5], out / "coupling-zoom.png",
           "The coupling: the medial joint steps alone (0 → 60° and back); the others should stay put")
    return 0


if __name__ == "__main__":
    sys.exit(main())
