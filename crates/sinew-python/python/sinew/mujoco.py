"""Co-simulation with MuJoCo: sinew's controllers, tendons and drives on MuJoCo's rigid-body
physics and contacts.

MuJoCo steps the joints of a model exported by ``Hand.to_mjcf()`` (ideal tendon actuators:
``ctrl`` is the tension, ``qfrc_actuator = R f``), including contacts with anything else in
the scene. sinew keeps, per finger, what MuJoCo does not model: the drives (a position servo
per tendon, with integral action and a force limit) and the elastic tendons between the
drives and the joints (``docs/simulation.md``), and the hand controller of a ``ClosedLoop``.

Per control tick, ``Bridge.step()``:

1. copies MuJoCo's joint angles and rates into sinew's plant state (``sync_joints``);
2. ticks the controllers (``control``): the sensed tensions come from sinew's tendon model at
   MuJoCo's joint state, the actuator positions from sinew's drives;
3. ``substeps`` times: copies the joint state again, advances sinew's tendons and drives one
   physics step with the held commands, writes the tensions at the finger into
   ``data.ctrl``, and calls ``mujoco.mj_step``.

MuJoCo's step must equal sinew's physics step (``model.opt.timestep == loop.dt``). Nothing is
allocated per tick on sinew's side: the bindings read ``data.qpos``/``data.qvel`` and write
``data.ctrl`` in place. Faults and saturation are visible as ``bridge.command(finger).fault``
and ``.alpha``.

Needs the ``mujoco`` package (``pip install mujoco``)."""

from __future__ import annotations

from typing import Any, Dict, List, Union

import numpy as np

from . import ClosedLoop, Command, Hand
from .errors import ArgumentError, ArgumentIndexError, ArgumentKeyError, ArgumentTypeError, unguarded

FingerKey = Union[int, str]


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("sinew.mujoco needs MuJoCo's Python package: pip install mujoco") from e
    return mujoco


def _is_elastic(mj: Any, model: Any, aid: int) -> bool:
    """Whether actuator ``aid`` is one of ``Hand.to_mjcf(actuator="elastic")``'s: an affine
    bias with a negative length gain (F = k (ctrl − L) + b0), ``ctrl`` a drive position."""
    return bool(
        model.actuator_biastype[aid] == mj.mjtBias.mjBIAS_AFFINE
        and model.actuator_biasprm[aid, 1] < 0.0
    )


def _addresses(mj: Any, model: Any, hand: Hand, name: str) -> "tuple[List[int], List[int], List[int]]":
    """A finger's joints in MuJoCo's qpos and qvel, and its tendons' actuator ids (by the hand
    file's names, as ``Hand.to_mjcf`` writes them)."""
    finger = hand[name]
    qp, qv, act = [], [], []
    for j in finger.joints:
        jid = mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, j)
        if jid < 0:
            raise ArgumentError(f"finger `{name}`: joint `{j}` is not in the MuJoCo model")
        qp.append(int(model.jnt_qposadr[jid]))
        qv.append(int(model.jnt_dofadr[jid]))
    for t in finger.tendons:
        aid = mj.mj_name2id(model, mj.mjtObj.mjOBJ_ACTUATOR, t)
        if aid < 0:
            raise ArgumentError(
                f"finger `{name}`: no actuator named `{t}` (the tendon's name) in the model"
            )
        act.append(aid)
    return qp, qv, act


