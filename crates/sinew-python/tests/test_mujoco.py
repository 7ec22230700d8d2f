"""``Hand.to_mjcf`` against MuJoCo itself: every hand file exports and loads; for every
finger MuJoCo's mass matrix, bias forces, actuator forces and tendon lengths are sinew's.

Conventions checked (docs/mujoco.md): sinew tendon k is a ``<fixed>`` tendon with coef
R[i][k] on finger joint i, so ``ten_length`` = Rᵀ q (the length taken in, growing as the
tendon is pulled in); its actuator has gear 1 and a force in [0, f_max], so a tension f gives
``qfrc_actuator`` = R f. A tendon through guide sites (a posture-dependent finger) is a
``<spatial>`` tendon: ``ten_length`` is its path length l(q) and its actuator has gear −1, so
``qfrc_actuator`` = R(q) f still (``test_guided.py`` checks those in detail). Mimic joints are MuJoCo joints tied by equality constraints; sinew's
matrices are in the finger's actuated coordinates, so MuJoCo's are projected with the
coupling G (q_full = G q + o): M = Gᵀ M_mj G, h = Gᵀ h_mj. Passive joints are locked by
default (no MuJoCo dof); with ``passive_joints="keep"`` they are MuJoCo joints, held here at
the angle the simulator locks them at.

The hand files are read here with xml.etree (mimic couplings, limits, tendon stiffness and
damping), independently of the exporter."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np
import pytest

import sinew

mujoco = pytest.importorskip("mujoco")

SINEW_NS = "{urn:sinew:tendon:1}"
#: Tolerances of the issue: relative, 1e-9.
REL = 1e-9
#: The exporter's defaults for tendons without stiffness / damping (= the simulator's).
DEFAULT_STIFFNESS = 20_000.0
DEFAULT_DAMPING = 5.0
GRAVITY = np.array([0.0, 0.0, -9.80665])
#: Random configurations per finger.
SAMPLES = 5


@dataclass
class UrdfJoint:
    name: str
    kind: str
    limits: Optional[Tuple[float, float]]
    mimic: Optional[Tuple[str, float, float]]  # (master, multiplier, offset)


@dataclass
class FileTendon:
    name: str
    stiffness: Optional[float]
    damping: Optional[float]
    #: Whether it runs through guide sites (a <spatial> tendon in the export).
    sites: bool = False


def read_urdf(path: Path) -> Tuple[Dict[str, UrdfJoint], Dict[str, List[FileTendon]]]:
    """The URDF joints by name, and each finger's tendons with their optional parameters."""
    root = ET.parse(path).getroot()
    joints = {}
    for j in root.findall("joint"):
        lim = j.find("limit")
        limits = None
        if lim is not None and "lower" in lim.attrib and "upper" in lim.attrib:
            lo, hi = float(lim.get("lower")), float(lim.get("upper"))
            if math.isfinite(lo) and math.isfinite(hi) and lo < hi:
                limits = (lo, hi)
        m = j.find("mimic")
        mimic = None
        if m is not None:
            mimic = (m.get("joint"), float(m.get("multiplier", "1")), float(m.get("offset", "0")))
        joints[j.get("name")] = UrdfJoint(j.get("name"), j.get("type"), limits, mimic)
    tendons = {}
    for f in root.findall(f"{SINEW_NS}finger"):
        opt = lambda t, a: None if t.get(a) is None else float(t.get(a))  # noqa: E731
        tendons[f.get("name")] = [
            FileTendon(
                t.get("name"),
                opt(t, "stiffness"),
                opt(t, "damping"),
                t.find(f"{SINEW_NS}site") is not None,
            )
            for t in f.findall(f"{SINEW_NS}tendon")
        ]
    return joints, tendons


