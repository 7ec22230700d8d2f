"""The MJCF export against MuJoCo's own rules (issue 25, hardening, second round).

Hands that a fuzz run found ``check`` and the export accepted but MuJoCo then refused, or that
went non-finite after one MuJoCo step, are either refused at load (the Rust tests in
tests/integration/urdf_hands.rs) or exported so that MuJoCo loads them and steps them: those
are checked here, against the ``mujoco`` package itself. The rules (docs/mujoco.md, "What
MuJoCo refuses"): unit joint axes; inertias near MuJoCo's bounds written as principal axes and
balanced principal moments; massless moving bodies padded with ``PAD_MASS`` and
``PAD_INERTIA``; the arena sized for the contacts the collision geometry can make.

Also the deterministic mutation test, extended to the exporter: every mutant of the shipped
hand files that the loader accepts exports, loads into MuJoCo and steps once with finite
state and no MuJoCo warning."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import sinew

mujoco = pytest.importorskip("mujoco")

ROOT = Path(__file__).resolve().parents[3]
HANDS = sorted((ROOT / "hands").glob("**/*.urdf"))
PLANAR = (ROOT / "hands" / "examples" / "planar_2dof.urdf").read_text(encoding="utf-8")


def step_ok(xml: str, steps: int = 1, ctrl: str = "max") -> "mujoco.MjData":
    """Loads ``xml`` into MuJoCo, steps it with the actuators at the top ("max") or middle of
    their range, and asserts the state is finite and MuJoCo warned of nothing."""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    if m.nu:
        lo, hi = m.actuator_ctrlrange[:, 0], m.actuator_ctrlrange[:, 1]
        limited = m.actuator_ctrllimited.astype(bool)
        d.ctrl[:] = np.where(limited, hi if ctrl == "max" else 0.5 * (lo + hi), 0.0)
    for _ in range(steps):
        mujoco.mj_step(m, d)
    for name in ("qpos", "qvel", "qacc", "act"):
        assert np.all(np.isfinite(getattr(d, name))), name
    warned = {mujoco.mjtWarning(i).name: int(w.number) for i, w in enumerate(d.warning) if w.number}
    assert not warned, warned
    return d


def planar(replace=(), extra: str = "") -> sinew.Hand:
    text = PLANAR
    for old, new in replace:
        assert old in text, old
        text = text.replace(old, new, 1)
    text = text.replace("<sinew:finger", extra + "\n  <sinew:finger", 1)
    return sinew.Hand.from_string(text, "hardening.urdf")


LINK1_INERTIA = '<inertia ixx="4.8e-07" ixy="0" ixz="0" iyy="2.24e-06" iyz="0" izz="2.24e-06"/>'
LINK1_ORIGIN = '<origin xyz="0.02 0 0" rpy="0 0 0"/>\n      <mass value="0.015"/>'


def with_inertia(inertia: str, rpy: str = "0 0 0") -> sinew.Hand:
    return planar(
        [
            (LINK1_INERTIA, inertia),
            (LINK1_ORIGIN, f'<origin xyz="0.02 0 0" rpy="{rpy}"/>\n      <mass value="0.015"/>'),
        ]
    )


ONE_ULP_OVER = float(np.nextafter(2e-6, 1.0))


@pytest.mark.parametrize(
    "inertia, rpy",
    [
        # The triangle inequality broken by one ulp (MuJoCo: "A + B >= C").
        (f'<inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="{ONE_ULP_OVER!r}"/>', "0 0 0"),
        # Met with equality, then rotated by the inertial rpy.
        ('<inertia ixx="1e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="3e-6"/>', "0.3 -0.7 1.1"),
        ('<inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="2e-6"/>', "0.1 0.2 0.3"),
        # A near rod, rotated (MuJoCo: "positive eigenvalues").
        ('<inertia ixx="1e-14" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>', "0.4 0.2 -0.9"),
        ('<inertia ixx="0" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>', "0 1.5707963267948966 0"),
    ],
    ids=["one-ulp-over", "equal-rotated", "equal-rotated-2", "rod-rotated", "zero-moment-rotated"],
)
def test_inertias_at_mujocos_bounds_load_and_step(inertia, rpy):
    hand = with_inertia(inertia, rpy)
    xml = hand.to_mjcf()
    step_ok(xml, steps=10)
    m = mujoco.MjModel.from_xml_string(xml)
    body = m.body("link1")
    # The mass and the trace of the inertia are kept (to rounding).
    assert body.mass[0] == pytest.approx(0.015, rel=1e-12)
    want = sum(float(v) for v in re.findall(r'i(?:xx|yy|zz)="([^"]+)"', inertia))
    if "link `link1` moves but" in xml:  # a zero moment: padded (PAD_INERTIA = 1e-6 each)
        want += 3e-6
    assert body.inertia.sum() == pytest.approx(want, rel=1e-9, abs=1e-20)


def test_a_tiny_axis_loads_and_steps():
    # Length 1e-11 (the loader's test is 1e-12; MuJoCo's "axis too small" is below 1e-7).
    hand = planar([('<axis xyz="0 1 0"/>\n    <limit lower="0"', '<axis xyz="0 1e-11 0"/>\n    <limit lower="0"')])
    xml = hand.to_mjcf()
    m = mujoco.MjModel.from_xml_string(xml)
    assert np.allclose(m.jnt_axis[m.joint("joint2").id], [0, 1, 0])
    step_ok(xml, steps=10)


def test_padded_links_step_at_full_tension():
    # No inertial anywhere: every moving body is padded. 1e-12 kg·m² gave mjWARN_BADQACC.
    text = re.sub(r"<inertial>.*?</inertial>", "", PLANAR, flags=re.S)
    hand = sinew.Hand.from_string(text, "massless.urdf")
    for actuator in ("ideal", "elastic"):
        xml = hand.to_mjcf(actuator)
        assert xml.count("padded with") == 2
        step_ok(xml, steps=200, ctrl="max")


def test_many_overlapping_spheres_load_and_step_with_every_contact():
    # 127 overlapping spheres on the base and 127 on the tip (with the two links' visuals,
    # the loader's most, 256): 16 129 contacts in the first step (the fuzz run's 3 000 are
    # refused at load). MuJoCo's default arena drops most of them.
    sph = '<collision><geometry><sphere radius="0.05"/></geometry></collision>' * 127
    hand = planar(
        [
            ('<link name="base"/>', f'<link name="base">{sph}</link>'),
            ('<link name="tip"/>', f'<link name="tip">{sph}</link>'),
        ]
    )
    xml = hand.to_mjcf()
    assert "<size memory=" in xml
    d = step_ok(xml)
    assert d.ncon >= 127 * 127
    assert d.nefc > 0


def test_refused_at_load_with_a_location():
    # The cases MuJoCo refused or stepped to NaN that are now refused at load.
    cases = [
        ([('<sinew:tendon name="planar_t3">', '<sinew:tendon name="">')], "empty name"),
        ([('<mass value="0.015"/>', '<mass value="1e308"/>')], "1e3 kg"),
        ([('<origin xyz="0.02 0 0" rpy="0 0 0"/>\n      <mass', '<origin xyz="1e308 0 0" rpy="0 0 0"/>\n      <mass')], "1e3 m"),
        ([('lower="-1.2" upper="1.2"', 'lower="-1.2" upper="1e308"')], "1e3"),
    ]
    for replace, word in cases:
        with pytest.raises(sinew.HandError) as e:
            planar(replace)
        assert word in str(e.value)
        assert all(p[1] >= 1 and p[2] >= 1 for p in e.value.problems)
    extra = (
        '<link name="m"/><joint name="jm" type="revolute"><parent link="link2"/><child link="m"/>'
        '<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
        '<mimic joint="{target}" multiplier="{mult}"/></joint>'
    )
    for target, mult, word in [("joint1", "NaN", "plausible"), ("joint1", "1e308", "plausible"), ("jm", "1", "itself")]:
        with pytest.raises(sinew.HandError) as e:
            planar(extra=extra.format(target=target, mult=mult))
        assert word in str(e.value)


# -- the mutation test, extended to the exporter ----------------------------------------------

ODD = ["NaN", "inf", "-inf", "1e308", "-1e308", "1e-308", "5e-324", "0", "-1", "1e-154", "1e3",
       "1e-11", "1e-15", "-1e299", "2", "1e-19"]
NUMBER = re.compile(r"(?<![\w.])-?\d[\d.eE+-]*")


def mutate(text: str, rng: np.random.Generator) -> str:
    kind = int(rng.integers(4))
    if kind == 0:  # one number replaced by an odd value
        spans = [m.span() for m in NUMBER.finditer(text)]
        a, b = spans[int(rng.integers(len(spans)))]
        return text[:a] + ODD[int(rng.integers(len(ODD)))] + text[b:]
    if kind == 1:  # two numbers replaced
        return mutate(mutate(text.replace("\r", ""), rng), rng)
    lines = text.split("\n")
    i = int(rng.integers(len(lines)))
    if kind == 2:  # a line duplicated
        return "\n".join(lines[: i + 1] + lines[i:])
    return "\n".join(lines[:i] + lines[i + 1 :])  # a line deleted


#: Mutants per shipped hand file (7 files: about 10 s in all).
MUTANTS = 400


@pytest.mark.parametrize("path", HANDS, ids=[p.relative_to(ROOT / "hands").as_posix() for p in HANDS])
def test_every_accepted_mutant_exports_loads_and_steps(path):
    text = path.read_text(encoding="utf-8")
    rng = np.random.default_rng(len(text))
    accepted = refused = 0
    failures = []
    for k in range(MUTANTS):
        mutant = mutate(text, rng)
        try:
            hand = sinew.Hand.from_string(mutant, "mutant.urdf")
        except sinew.HandError:
            continue
        accepted += 1
        try:
            for keep in (False, True):
                try:
                    xml = hand.to_mjcf(passive_joints="keep" if keep else "lock")
                except sinew.ModelError as e:
                    # The export's documented refusal of a non-physical inertia (negative
                    # mass, not positive semi-definite, the triangle inequality broken).
                    if "is not physical" in str(e):
                        refused += 1
                        continue
                    raise
                step_ok(xml, ctrl="mid")
        except Exception as e:  # noqa: BLE001 - every failure is reported with its mutant
            diff = [(a, b) for a, b in zip(text.split("\n"), mutant.split("\n")) if a != b][:1]
            failures.append(f"mutant {k}: {type(e).__name__}: {str(e)[:200]} {diff}")
    assert accepted > 0
    assert not failures, "\n".join(failures)