class Bridge:
    """Runs ``loop``'s controllers, tendons and drives on the MuJoCo ``model``/``data``.

    ``loop`` is a ``sinew.ClosedLoop`` of the same hand (``ClosedLoop(hand, ...)`` or
    ``ClosedLoop.from_scenario(...)``); its physics step must equal ``model.opt.timestep``.
    Every finger of the loop must have its joints and its tendons' actuators in the model under
    the names of the hand file (as ``Hand.to_mjcf`` writes them). On construction the finger
    joints in ``data`` are set to the loop's start state (at rest), and ``mj_forward`` is run.
    """

    def __init__(self, model: Any, data: Any, hand: Hand, loop: ClosedLoop) -> None:
        mj = _mujoco()
        self._mj = mj
        self.model = model
        self.data = data
        self.hand = hand
        self.loop = loop
        if abs(model.opt.timestep - loop.dt) > 1e-12 * loop.dt:
            raise ArgumentError(
                f"MuJoCo's timestep {model.opt.timestep} s differs from the loop's physics step "
                f"{loop.dt} s; export with Hand.to_mjcf(timestep=loop.dt)"
            )
        qpos_index: List[List[int]] = []
        qvel_index: List[List[int]] = []
        ctrl_index: List[List[int]] = []
        for name in loop.finger_names:
            qp, qv, ct = _addresses(mj, model, hand, name)
            for t, aid in zip(hand[name].tendons, ct):
                if _is_elastic(mj, model, aid):
                    # Its ctrl is a drive position, not the tension Bridge writes.
                    raise ArgumentError(
                        f"finger `{name}`: actuator `{t}` is elastic (exported with "
                        'Hand.to_mjcf(actuator="elastic"): ctrl is a drive position, not a '
                        "tension); drive such a model with sinew.mujoco.ElasticBridge, or "
                        "export with the default actuator=\"ideal\" for Bridge"
                    )
            qpos_index.append(qp)
            qvel_index.append(qv)
            ctrl_index.append(ct)
        loop.attach(qpos_index, qvel_index, ctrl_index)
        self._qpos_index = qpos_index
        self._qvel_index = qvel_index
        self._ctrl_index = ctrl_index
        # Start MuJoCo where sinew's fingers start: at rest, at their start angles.
        for i, name in enumerate(loop.finger_names):
            data.qpos[qpos_index[i]] = loop.q(i)
            data.qvel[qvel_index[i]] = 0.0
        mj.mj_forward(model, data)

    @property
    def time(self) -> float:
        """sinew's time of the next tick, s (MuJoCo's ``data.time`` advances with it)."""
        return self.loop.time

    @property
    def finger_names(self) -> List[str]:
        """The controlled fingers, in order."""
        return self.loop.finger_names

    def step(self, ticks: int = 1) -> None:
        """Advances ``ticks`` control periods (see the module docs)."""
        mj, model, data, loop = self._mj, self.model, self.data, self.loop
        qpos, qvel, ctrl = data.qpos, data.qvel, data.ctrl
        substeps = loop.substeps
        # MuJoCo's own arrays, checked by ``attach``: the compiled methods directly, without
        # the exception guard's ~0.1 µs a call (its errors are sinew's ControlError anyway).
        sync_joints = unguarded(ClosedLoop, "sync_joints").__get__(loop)
        substep = unguarded(ClosedLoop, "substep").__get__(loop)
        for _ in range(ticks):
            sync_joints(qpos, qvel)
            loop.control()
            for _ in range(substeps):
                substep(qpos, qvel, ctrl)
                mj.mj_step(model, data)
            loop.count_tick()

    def q(self, finger: FingerKey) -> np.ndarray:
        """MuJoCo's joint angles of a finger (in the order of R's rows), rad."""
        return self.data.qpos[self._qpos_index[self.loop.finger_index(finger)]].copy()

    def q_dot(self, finger: FingerKey) -> np.ndarray:
        """MuJoCo's joint rates of a finger, rad/s."""
        return self.data.qvel[self._qvel_index[self.loop.finger_index(finger)]].copy()

    def tensions(self, finger: FingerKey) -> np.ndarray:
        """The tensions the controller sensed on the last tick, N."""
        return self.loop.tensions(finger)

    def applied_tensions(self, finger: FingerKey) -> np.ndarray:
        """The tensions MuJoCo's actuators applied on the last step (``actuator_force``), N."""
        return self.data.actuator_force[self._ctrl_index[self.loop.finger_index(finger)]].copy()

    def command(self, finger: FingerKey) -> Command:
        """The controller's last command (``x_d``, ``f_d``, ``alpha``, ``fault``)."""
        return self.loop.command(finger)

    def set_position(self, finger: FingerKey, q_d: Any) -> None:
        """A finger's joint setpoint, rad."""
        self.loop.set_position(finger, q_d)

    def set_torque(self, finger: FingerKey, tau: Any) -> None:
        """A finger's torque setpoint, N·m."""
        self.loop.set_torque(finger, tau)