def mimic_coupling(joints: Dict[str, UrdfJoint], actuated: List[str]) -> Dict[str, Tuple[int, float, float]]:
    """The finger's mimic joints: name → (master index in ``actuated``, multiplier, offset),
    composed through chains of mimics (q_j = a q_master + b)."""
    out = {}
    for name, j in joints.items():
        if j.mimic is None or name in actuated:
            continue
        a, b, cur, hops = 1.0, 0.0, j, 0
        while cur.mimic is not None and hops <= len(joints):
            master, mult, off = cur.mimic
            b += a * off
            a *= mult
            if master in actuated:
                out[name] = (actuated.index(master), a, b)
                break
            if master not in joints:
                break
            cur, hops = joints[master], hops + 1
    return out


def lock_value(j: UrdfJoint) -> float:
    return min(max(0.0, j.limits[0]), j.limits[1]) if j.limits else 0.0


class Exported:
    """A hand, its export loaded into MuJoCo, and the index maps the checks need."""

    def __init__(self, path: Path, **options):
        self.path = path
        self.hand = sinew.Hand.load(path)
        self.xml = self.hand.to_mjcf(**options)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        self.joints, self.tendons = read_urdf(path)

    def dof(self, joint: str) -> int:
        return int(self.model.joint(joint).dofadr[0])

    def qadr(self, joint: str) -> int:
        return int(self.model.joint(joint).qposadr[0])

    def coupling(self, finger: sinew.Finger) -> Tuple[np.ndarray, np.ndarray, Dict]:
        """G (nv × n) and o (nv): MuJoCo's dofs of the finger's chain from its actuated q."""
        nv, n = self.model.nv, finger.n
        G, o = np.zeros((nv, n)), np.zeros(nv)
        for i, name in enumerate(finger.joints):
            G[self.dof(name), i] = 1.0
        mimics = mimic_coupling(self.joints, finger.joints)
        for name, (m, a, b) in mimics.items():
            G[self.dof(name), m] = a
            o[self.dof(name)] = b
        return G, o, mimics

    def set_state(self, finger, q, q_dot=None, keep_passive=False) -> None:
        """qpos: every hinge at 0 but the finger's chain at q (mimics coupled) and, with
        ``keep_passive``, passive joints at their lock angle; qvel likewise from q_dot."""
        d = self.data
        d.qpos[:] = 0.0
        d.qvel[:] = 0.0
        if keep_passive:
            for name, j in self.joints.items():
                jid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, name)
                if jid >= 0 and j.kind in ("revolute", "continuous", "prismatic"):
                    d.qpos[self.qadr(name)] = lock_value(j)
        G, _, mimics = self.coupling(finger)
        q_dot = np.zeros(finger.n) if q_dot is None else q_dot
        for i, name in enumerate(finger.joints):
            d.qpos[self.qadr(name)] = q[i]
        for name, (i, a, b) in mimics.items():
            d.qpos[self.qadr(name)] = a * q[i] + b
        d.qvel[:] = G @ q_dot

    def random_q(self, finger, rng) -> np.ndarray:
        q = []
        for name in finger.joints:
            lim = self.joints[name].limits or (-math.pi, math.pi)
            q.append(rng.uniform(*lim))
        return np.array(q)


def full_mass_matrix(m, d) -> np.ndarray:
    """``mj_fullM``: (m, dst, d.qM) up to MuJoCo 3, (m, d, dst) from MuJoCo 4."""
    M = np.zeros((m.nv, m.nv))
    if hasattr(d, "qM"):
        mujoco.mj_fullM(m, M, d.qM)
    else:
        mujoco.mj_fullM(m, d, M)
    return M


def rel(got: np.ndarray, want: np.ndarray) -> float:
    """Largest deviation relative to the largest entry of ``want``."""
    scale = np.max(np.abs(want))
    return float(np.max(np.abs(got - want)) / scale) if scale > 0 else float(np.max(np.abs(got)))


# Largest measured deviations, printed at the end of the session by the last test below.
WORST: Dict[str, float] = {}


def note(key: str, value: float) -> None:
    WORST[key] = max(WORST.get(key, 0.0), value)


