#!/usr/bin/env python3
"""The worked example of docs/identification.md: a "true" thumb (hands/examples/thumb_4dof.urdf
with every radius and stiffness perturbed, and gauges that read 0.05 N noise and a 0.5 N
bias), excited by `sinew.excite`, simulated, and identified from the nominal file.

Usage (from the repository root, with the sinew Python package and matplotlib installed):

    python3 docs/figures/identification.py docs/figures

Prints the errors before and after, and writes identification-residuals.png: each tendon's
excursion residual along the log with the file's values (left) and with the identified ones
(right; note the scale), and identification-radii.png: every radius's error before and after.
"""

from __future__ import annotations

import re
import sys
import tempfile
from pathlib import Path

import numpy as np

import sinew

ROOT = Path(__file__).resolve().parents[2]
NOMINAL = ROOT / "hands/examples/thumb_4dof.urdf"
FINGER = "thumb"
SEED = 4


def true_copy(text: str, rng: np.random.Generator) -> tuple[str, np.ndarray]:
    """`text` with every radius × U(0.9, 1.1) and each tendon's stiffness 20 kN/m × U(0.7,
    1.3) (the file gives none: 20 kN/m is the documented default); and those stiffnesses."""
    text = re.sub(
        r'radius="([-0-9.e]+)"',
        lambda m: f'radius="{float(m.group(1)) * rng.uniform(0.9, 1.1):.6g}"',
        text,
    )
    stiffness = []

    def add(m: re.Match) -> str:
        k = 20e3 * rng.uniform(0.7, 1.3)
        stiffness.append(k)
        return f'{m.group(1)} stiffness="{k:.0f}"'

    text = re.sub(r'(<sinew:tendon name="[^"]+")', add, text)
    return text, np.round(np.array(stiffness))


def main(out: Path) -> None:
    rng = np.random.default_rng(SEED)
    text, k_true = true_copy(NOMINAL.read_text(), rng)
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        (d / "true.urdf").write_text(text)
        scenario = sinew.excite(d / "true.urdf", FINGER, hand_ref="true.urdf")
        # The gauges of the true hand: 0.05 N noise and a 0.5 N bias (each an ASSUMPTION of
        # this example, not a measured sensor).
        scenario = scenario.replace(
            'gain_defaults = "derived"\n',
            'gain_defaults = "derived"\n\n[plant]\ntension_noise_n = 0.05\ntension_bias_n = 0.5\n',
        )
        (d / "excite.toml").write_text(scenario)
        trace = sinew.simulate(d / "excite.toml").trace(0, FINGER)
        r_true = sinew.Hand.load(d / "true.urdf")[FINGER].R
    r_file = sinew.Hand.load(NOMINAL)[FINGER].R
    id_ = sinew.identify(trace, NOMINAL, FINGER)
    scale = np.abs(r_true).max()
    print(f"log: {trace.t.size} rows, {trace.t[-1]:.1f} s")
    print(f"R error, % of the largest radius: file {100 * np.abs(r_file - r_true).max() / scale:.2f}, "
          f"identified {100 * np.abs(id_.radii - r_true).max() / scale:.3f}")
    print(f"stiffness error, %: file {100 * np.abs(20e3 / k_true - 1).max():.1f}, "
          f"identified {100 * np.abs(id_.stiffness / k_true - 1).max():.2f}")
    offsets = id_.offsets
    truth = np.full(offsets.size, 0.5)
    for u in id_.report["offsets"]["unobservable"]:
        u = np.array(u)
        truth = truth - (truth @ u) * u
    print(f"gauge offsets, observable part (N): identified {np.round(offsets, 3)}, "
          f"truth {np.round(truth, 3)}")
    print("undetermined:", id_.undetermined)
    before_rms = np.sqrt(np.mean(id_.nominal_residuals**2, axis=1))
    after_rms = np.sqrt(np.mean(id_.residuals**2, axis=1))
    for name, b, a in zip(id_.tendons, before_rms, after_rms):
        print(f"  {name}: residual RMS {1e6 * b:.1f} um before, {1e6 * a:.2f} um after")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharex=True)
    for k, name in enumerate(id_.tendons):
        axes[0].plot(trace.t, 1e6 * id_.nominal_residuals[k], lw=0.7, label=name)
        axes[1].plot(trace.t, 1e6 * id_.residuals[k], lw=0.7, label=name)
    axes[0].set_title("with the file's radii and stiffness")
    axes[1].set_title("identified (note the scale)")
    for ax in axes:
        ax.set_xlabel("t (s)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("excursion residual (µm)")
    axes[0].legend(fontsize=8, ncol=2, loc="upper left")
    fig.suptitle(f"{FINGER} of thumb_4dof: x − (c + Rᵀq + f e^(−βw)/k) along the excitation log")
    fig.tight_layout()
    fig.savefig(out / "identification-residuals.png", dpi=110)

    fig, ax = plt.subplots(figsize=(10, 3.8))
    routed = r_file != 0
    labels = [f"{id_.tendons[k]}\n@{id_.joints[i]}" for i, k in zip(*np.nonzero(routed))]
    x = np.arange(len(labels))
    ax.bar(x - 0.2, 1e3 * (r_file - r_true)[routed], 0.4, label="file − truth", color="tab:gray")
    ax.bar(x + 0.2, 1e3 * (id_.radii - r_true)[routed], 0.4, label="identified − truth", color="tab:red")
    ax.set_xticks(x, labels, fontsize=7, rotation=90)
    ax.set_ylabel("radius error (mm)")
    ax.axhline(0, color="k", lw=0.5)
    ax.legend(fontsize=8)
    ax.set_title("every radius of the thumb: the file's error and the identified one")
    fig.tight_layout()
    fig.savefig(out / "identification-radii.png", dpi=110)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("."))
