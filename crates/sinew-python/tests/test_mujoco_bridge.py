"""The MuJoCo bridge (sinew.mujoco): sinew's controllers, tendons and drives on MuJoCo's
joints. Cross-check against sinew's own simulator on the Fig. 3 step of Robonaut-2's index
finger, free in space, conduit friction off in both (docs/mujoco.md)."""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import numpy as np
import pytest

import sinew

mujoco = pytest.importorskip("mujoco")
from sinew.mujoco import Bridge, contact_forces, load_hand_model  # noqa: E402

ROOT = Path(__file__).resolve().parents[3]
SCENARIO = ROOT / "hands" / "robonaut2" / "scenarios" / "step-response.toml"
R2 = ROOT / "hands" / "robonaut2" / "hand.urdf"
RUN = "joint_space_no_friction"


def run_both(seconds: float):
    """q of the index finger per tick: sinew-sim alone, and MuJoCo through the bridge."""
    hand = sinew.Hand.load(R2)
    alone = sinew.ClosedLoop.from_scenario(SCENARIO, RUN)
    bridged = sinew.ClosedLoop.from_scenario(SCENARIO, RUN)
    # The scenario's gravity (the file's default, −g along z); no contacts: the finger is
    # free in space, as in sinew's simulator.
    model, data, bridge = load_hand_model(
        hand, bridged, gravity=(0.0, 0.0, -sinew.units.STANDARD_GRAVITY), collision="none"
    )
    ticks = int(round(seconds / alone.control_period))
    qa = np.empty((ticks, 3))
    qb = np.empty((ticks, 3))
    alpha = np.empty(ticks)
    faults = 0
    for k in range(ticks):
        alone.scenario_setpoints()
        alone.tick()
        qa[k] = alone.q("index")
        bridged.scenario_setpoints()
        bridge.step()
        qb[k] = bridge.q("index")
        cmd = bridge.command("index")
        alpha[k] = cmd.alpha
        faults += cmd.fault is not None
    return qa, qb, alpha, faults, (model, data, bridge)


def test_fig3_step_agrees_with_sinew_sim_within_5_percent_of_the_step() -> None:
    qa, qb, alpha, faults, (model, data, bridge) = run_both(2.0)
    step = np.radians([45.0, 90.0])  # the proximal and medial steps of Fig. 3
    rms = np.sqrt(np.mean((qa[:, 1:] - qb[:, 1:]) ** 2, axis=0))
    assert np.all(rms < 0.05 * step), f"RMS difference {rms} rad vs steps {step} rad"
    # The step happened in both (not two fingers at rest agreeing).
    assert qb[-1, 1] > 0.7 and qb[-1, 2] > 1.4
    assert faults == 0 and np.all((alpha > 0) & (alpha <= 1))
    assert model.opt.timestep == bridge.loop.dt
    # MuJoCo's actuators applied the tensions sinew's tendon model gave (within [0, f_max]).
    applied = bridge.applied_tensions("index")
    f_max = sinew.Hand.load(R2)["index"].f_max
    assert np.all((applied >= 0) & (applied <= f_max + 1e-9))


def test_the_bridge_does_not_accumulate_memory_per_tick() -> None:
    hand = sinew.Hand.load(ROOT / "hands" / "examples" / "planar_2dof.urdf")
    loop = sinew.ClosedLoop(hand)
    _, _, bridge = load_hand_model(hand, loop, collision="none")
    bridge.set_position(0, [0.3, 0.5])
    bridge.step(50)
    tracemalloc.start()
    before = tracemalloc.take_snapshot()
    bridge.step(500)
    after = tracemalloc.take_snapshot()
    tracemalloc.stop()
    grown = sum(s.size_diff for s in after.compare_to(before, "filename"))
    assert grown < 20_000, f"{grown} bytes kept after 500 ticks"
    assert np.all(np.abs(bridge.q(0) - [0.3, 0.5]) < 0.05)


def test_bad_models_and_rates_are_refused() -> None:
    hand = sinew.Hand.load(ROOT / "hands" / "examples" / "planar_2dof.urdf")
    loop = sinew.ClosedLoop(hand)
    model = mujoco.MjModel.from_xml_string(hand.to_mjcf(timestep=2 * loop.dt))
    with pytest.raises(ValueError, match="timestep"):
        Bridge(model, mujoco.MjData(model), hand, loop)
    other = sinew.Hand.load(ROOT / "hands" / "examples" / "thumb_4dof.urdf")
    model = mujoco.MjModel.from_xml_string(other.to_mjcf(timestep=loop.dt))
    with pytest.raises(ValueError, match="not in the MuJoCo model"):
        Bridge(model, mujoco.MjData(model), hand, loop)


def test_contact_forces_of_a_box_on_the_floor() -> None:
    xml = """<mujoco><option timestep="0.001"/><worldbody>
      <geom name="floor" type="plane" size="1 1 0.1"/>
      <body name="box" pos="0 0 0.05"><freejoint/>
        <geom type="box" size="0.05 0.05 0.05" mass="0.2"/></body>
    </worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    for _ in range(500):
        mujoco.mj_step(model, data)
    c = contact_forces(model, data, "box")
    # The floor carries the box's weight: the net contact force on it is m g upward.
    assert c["force"][2] == pytest.approx(0.2 * 9.81, rel=1e-3)
    assert np.all(c["normal"] >= 0) and len(c["bodies"]) == len(c["normal"]) > 0


def test_elastic_bridge_reads_mujocos_drives_and_tendon_forces() -> None:
    """The MuJoCo-native variant: MuJoCo's elastic actuators are the drives (ctrl = x), its
    actuator forces the sensed tensions; the Fig. 3 step reaches its setpoint."""
    from sinew.mujoco import ElasticBridge

    hand = sinew.Hand.load(R2)
    model = mujoco.MjModel.from_xml_string(hand.to_mjcf(actuator="elastic", collision="none"))
    data = mujoco.MjData(model)
    bridge = ElasticBridge(model, data, hand, sinew.HandController(hand, "joint_space"))
    # The start: pre-tensioned along a, so no joint torque (the finger stays put).
    f0 = bridge.tensions("index")
    a = hand["index"].a
    np.testing.assert_allclose(f0 / f0.min(), a / a.min(), rtol=1e-9)
    q_d = [np.zeros(3), np.zeros(3)]
    bridge.step(200, q_d=q_d)
    assert np.all(np.abs(bridge.q("index")) < 0.03)
    q_d[0] = np.radians([0.0, 45.0, 90.0])
    bridge.step(1000, q_d=q_d)
    assert np.all(np.abs(bridge.q("index") - q_d[0]) < 0.02), bridge.q("index")
    assert all(fault is None for _, fault in bridge.commands)
    f = bridge.tensions("index")
    assert np.all(np.isfinite(f)) and np.all((f >= 0) & (f <= hand["index"].f_max + 1e-9))
    # The controller read MuJoCo's forces: its last f_d is within the bounds.
    cmd = bridge.commands[0][0]
    lo, hi = hand["index"].bounds
    assert np.all((cmd.f_d >= lo - 1e-9) & (cmd.f_d <= hi + 1e-9))
    with pytest.raises(ValueError, match="elastic"):
        ideal = mujoco.MjModel.from_xml_string(hand.to_mjcf(actuator="ideal"))
        ElasticBridge(ideal, mujoco.MjData(ideal), hand, sinew.HandController(hand))