@pytest.mark.parametrize("actuator", ["ideal", "elastic"])
@pytest.mark.parametrize("passive", ["lock", "keep"])
def test_every_hand_exports_and_loads(repo, hand_file, actuator, passive):
    ex = Exported(repo / hand_file, actuator=actuator, passive_joints=passive)
    m, hand = ex.model, ex.hand
    assert m.ntendon == sum(f.n + 1 for f in hand)
    assert m.nu == m.ntendon
    # One dof per finger joint and per mimic joint of a finger (plus kept passive joints).
    driven = set()
    for f in hand:
        driven |= set(f.joints) | set(mimic_coupling(ex.joints, f.joints))
    passive_joints = {n for n, j in ex.joints.items() if j.kind != "fixed" and n not in driven}
    assert m.nv == len(driven) + (len(passive_joints) if passive == "keep" else 0)
    assert m.neq == len([n for n in driven if ex.joints[n].mimic is not None])
    # The URDF inertials are the only masses: geoms add none.
    assert m.opt.timestep == 1e-4
    for f in hand:
        for k, t in enumerate(f.tendons):
            a = m.actuator(t)
            assert a.trntype[0] == mujoco.mjtTrn.mjTRN_TENDON
            assert a.trnid[0] == m.tendon(t).id
            spatial = ex.tendons[f.name][k].sites
            assert a.gear[0] == (-1.0 if spatial else 1.0)
            assert a.forcelimited[0] and list(a.forcerange) == [0.0, f.f_max]
            if actuator == "ideal":
                assert a.ctrllimited[0] and list(a.ctrlrange) == [0.0, f.f_max]
    mujoco.mj_step(ex.model, ex.data)
    assert np.all(np.isfinite(ex.data.qpos))


def test_there_are_mimic_joints_and_locked_branches_to_test(repo):
    # The checks below would be vacuous for the coupling and the locking without these.
    r2 = Exported(repo / "hands/robonaut2/hand.urdf")
    assert r2.model.neq >= 1
    grip = Exported(repo / "hands/examples/gripper_3finger.urdf")
    assert "hook_nail_joint" in grip.joints
    assert mujoco.mj_name2id(grip.model, mujoco.mjtObj.mjOBJ_JOINT, "hook_nail_joint") == -1
    kept = Exported(repo / "hands/examples/gripper_3finger.urdf", passive_joints="keep")
    assert mujoco.mj_name2id(kept.model, mujoco.mjtObj.mjOBJ_JOINT, "hook_nail_joint") >= 0


@pytest.mark.parametrize("passive", ["lock", "keep"])
def test_mass_matrix_and_bias_are_sinews(repo, hand_file, passive):
    ex = Exported(repo / hand_file, passive_joints=passive)
    m, d = ex.model, ex.data
    rng = np.random.default_rng(20261216)
    driven = sum(ex.coupling(f)[0].sum(axis=1, keepdims=True) != 0 for f in ex.hand)
    for f in ex.hand:
        G, _, mimics = ex.coupling(f)
        for _ in range(SAMPLES):
            q = ex.random_q(f, rng)
            q_dot = rng.uniform(-2.0, 2.0, f.n)
            ex.set_state(f, q, q_dot, keep_passive=passive == "keep")
            mujoco.mj_forward(m, d)
            M_full = full_mass_matrix(m, d)
            # The configuration satisfies the exported mimic equalities (named after the
            # mimic joint): their residuals vanish.
            rows = d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
            for name in mimics:
                mine = rows & (d.efc_id == m.equality(name).id)
                assert mine.sum() == 1
                res = float(np.abs(d.efc_pos[mine]).max())
                note("mimic equality residual (rad)", res)
                assert res <= 1e-12, f"{name}: {res}"
            M_mj = G.T @ M_full @ G
            M_sinew = ex.hand.mass_matrix(f.name, q)
            err = rel(M_mj, M_sinew)
            note("mass matrix (relative)", err)
            assert err <= REL, f"{hand_file} {f.name} q={q}: M {M_mj} vs {M_sinew}"
            # The finger's dofs couple to no other finger's (fingers share only the fixed
            # palm; a kept passive joint on the finger does couple).
            chain = np.any(G != 0, axis=1)
            others = np.any(driven != 0, axis=1) & ~chain
            assert np.all(M_full[np.ix_(chain, others)] == 0.0)
            h_mj = G.T @ d.qfrc_bias
            h_sinew = ex.hand.bias(f.name, q, q_dot, gravity=tuple(GRAVITY))
            err = rel(h_mj, h_sinew)
            note("bias, gravity + Coriolis (relative)", err)
            assert err <= REL, f"{hand_file} {f.name} q={q}: h {h_mj} vs {h_sinew}"
            # Gravity alone.
            d.qvel[:] = 0.0
            mujoco.mj_forward(m, d)
            g_sinew = ex.hand.bias(f.name, q, gravity=tuple(GRAVITY))
            err = rel(G.T @ d.qfrc_bias, g_sinew)
            note("gravity torques (relative)", err)
            assert err <= REL


