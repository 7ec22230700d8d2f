"""Grasp a cylinder with the 3-digit grasp hand in MuJoCo, under sinew's joint-space law in
stiffness mode (the MuJoCo bridge: sinew's controllers, tendons and drives; MuJoCo's joints
and contacts). The cylinder stands on a support; the support is removed and the cylinder must
stay held.

    python grasp.py [--out DIR] [--no-render]

The palm is vertical (gravity along −y of the palm frame, hands/grasp/README.md), the
cylinder (60 mm across, 50 mm long, 0.1 kg; an assumption) stands on its end on a support,
2 mm in front of the palm. Timeline: at rest until 0.1 s; every joint ramps to the grasp
posture until 0.6 s; the support is removed at 1.0 s; the settling time is the next 0.5 s;
then the cylinder's motion is measured over 2 s (1.5 to 3.5 s). Writes plots, a JSON summary
and (when MuJoCo's offscreen renderer works) a rendered image into DIR, and prints the
summary. Needs mujoco and matplotlib."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering without a display

import numpy as np

import sinew
from sinew.mujoco import Bridge, contact_forces

REPO = Path(__file__).resolve().parents[3]
HAND = REPO / "hands" / "grasp" / "hand.urdf"

#: The grasp posture, rad: the proximal phalanges touch the cylinder at an MCP angle of about
#: 0.21 rad, so this posture lies past contact and the stiffness law squeezes (K (q_d − q));
#: the outer joints flex little, so that the fingertips do not meet the thumb above the object.
POSTURE = {"index": [0.6, 0.4, 0.3], "middle": [0.6, 0.4, 0.3], "thumb": [0.6, 0.4]}
RAMP = (0.1, 0.6)
RELEASE = 1.0
SETTLE = 0.5
HOLD = 2.0
RADIUS = 0.030
HALF_LENGTH = 0.025
MASS = 0.1
GAP = 0.002
#: The rendered view: distance (m), azimuth and elevation (deg) of MuJoCo's free camera.
CAMERA = (0.22, 90.0, -60.0)


def scene(hand: sinew.Hand, dt: float) -> str:
    """The hand's MJCF with the cylinder (free), its support and a light, palm vertical."""
    g = sinew.units.STANDARD_GRAVITY
    xml = hand.to_mjcf(timestep=dt, gravity=(0.0, -g, 0.0))
    # Elliptic friction cones and a high impratio: MuJoCo's default pyramidal cones let a
    # held object creep (docs/mujoco.md).
    xml = xml.replace("<option ", '<option cone="elliptic" impratio="10" ', 1)
    z = GAP + RADIUS
    # The exporter turns MuJoCo's inertia-from-geometry off: the object's inertia is given
    # (a solid cylinder, axis along y).
    i_axis = 0.5 * MASS * RADIUS**2
    i_perp = MASS * (3 * RADIUS**2 + (2 * HALF_LENGTH) ** 2) / 12
    extra = f"""
    <light name="key" pos="0.1 0.3 0.3" dir="-0.3 -0.7 -0.6" directional="true" diffuse="0.8 0.8 0.8"/>
    <light name="fill" pos="-0.2 0.1 0.3" dir="0.5 -0.2 -0.8" directional="true" diffuse="0.4 0.4 0.4"/>
    <body name="object" pos="0 0 {z}">
      <freejoint name="object"/>
      <inertial pos="0 0 0" mass="{MASS}" diaginertia="{i_perp} {i_axis} {i_perp}"/>
      <geom name="object" type="cylinder" size="{RADIUS} {HALF_LENGTH}"
            quat="0.7071067811865476 0.7071067811865476 0 0"
            friction="1 0.005 0.0001" rgba="0.3 0.75 0.35 1"/>
    </body>
    <geom name="support" type="box" pos="0 {-(HALF_LENGTH + 0.005)} {z}"
          size="0.024 0.005 0.022" rgba="0.4 0.4 0.45 1"/>
  </worldbody>"""
    return xml.replace("  </worldbody>", extra, 1)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="out/grasp", help="folder for plots, summary and image")
    p.add_argument("--no-render", action="store_true", help="skip the rendered image")
    args = p.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    import mujoco

    hand = sinew.Hand.load(HAND)
    loop = sinew.ClosedLoop(hand, "joint_space", conduit_friction=True)
    model = mujoco.MjModel.from_xml_string(scene(hand, loop.dt))
    data = mujoco.MjData(model)
    bridge = Bridge(model, data, hand, loop)
    obj = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
    support = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "support")
    def body_of(joint: str) -> str:
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
        return model.body(model.jnt_bodyid[jid]).name

    # The bodies (links) of each digit, to sort the object's contacts by digit.
    digit_bodies = {n: {body_of(j) for j in hand[n].joints} for n in loop.finger_names}

    period = loop.control_period
    ticks = int(round((RELEASE + SETTLE + HOLD) / period))
    names = loop.finger_names
    t = np.empty(ticks)
    pos = np.empty((ticks, 3))
    q = {n: np.empty((ticks, hand[n].n)) for n in names}
    f = {n: np.empty((ticks, hand[n].n + 1)) for n in names}
    alpha = {n: np.empty(ticks) for n in names}
    normal = {n: np.empty(ticks) for n in names}
    net = np.empty((ticks, 3))
    internal = np.empty(ticks)
    faults = 0
    start = {n: np.asarray(loop.q(n)) for n in names}
    for k in range(ticks):
        now = loop.time
        s = np.clip((now - RAMP[0]) / (RAMP[1] - RAMP[0]), 0.0, 1.0)
        for n in names:
            bridge.set_position(n, start[n] + s * (np.asarray(POSTURE[n]) - start[n]))
        if abs(now - RELEASE) < 0.5 * period:
            # The support goes: no more contacts, and drawn faintly in the image.
            model.geom_contype[support] = 0
            model.geom_conaffinity[support] = 0
            model.geom_rgba[support, 3] = 0.15
        bridge.step()
        t[k] = loop.time
        pos[k] = data.xpos[obj]
        c = contact_forces(model, data, "object")
        for n in names:
            mask = np.array([b in digit_bodies[n] for b in c["bodies"]], dtype=bool)
            normal[n][k] = c["normal"][mask].sum() if mask.any() else 0.0
        fc = c["forces"]
        net[k] = c["force"]
        # Internal (squeeze) force: what the contact forces cancel among themselves.
        internal[k] = 0.5 * (np.linalg.norm(fc, axis=1).sum() - np.linalg.norm(net[k]))
        for n in names:
            q[n][k] = bridge.q(n)
            f[n][k] = bridge.tensions(n)
            cmd = bridge.command(n)
            alpha[n][k] = cmd.alpha
            faults += cmd.fault is not None

    held_from = np.searchsorted(t, RELEASE + SETTLE)
    moved = np.linalg.norm(pos[held_from:] - pos[held_from], axis=1).max()
    after = slice(int(round(0.05 / period)), None)
    summary = {
        "scenario": "grasp a cylinder, support removed at 1.0 s (MuJoCo bridge)",
        "hand": "hands/grasp/hand.urdf",
        "law": "joint_space",
        "mode": "stiffness",
        "object": {"shape": "cylinder", "diameter_m": 2 * RADIUS, "length_m": 2 * HALF_LENGTH,
                   "mass_kg": MASS},
        "release_s": RELEASE,
        "settling_s": SETTLE,
        "hold_window_s": [RELEASE + SETTLE, RELEASE + SETTLE + HOLD],
        "object_motion_in_hold_window_m": float(moved),
        "held": bool(moved < 0.005),
        "object_drop_during_settling_m": float(
            np.linalg.norm(pos[held_from] - pos[np.searchsorted(t, RELEASE)])
        ),
        "faults": int(faults),
        "fingers": {
            n: {
                "tension_min_n": float(f[n][after].min()),
                "tension_max_n": float(f[n][after].max()),
                "tension_min_in_hold_window_n": float(f[n][held_from:].min()),
                "tension_max_in_hold_window_n": float(f[n][held_from:].max()),
                "tension_min_at_s": float(t[after][np.argmin(f[n][after].min(axis=1))]),
                "f_min_n": hand[n].f_min,
                "f_max_n": hand[n].f_max,
                "tension_in_bounds_fraction": float(
                    np.mean(
                        np.all(
                            (f[n][after] >= 0.9 * hand[n].f_min)
                            & (f[n][after] <= 1.1 * hand[n].f_max),
                            axis=1,
                        )
                    )
                ),
                "alpha_min": float(alpha[n].min()),
                "final_q_rad": q[n][-1].tolist(),
                "contact_normal_force_end_n": float(normal[n][-1]),
            }
            for n in names
        },
        "net_contact_force_end_n": net[-1].tolist(),
        "object_weight_n": MASS * sinew.units.STANDARD_GRAVITY,
        "internal_force_end_n": float(internal[-1]),
    }

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(8, 10))
    ax = axes[0]
    ax.plot(t, 1000 * (pos[:, 1] - pos[0, 1]), label="y (gravity along −y)")
    ax.plot(t, 1000 * (pos[:, 0] - pos[0, 0]), label="x")
    ax.plot(t, 1000 * (pos[:, 2] - pos[0, 2]), label="z")
    ax.axvline(RELEASE, color="k", ls=":", lw=1)
    ax.axvspan(RELEASE + SETTLE, RELEASE + SETTLE + HOLD, color="g", alpha=0.08)
    ax.set_ylabel("object displacement (mm)")
    ax.set_title("grasp hand in MuJoCo: support removed at 1.0 s (dotted); hold window shaded")
    ax.legend(loc="lower left")
    ax = axes[1]
    for n in names:
        for j, jn in enumerate(hand[n].joints):
            ax.plot(t, q[n][:, j], label=jn)
    ax.set_ylabel("joint angle (rad)")
    ax.legend(loc="lower right", ncol=3, fontsize=7)
    ax = axes[2]
    for n in names:
        for k2, tn in enumerate(hand[n].tendons):
            ax.plot(t, f[n][:, k2], lw=0.8, label=tn)
    for n in names[:1] + names[2:]:
        ax.axhline(hand[n].f_min, color="k", ls=":", lw=0.8)
        ax.axhline(hand[n].f_max, color="k", ls="--", lw=0.8)
    ax.set_ylabel("sensed tension (N)")
    ax.legend(loc="upper right", ncol=4, fontsize=6)
    ax = axes[3]
    for n in names:
        ax.plot(t, normal[n], label=f"{n}: normal contact force")
    ax.plot(t, internal, "k--", label="internal (squeeze) force")
    ax.plot(t, np.linalg.norm(net, axis=1), "k:", label="|net contact force| (weight: "
            f"{MASS * sinew.units.STANDARD_GRAVITY:.2f} N)")
    ax.set_ylabel("force on the object (N)")
    ax.set_xlabel("time (s)")
    ax.legend(loc="upper left", fontsize=7)
    fig.tight_layout()
    plot = out / "grasp.png"
    fig.savefig(plot, dpi=100)
    plt.close(fig)
    summary["plot"] = plot.name

    if not args.no_render:
        try:
            renderer = mujoco.Renderer(model, 480, 640)
            cam = mujoco.MjvCamera()
            cam.lookat[:] = [0.0, 0.0, 0.035]
            cam.distance = CAMERA[0]
            cam.azimuth = CAMERA[1]
            cam.elevation = CAMERA[2]
            renderer.update_scene(data, camera=cam)
            image = renderer.render()
            png = out / "grasp-render.png"
            plt.imsave(png, image)
            summary["render"] = png.name
        except Exception as e:  # the renderer needs an OpenGL context (EGL here)
            summary["render"] = None
            summary["render_error"] = f"{type(e).__name__}: {e}"

    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(json.dumps(summary, indent=2))
    return 0 if summary["held"] else 1


if __name__ == "__main__":
    sys.exit(main())