class ElasticBridge:
    """sinew's hand controller on a MuJoCo model exported with elastic actuators
    (``Hand.to_mjcf(actuator="elastic")``), everything else MuJoCo's.

    Here the drives are MuJoCo's: each actuator's ``ctrl`` is its drive position x (m), an
    ideal position source, and the tendon's tension is MuJoCo's ``actuator_force``
    (clamp(k (x − e) − c ė, 0, f_max)). Per control tick the controller reads MuJoCo's state —
    joint angles ``qpos``, the actuator forces as the sensed tensions and the drive positions
    ``ctrl`` (with ẋ = 0: an ideal position source has no velocity state, and the laws'
    k_d ẋ term on its command steps would be unstable) — and its x_d is written to ``ctrl``
    for the next ``substeps`` MuJoCo steps (``control_period / model.opt.timestep``).
    Compared with ``Bridge``, sinew's drive dynamics (servo, integral action, force limit) and
    conduit friction are left out.

    ``controller`` is a ``sinew.HandController`` of the same hand (its fingers by name must
    be in the model). On construction every drive is placed so that its tendon carries
    ``pretension`` × f_min × a_k / min a (no joint torque, as sinew's simulator starts)."""

    def __init__(
        self,
        model: Any,
        data: Any,
        hand: Hand,
        controller: Any,
        *,
        control_period: float = 1e-3,
        pretension: float = 1.5,
    ) -> None:
        mj = _mujoco()
        self._mj = mj
        self.model = model
        self.data = data
        self.hand = hand
        self.controller = controller
        ratio = control_period / model.opt.timestep
        self.substeps = int(round(ratio))
        if self.substeps < 1 or abs(ratio - self.substeps) > 1e-6 * ratio:
            raise ArgumentError(
                f"control_period {control_period} s must be a whole multiple of MuJoCo's "
                f"timestep {model.opt.timestep} s"
            )
        self.control_period = control_period
        self.names = controller.finger_names
        self._qpos, self._act = [], []
        for name in self.names:
            qp, _, ac = _addresses(mj, model, hand, name)
            for t, aid in zip(hand[name].tendons, ac):
                if not _is_elastic(mj, model, aid):
                    raise ArgumentError(
                        f"finger `{name}`: actuator `{t}` is not elastic "
                        '(export with Hand.to_mjcf(actuator="elastic"))'
                    )
            self._qpos.append(np.array(qp))
            self._act.append(np.array(ac))
        mj.mj_forward(model, data)
        for i, name in enumerate(self.names):
            finger = hand[name]
            a = np.asarray(finger.a)
            f0 = pretension * finger.f_min * a / a.min()
            # F = k ctrl + b0 − k L (L the actuator length): the ctrl that gives f0 at rest.
            # b0 is 0 on a fixed tendon and −k l(0) on a spatial one (a tendon through guide
            # sites, whose actuator length is −l(q)), so ctrl is the drive position x
            # measured like sinew's excursion e either way.
            e = data.actuator_length[self._act[i]]
            k = model.actuator_gainprm[self._act[i], 0]
            b0 = model.actuator_biasprm[self._act[i], 0]
            data.ctrl[self._act[i]] = e + (f0 - b0) / k
        mj.mj_forward(model, data)
        self.commands: List[Any] = []
        self.time = 0.0

    def step(self, ticks: int = 1, q_d: Any = None, tau: Any = None) -> None:
        """Advances ``ticks`` control periods. ``q_d`` and ``tau``: one array per finger (in
        the controller's order), or None for zeros."""
        mj, model, data = self._mj, self.model, self.data
        for _ in range(ticks):
            qs = [data.qpos[i] for i in self._qpos]
            xs = [data.ctrl[a].copy() for a in self._act]
            fs = [data.actuator_force[a].copy() for a in self._act]
            # An ideal position source has no velocity of its own: the step of its command
            # over one tick is not a drive velocity, and the laws' k_d ẋ term on it
            # (x_d = x − k_d ẋ + …, k_d/Δt = 10 for the defaults) would be unstable. ẋ = 0.
            xd = [np.zeros_like(x) for x in xs]
            kw: Dict[str, Any] = {}
            if q_d is not None:
                kw["q_d"] = q_d
            if tau is not None:
                kw["tau"] = tau
            self.commands = self.controller.tick(qs, xs, fs, xd, **kw)
            for a, (cmd, _) in zip(self._act, self.commands):
                data.ctrl[a] = cmd.x_d
            for _ in range(self.substeps):
                mj.mj_step(model, data)
            self.time += self.control_period

    def q(self, finger: FingerKey) -> np.ndarray:
        """MuJoCo's joint angles of a finger, rad."""
        return data_index(self.data.qpos, self._qpos, self.names, finger)

    def tensions(self, finger: FingerKey) -> np.ndarray:
        """MuJoCo's actuator forces (the tendon tensions) of a finger, N."""
        return data_index(self.data.actuator_force, self._act, self.names, finger)