def test_tensions_give_r_f_and_lengths_change_by_rt_dq(repo, hand_file):
    ex = Exported(repo / hand_file, actuator="ideal")
    m, d = ex.model, ex.data
    rng = np.random.default_rng(7)
    for f in ex.hand:
        G, _, mimics = ex.coupling(f)
        acts = [m.actuator(t).id for t in f.tendons]
        tens = [m.tendon(t).id for t in f.tendons]
        dofs = [ex.dof(j) for j in f.joints]
        spatial = np.array([t.sites for t in ex.tendons[f.name]])
        gear = np.where(spatial, -1.0, 1.0)

        def length(q):
            # Fixed tendons: the excursion R⁰ᵀ q; spatial ones: the site path l(q).
            return np.where(spatial, f.tendon_lengths(q), f.R_at(q).T @ q)

        for _ in range(SAMPLES):
            q = ex.random_q(f, rng)
            R = f.R_at(q)
            ex.set_state(f, q)
            tension = rng.uniform(0.0, f.f_max, f.n + 1)
            d.ctrl[:] = 0.0
            d.ctrl[acts] = tension
            mujoco.mj_forward(m, d)
            tau = R @ tension
            if spatial.any():
                # A spatial tendon's sites may ride on mimic joints' links: MuJoCo then pulls on
                # those dofs too, and sinew's R(q) is the pull projected on the finger's
                # coordinates, Gᵀ qfrc_actuator. Nothing outside the finger's chain.
                err = rel(G.T @ d.qfrc_actuator, tau)
                chain = np.any(G != 0.0, axis=1)
                assert np.all(d.qfrc_actuator[~chain] == 0.0)
            else:
                err = rel(d.qfrc_actuator[dofs], tau)
                # Nothing on the mimic dofs or anywhere else: tendons route over R's joints only.
                rest = np.ones(m.nv, bool)
                rest[dofs] = False
                assert np.all(d.qfrc_actuator[rest] == 0.0)
            note("qfrc_actuator vs R f (relative)", err)
            assert err <= REL, f"{hand_file} {f.name}: {d.qfrc_actuator[dofs]} vs {tau}"
            # The fixed tendons' "length" is the excursion Rᵀ q, and it changes by Rᵀ δq; a
            # spatial tendon's is its path length l(q).
            L0 = d.ten_length[tens].copy()
            err = rel(L0, length(q))
            note("ten_length vs R^T q (relative)", err)
            assert err <= REL
            dq = rng.uniform(-0.05, 0.05, f.n)
            ex.set_state(f, q + dq)
            mujoco.mj_forward(m, d)
            if not spatial.all():
                err = rel((d.ten_length[tens] - L0)[~spatial], (R.T @ dq)[~spatial])
                note("ten_length change vs R^T dq (relative)", err)
                assert err <= REL
            assert rel(d.ten_length[tens], length(q + dq)) <= REL
            # ... and the actuator length is the tendon's (gear 1; -1 for spatial tendons).
            assert np.allclose(d.actuator_length[acts], gear * d.ten_length[tens], rtol=0, atol=1e-15)
        # Pull-only: a negative command is no tension, one above f_max is f_max.
        d.ctrl[acts] = [-10.0] + [2.0 * f.f_max] * f.n
        mujoco.mj_forward(m, d)
        assert d.actuator_force[acts[0]] == 0.0
        assert np.all(d.actuator_force[acts[1:]] == f.f_max)
        # Pulling one tendon alone turns the joints the way its column of R says.
        d.ctrl[:] = 0.0
        d.ctrl[acts[0]] = 1.0
        mujoco.mj_forward(m, d)
        assert np.allclose(G.T @ d.qfrc_actuator, f.R_at(q + dq)[:, 0], rtol=1e-12, atol=1e-15)
        assert mimics is not None


