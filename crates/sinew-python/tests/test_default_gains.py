"""Gains from the hand file alone, Python's side: a finger configured through
``ClosedLoop(..., fingers={name: {...}})`` starts from the same defaults as the loop's own
fingers (``ClosedLoop::for_hand``, the Rust derivation ``sinew_control::default_config``),
with conduit friction on and off, on every shipped hand and on the test finger with strong
conduit friction (where friction changes the derived position integrator's range). The Rust
side (scenario runner, ``for_hand``, the hardware loop) is ``tests/integration/default_gains.rs``."""

from __future__ import annotations

import numpy as np
import pytest

import sinew
from _hands import ROOT, hand_files

STIFF = ROOT / "tests" / "fixtures" / "stiff_conduits_2dof.urdf"
TICKS = 400


def _run(hand: sinew.Hand, friction: bool, fingers=None):
    """Every joint driven 0.4 rad past its upper limit (held there by the limit stop, so the
    position integrator saturates at its range); the joint angles after TICKS ticks."""
    cl = sinew.ClosedLoop(hand, conduit_friction=friction, fingers=fingers)
    for f in hand.fingers.values():
        upper = np.asarray(f.joint_limits)[:, 1]
        cl.set_position(f.name, upper + 0.4)
    cl.tick(TICKS)
    return {name: cl.q(name) for name in hand.finger_names}


@pytest.mark.parametrize("path", hand_files() + [STIFF], ids=lambda p: p.name)
@pytest.mark.parametrize("friction", [True, False], ids=["friction", "frictionless"])
def test_overridden_fingers_start_from_the_loops_defaults(path, friction):
    hand = sinew.Hand.load(path)
    first = hand.finger_names[0]
    base = _run(hand, friction)
    # An empty override, and overrides that leave the derivation alone, change nothing.
    same = _run(hand, friction, {first: {}})
    also = _run(hand, friction, {first: {"law": "joint_space", "mode": "stiffness"}})
    for name in base:
        np.testing.assert_array_equal(same[name], base[name], err_msg=f"{path.name} {name}")
        np.testing.assert_array_equal(also[name], base[name], err_msg=f"{path.name} {name}")


def _loaded(hand: sinew.Hand, friction: bool, fingers=None):
    """The first finger stepped to 30 % of its range against an external torque of 0.3 rad
    times K, so that the position integrator must add more than 0.2 rad to reach the
    target; the joint angles after 1500 ticks."""
    name = hand.finger_names[0]
    f = hand.fingers[name]
    k = sinew.FingerController(f, "joint_space").stiffness
    lo, hi = np.asarray(f.joint_limits).T
    cl = sinew.ClosedLoop(hand, conduit_friction=friction, fingers=fingers)
    cl.set_position(name, lo + 0.3 * (hi - lo))
    cl.set_external_torque(name, -0.3 * k)
    cl.tick(1500)
    return cl.q(name)


def test_friction_sizes_the_overridden_fingers_integrator():
    """On the finger with strong conduits the derived range is wider with friction than
    without (FingerController sees friction); the overridden finger of a frictionless loop
    behaves as the frictionless loop's own (range 0.2 rad), not as one sized with friction
    (the bug this guards against)."""
    hand = sinew.Hand.load(STIFF)
    name = hand.finger_names[0]
    with_friction = sinew.FingerController(hand.fingers[name], "joint_space").position_integrator
    assert with_friction["limit"] > 0.4
    wide = {"position_integrator": {"limit": with_friction["limit"]}}
    narrow = {"position_integrator": {"limit": 0.2}}
    base = _loaded(hand, False)
    np.testing.assert_array_equal(_loaded(hand, False, {name: {}}), base)
    np.testing.assert_array_equal(_loaded(hand, False, {name: narrow}), base)
    # The test can tell the two ranges apart.
    assert not np.array_equal(_loaded(hand, False, {name: wide}), base)
    # With friction, the loop's own and an overridden finger take the wide range.
    np.testing.assert_array_equal(_loaded(hand, True, {name: {}}), _loaded(hand, True))
    np.testing.assert_array_equal(_loaded(hand, True, {name: wide}), _loaded(hand, True))


def test_gain_names_are_one_table():
    """``sinew.GAIN_NAMES`` is the table scenario files use too: each law's gains
    (``FingerController.gains``) are named by it, an unknown gain is refused listing the
    table's names, and the scenario-file keys carry the unit."""
    hand = sinew.Hand.load(STIFF)
    finger = hand.fingers[hand.finger_names[0]]
    laws = ["tendon_space", "joint_space", "tendon_space_pi", "joint_space_pi"]
    for law in laws:
        names = [g[0] for g in sinew.GAIN_NAMES if law in g[3]]
        c = sinew.FingerController(finger, law)
        # The joint-space integrator is off by default, so its two gains are absent.
        assert set(c.gains) <= set(names), (law, c.gains, names)
        assert set(names) - set(c.gains) <= {"integrator_k_i", "integrator_limit"}
        with pytest.raises(sinew.ControlError, match=f"its gains are {', '.join(names)}$"):
            sinew.FingerController(finger, law, gains={"k_x": 1.0})
        # Every name of the table is accepted by its law.
        for g in sinew.GAIN_NAMES:
            if law in g[3]:
                value = [0.5] * finger.n if g[0] in ("k_p", "k_i") and law.startswith("joint") else 0.5
                sinew.FingerController(finger, law, gains={g[0]: value})
    for python, toml, unit, laws_of in sinew.GAIN_NAMES:
        assert toml.startswith(python.replace("windup_joint", "windup"))
        assert unit and laws_of


def test_unknown_names_list_the_accepted_ones():
    hand = sinew.Hand.load(STIFF)
    finger = hand.fingers[hand.finger_names[0]]
    cases = [
        (dict(law="pid"), "unknown tension law: use one of tendon_space, joint_space, tendon_space_pi, joint_space_pi"),
        (dict(mode="wiggle"), "unknown torque mode: use one of stiffness, impedance, torque"),
        (dict(method="simplex"), "unknown distribution method: use one of exact, paper"),
        (dict(gains="made_up"), "unknown gain source: use one of derived, table_i"),
    ]
    for kwargs, message in cases:
        with pytest.raises(sinew.SinewError, match=message):
            sinew.FingerController(finger, **kwargs)
    with pytest.raises(sinew.SimulationError, match="unknown tension gauge side: use one of actuator, finger"):
        sinew.ClosedLoop(hand, tension_gauge="palm")