def data_index(values: Any, index: List[np.ndarray], names: List[str], finger: FingerKey) -> np.ndarray:
    """``values[index[finger]]`` for a finger given by index or name."""
    if isinstance(finger, int) and not isinstance(finger, bool):
        if not -len(names) <= finger < len(names):
            raise ArgumentIndexError(f"finger index {finger} is out of range: there are {len(names)} fingers")
        i = finger
    elif isinstance(finger, str) and finger in names:
        i = names.index(finger)
    elif isinstance(finger, str):
        raise ArgumentKeyError(f"no finger named {finger!r}; the fingers are: {', '.join(names)}")
    else:
        raise ArgumentTypeError(f"a finger is given by index (int) or name (str), not {type(finger).__name__}")
    return np.array(values[index[i]])


def load_hand_model(
    hand: Hand, loop: ClosedLoop, **to_mjcf: Any
) -> "tuple[Any, Any, Bridge]":
    """Exports ``hand`` with the loop's physics step, loads it into MuJoCo and bridges it:
    returns ``(model, data, bridge)``. Keyword arguments go to ``Hand.to_mjcf``."""
    mj = _mujoco()
    to_mjcf.setdefault("timestep", loop.dt)
    xml = hand.to_mjcf(**to_mjcf)
    model = mj.MjModel.from_xml_string(xml)
    data = mj.MjData(model)
    return model, data, Bridge(model, data, hand, loop)


def contact_forces(model: Any, data: Any, body: str) -> Dict[str, Any]:
    """The contacts of body ``body`` with everything else, from MuJoCo's current ``data``:
    ``normal`` (N, one per contact, ≥ 0), ``friction`` (N, tangential magnitude),
    ``positions`` ((k, 3), m), ``force`` (the net contact force on the body, (3,), N, world
    frame), ``forces`` ((k, 3), each contact's force on the body, world frame, N) and
    ``bodies`` (the other body of each contact)."""
    mj = _mujoco()
    bid = mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, body)
    if bid < 0:
        raise ArgumentError(f"no body named `{body}` in the model")
    normal: List[float] = []
    friction: List[float] = []
    positions: List[np.ndarray] = []
    forces: List[np.ndarray] = []
    others: List[str] = []
    net = np.zeros(3)
    f6 = np.zeros(6)
    for i in range(data.ncon):
        c = data.contact[i]
        b1, b2 = model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2]
        if bid not in (b1, b2):
            continue
        mj.mj_contactForce(model, data, i, f6)
        # The contact frame's rows (world frame): the normal, pointing from geom1 to geom2,
        # and two tangents; f6[:3] is the force geom1 exerts on geom2 in that frame.
        frame = c.frame.reshape(3, 3)
        world = frame.T @ f6[:3]
        on_body = world if bid == b2 else -world
        forces.append(on_body)
        net += on_body
        normal.append(float(f6[0]))
        friction.append(float(np.hypot(f6[1], f6[2])))
        positions.append(c.pos.copy())
        other = b1 if bid == b2 else b2
        others.append(mj.mj_id2name(model, mj.mjtObj.mjOBJ_BODY, other) or str(other))
    return {
        "normal": np.array(normal),
        "friction": np.array(friction),
        "positions": np.array(positions).reshape(-1, 3),
        "force": net,
        "forces": np.array(forces).reshape(-1, 3),
        "bodies": others,
    }


__all__ = ["Bridge", "ElasticBridge", "load_hand_model", "contact_forces"]