def test_elastic_actuators_are_a_servo_in_series_with_the_tendon(repo, hand_file):
    ex = Exported(repo / hand_file, actuator="elastic")
    m, d = ex.model, ex.data
    rng = np.random.default_rng(11)
    for f in ex.hand:
        acts = [m.actuator(t).id for t in f.tendons]
        dofs = [ex.dof(j) for j in f.joints]
        spatial = np.array([t.sites for t in ex.tendons[f.name]])
        l0 = f.tendon_lengths(np.zeros(f.n))
        ks = np.array([t.stiffness if t.stiffness is not None else DEFAULT_STIFFNESS for t in ex.tendons[f.name]])
        cs = np.array([t.damping if t.damping is not None else DEFAULT_DAMPING for t in ex.tendons[f.name]])
        assert np.all(m.actuator_gainprm[acts, 0] == ks)
        for _ in range(SAMPLES):
            q = ex.random_q(f, rng)
            q_dot = rng.uniform(-1.0, 1.0, f.n)
            ex.set_state(f, q, q_dot)
            # The excursion e = R⁰ᵀ q − (l(q) − l(0)) (R⁰ᵀ q alone for a fixed tendon), ė = R(q)ᵀ q̇.
            R = f.R_at(q)
            e = np.where(spatial, l0 - f.tendon_lengths(q), R.T @ q)
            e_dot = R.T @ q_dot
            # Drive positions from slack to beyond f_max.
            x = e + rng.uniform(-0.5, 1.5, f.n + 1) * f.f_max / ks
            d.ctrl[:] = 0.0
            d.ctrl[acts] = x
            mujoco.mj_forward(m, d)
            want = np.clip(ks * (x - e) - cs * e_dot, 0.0, f.f_max)
            err = rel(d.actuator_force[acts], want)
            note("elastic tension vs clamp(k (x - e) - c de/dt) (relative)", err)
            assert err <= REL, f"{d.actuator_force[acts]} vs {want}"
            err = rel(ex.coupling(f)[0].T @ d.qfrc_actuator, R @ want)
            note("elastic qfrc_actuator vs R f (relative)", err)
            assert err <= REL


