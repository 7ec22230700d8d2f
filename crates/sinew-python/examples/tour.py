"""A tour of sinew from Python, in the order of docs/python.md: load a hand, look at a
finger's tendon map, sweep a torque grid through the batch distributor and plot the
tensions, then step a closed loop and plot the response.

    python tour.py [HAND] [--finger NAME] [--out DIR]

HAND defaults to the repository's 3-finger example gripper. Writes two PNG files into DIR
(default: the current folder) and prints what it did. Needs matplotlib."""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt
import numpy as np

import sinew

REPO = Path(__file__).resolve().parents[3]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("hand", nargs="?", default=str(REPO / "hands/examples/gripper_3finger.urdf"))
    p.add_argument("--finger", default=None, help="finger to sweep (default: the first)")
    p.add_argument("--out", default=".", help="folder for the PNG files")
    p.add_argument("--seconds", type=float, default=0.6, help="closed-loop run length, s")
    args = p.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    # 1. A hand file, its fingers and one finger's model (eqs. 1-3, 9, 11).
    hand = sinew.Hand.load(args.hand)
    finger = hand[args.finger] if args.finger else hand[0]
    print(f"hand {hand.name}: fingers {hand.finger_names}")
    print(f"finger {finger.name}: joints {finger.joints}, tendons {finger.tendons}")
    print("R (m) =\n", finger.R)
    print(f"balanced: {finger.balanced}, condition number {finger.condition_number:.2f}")
    print(f"bounds {finger.f_min} .. {finger.f_max} N; eq. 9 needs f_max >= "
          f"{finger.required_f_max(finger.f_min):.2f} N")

    # 2. A torque grid on the first joint (the others at zero), distributed in one call.
    dist = sinew.Distributor(finger)  # exact method, the finger's bounds
    tau_max = 1.5 * np.max(np.abs(finger.R[0])) * finger.f_max
    grid = np.zeros((401, finger.n))
    grid[:, 0] = np.linspace(-tau_max, tau_max, 401)
    f, alpha, t = dist.distribute_batch(grid)
    assert np.all((f >= finger.f_min - 1e-9) & (f <= finger.f_max + 1e-9))

    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    for k, name in enumerate(finger.tendons):
        ax1.plot(grid[:, 0], f[:, k], label=name)
    ax1.axhline(finger.f_min, color="k", ls=":", lw=1)
    ax1.axhline(finger.f_max, color="k", ls=":", lw=1)
    ax1.set_ylabel("tension (N)")
    ax1.set_title(f"{hand.name} / {finger.name}: tensions for a torque on {finger.joints[0]}")
    ax1.legend(loc="upper center", ncol=len(finger.tendons))
    ax2.plot(grid[:, 0], alpha, color="C3")
    ax2.set_ylabel("torque scale α")
    ax2.set_xlabel(f"requested torque on {finger.joints[0]} (N·m)")
    ax2.set_ylim(0, 1.05)
    fig.tight_layout()
    sweep_png = out / "python-sweep.png"
    fig.savefig(sweep_png, dpi=110)
    plt.close(fig)
    scaled = np.count_nonzero(alpha < 1)
    print(f"swept {len(grid)} torques: {scaled} scaled (α < 1), lowest α {alpha.min():.3f}; "
          f"wrote {sweep_png}")

    # 3. The whole hand in closed loop: every joint steps to 0.3 rad at 0.1 s.
    loop = sinew.ClosedLoop(hand)  # joint-space law, stiffness mode, derived gains
    targets = {name: np.full(hand[name].n, 0.3) for name in loop.finger_names}
    ticks = int(round(args.seconds / loop.control_period))
    i = loop.finger_index(finger.name)
    t_log = np.empty(ticks)
    q_log = np.empty((ticks, finger.n))
    f_log = np.empty((ticks, finger.n + 1))
    for k in range(ticks):
        if k == int(round(0.1 / loop.control_period)):
            for name, q_d in targets.items():
                loop.set_position(name, q_d)
        loop.tick()
        t_log[k] = loop.time
        q_log[k] = loop.q(i)
        f_log[k] = loop.tensions(i)

    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    for j, name in enumerate(finger.joints):
        ax1.plot(t_log, q_log[:, j], label=f"q {name}")
        ax1.axhline(targets[finger.name][j], color=f"C{j}", ls="--", lw=0.8)
    ax1.set_ylabel("joint angle (rad)")
    ax1.set_title(f"{hand.name} / {finger.name}: step at 0.1 s (dashed: setpoints)")
    ax1.legend(loc="lower right")
    for k, name in enumerate(finger.tendons):
        ax2.plot(t_log, f_log[:, k], label=name)
    ax2.axhline(finger.f_min, color="k", ls=":", lw=1)
    ax2.axhline(finger.f_max, color="k", ls=":", lw=1)
    ax2.set_ylabel("sensed tension (N)")
    ax2.set_xlabel("time (s)")
    ax2.legend(loc="upper right", ncol=len(finger.tendons))
    fig.tight_layout()
    step_png = out / "python-step.png"
    fig.savefig(step_png, dpi=110)
    plt.close(fig)
    err = np.abs(q_log[-1] - targets[finger.name]).max()
    print(f"closed loop {args.seconds} s: final error {err:.4f} rad, tensions "
          f"{f_log[100:].min():.2f} .. {f_log[100:].max():.2f} N; wrote {step_png}")


if __name__ == "__main__":
    main()