#: A finger the shipped hands do not cover: mimic joints with multipliers and offsets (one
#: following another), a branch locked away from 0 (its limits exclude 0), an inertial with
#: rpy and products of inertia, a joint origin with rpy, a tilted axis.
INLINE = """<robot name="inline" xmlns:sinew="urn:sinew:tendon:1">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.02 0.001 0" rpy="0.2 -0.3 0.4"/><mass value="0.02"/>
    <inertia ixx="1e-6" ixy="2e-8" ixz="-1e-8" iyy="3e-6" iyz="3e-8" izz="3.2e-6"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.015 0 0.002"/><mass value="0.01"/>
    <inertia ixx="3e-7" ixy="0" ixz="0" iyy="7e-7" iyz="0" izz="7e-7"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0.01 0 0"/><mass value="0.006"/>
    <inertia ixx="1.5e-7" ixy="0" ixz="0" iyy="2.7e-7" iyz="0" izz="2.7e-7"/></inertial></link>
  <link name="l4"><inertial><origin xyz="0.008 0 0"/><mass value="0.004"/>
    <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1.5e-7" iyz="0" izz="1.5e-7"/></inertial></link>
  <link name="nail"><inertial><origin xyz="0.004 0.003 0"/><mass value="0.003"/>
    <inertia ixx="2e-8" ixy="0" ixz="0" iyy="2e-8" iyz="0" izz="2e-8"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0.01 0 0" rpy="0.1 0 0.3"/><axis xyz="0 1 0.2"/>
    <limit lower="-0.5" upper="1.2" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.04 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
    <mimic joint="j1" multiplier="0.8" offset="0.1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.03 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
    <mimic joint="j2" multiplier="-0.5" offset="0.2"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/>
    <origin xyz="0.02 0 0" rpy="0 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="1" velocity="1"/></joint>
  <joint name="nail_joint" type="revolute"><parent link="l2"/><child link="nail"/>
    <origin xyz="0.02 0 0.005"/><axis xyz="1 0 0"/><limit lower="0.5" upper="1" effort="1" velocity="1"/></joint>
  <sinew:finger name="f" joints="j1 j4">
    <sinew:tension min="2" max="60"/>
    <sinew:tendon name="t1" stiffness="5000"><sinew:route joint="j1" radius="0.01"/><sinew:route joint="j4" radius="0.006"/></sinew:tendon>
    <sinew:tendon name="t2" damping="1"><sinew:route joint="j1" radius="-0.01"/><sinew:route joint="j4" radius="0.006"/></sinew:tendon>
    <sinew:tendon name="t3"><sinew:route joint="j4" radius="-0.009"/></sinew:tendon>
  </sinew:finger>
</robot>
"""


@pytest.mark.parametrize("passive", ["lock", "keep"])
def test_offset_mimics_locked_branches_and_rotated_inertials(tmp_path, passive):
    path = tmp_path / "inline.urdf"
    path.write_text(INLINE, encoding="utf-8")
    ex = Exported(path, passive_joints=passive)
    m, d = ex.model, ex.data
    f = ex.hand["f"]
    G, _, mimics = ex.coupling(f)
    assert set(mimics) == {"j2", "j3"} and mimics["j3"][1:] == pytest.approx((-0.4, 0.15))
    assert m.nv == 4 + (passive == "keep")
    rng = np.random.default_rng(3)
    for _ in range(SAMPLES):
        q = ex.random_q(f, rng)
        q_dot = rng.uniform(-2.0, 2.0, f.n)
        ex.set_state(f, q, q_dot, keep_passive=passive == "keep")
        mujoco.mj_forward(m, d)
        rows = d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        assert rows.sum() == 2 and np.abs(d.efc_pos[rows]).max() <= 1e-12
        err = rel(G.T @ full_mass_matrix(m, d) @ G, ex.hand.mass_matrix(f.name, q))
        note("mass matrix (relative)", err)
        assert err <= REL
        err = rel(G.T @ d.qfrc_bias, ex.hand.bias(f.name, q, q_dot, gravity=tuple(GRAVITY)))
        note("bias, gravity + Coriolis (relative)", err)
        assert err <= REL
        tension = rng.uniform(0.0, f.f_max, 3)
        d.ctrl[:] = tension
        mujoco.mj_forward(m, d)
        dofs = [ex.dof(j) for j in f.joints]
        err = rel(d.qfrc_actuator[dofs], f.R @ tension)
        note("qfrc_actuator vs R f (relative)", err)
        assert err <= REL


def test_a_simulated_export_keeps_the_mimic_coupling_and_the_limits(repo):
    # The Robonaut-2 index finger held by its internal tension plus flexing torques for 0.5 s
    # with gravity (ideal actuators): with the default solref the distal joint follows the
    # medial one to 1e-3 rad and the medial joint stays at its upper limit (1.6 rad) to
    # 2e-3 rad. Measured 3.5e-4 and 1.8e-3 rad; before the reference plant's links were made
    # 20 % lighter and its joint damping halved (docs/reproduction.md, the sensitivity study),
    # 2.9e-4 and 8.7e-4 rad, when both bounds were 1e-3: the soft limit's overshoot at impact
    # grows as the link's inertia and damping shrink.
    ex = Exported(repo / "hands/robonaut2/hand.urdf")
    m, d = ex.model, ex.data
    f = ex.hand["index"]
    acts = [m.actuator(t).id for t in f.tendons]
    d.ctrl[acts] = 20.0 * f.a / f.a.min() + np.clip(f.A @ np.array([0.0, 0.1, 0.05]), 0.0, None)
    medial, distal = ex.qadr("index_medial"), ex.qadr("index_distal")
    lag = over = 0.0
    for _ in range(5000):
        mujoco.mj_step(m, d)
        lag = max(lag, abs(d.qpos[distal] - d.qpos[medial]))
        over = max(over, d.qpos[medial] - 1.6)
    assert np.all(np.isfinite(d.qpos))
    assert d.qpos[medial] > 1.59  # it did flex all the way
    note("simulated mimic lag (rad)", lag)
    note("simulated overshoot of the medial limit (rad)", over)
    assert lag < 1e-3 and over < 2e-3, (lag, over)


def test_options_reach_the_file_and_bad_ones_are_named(repo):
    path = repo / "hands/examples/gripper_3finger.urdf"
    hand = sinew.Hand.load(path)
    m = mujoco.MjModel.from_xml_string(
        hand.to_mjcf(timestep=2e-4, gravity=(0.0, -9.81, 0.0), integrator="rk4", collision="none", visuals=False)
    )
    assert m.opt.timestep == 2e-4
    assert list(m.opt.gravity) == [0.0, -9.81, 0.0]
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert m.ngeom == 0
    full = mujoco.MjModel.from_xml_string(hand.to_mjcf())
    # Collision geoms from the visuals (contype 1), visual ones without contacts.
    assert set(full.geom_contype) == {0, 1} and full.ngeom == 2 * 5
    r2 = sinew.Hand.load(repo / "hands/robonaut2/hand.urdf")
    stiff = mujoco.MjModel.from_xml_string(r2.to_mjcf())
    assert np.all(stiff.eq_solref == [2e-4, 1.0])
    limited = stiff.jnt_limited.astype(bool)
    assert limited.any() and np.all(stiff.jnt_solref[limited] == [2e-4, 1.0])
    given = mujoco.MjModel.from_xml_string(r2.to_mjcf(solref=(0.001, 0.5)))
    assert np.all(given.eq_solref == [0.001, 0.5])
    default = mujoco.MjModel.from_xml_string(r2.to_mjcf(solref="mujoco"))
    assert np.all(default.eq_solref == [0.02, 1.0])
    el = mujoco.MjModel.from_xml_string(hand.to_mjcf("elastic", tendon_stiffness=1234.0, tendon_damping=0.5))
    assert 1234.0 in el.actuator_gainprm[:, 0]
    for kwargs, word in [
        ({"actuator": "ideall"}, "actuator"),
        ({"timestep": 0.0}, "timestep"),
        ({"timestep": float("nan")}, "timestep"),
        ({"gravity": (0.0, float("inf"), 0.0)}, "gravity"),
        ({"integrator": "verlet"}, "integrator"),
        ({"collision": "mesh"}, "collision"),
        ({"passive_joints": "free"}, "passive_joints"),
        ({"actuator": "elastic", "tendon_stiffness": 0.0}, "tendon_stiffness"),
        ({"actuator": "elastic", "tendon_damping": -1.0}, "tendon_damping"),
        ({"tendon_stiffness": 1.0}, "tendon_stiffness"),
        ({"solref": (0.0, 1.0)}, "solref"),
        ({"solref": "soft"}, "solref"),
    ]:
        with pytest.raises(ValueError, match=word):
            hand.to_mjcf(**kwargs)


def test_report_the_largest_deviations():
    # Runs last in this file: the largest deviations the checks above measured.
    for key, value in sorted(WORST.items()):
        print(f"largest deviation, {key}: {value:.3g}")
