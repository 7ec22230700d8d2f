"""Type stubs of the compiled part of sinew (``sinew._sinew``); everything here is
re-exported by ``sinew``. All quantities are SI: m, N, N·m, rad, s."""

from __future__ import annotations

import os
from typing import Any, Iterator, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]
FingerKey = Union[int, str]
LawName = Literal["tendon_space", "joint_space", "tendon_space_pi", "joint_space_pi"]
ModeName = Literal["stiffness", "impedance", "torque"]
MethodName = Literal["exact", "paper"]

__version__: str
MAX_JOINTS: int
METRES_PER_INCH: float
NEWTONS_PER_LBF: float
NEWTON_METRES_PER_INCH_LBF: float
RADIANS_PER_DEGREE: float
STANDARD_GRAVITY: float
#: The one table of gain names shared with scenario files (sinew_control::GAIN_NAMES): per
#: gain, (Python name, scenario-file key under [runs.gains], SI unit, the laws that have it).
GAIN_NAMES: list[tuple[str, str, str, list[str]]]

# The exceptions are Python classes: see sinew/errors.py. Every entry point raises sinew's
# classes for bad input: a wrong type is ``ArgumentTypeError`` (a ``TypeError``), an integer
# out of range ``ArgumentOverflowError`` (an ``OverflowError``), an unknown finger
# ``ArgumentIndexError``/``ArgumentKeyError``, any other bad value ``ArgumentError`` or the
# class named below (all ``ValueError``s); each is a ``SinewError``. Tension bounds anywhere
# must satisfy 0 ≤ f_min < f_max ≤ 1e9 N with f_max − f_min ≥ 1e-6 N (``ModelError`` or
# ``ControlError``); a gravity vector must be finite with |g| ≤ 1000 m/s² (``ArgumentError``).

class Finger:
    """One finger: n joints, n + 1 tendons, the validated tendon map and default bounds.

    From a hand (``hand["index"]``) or from a matrix (``Finger.from_matrix``)."""

    @staticmethod
    def from_matrix(
        R: ArrayLike,
        f_min: float,
        f_max: float,
        W: Optional[ArrayLike] = None,
        name: str = "finger",
    ) -> Finger:
        """A finger from its tendon map R (n × (n+1), signed radii in m, τ = R f), optional
        internal-tension row W (default: the positive unit null vector of R) and tension bounds
        (N). Joints are named ``q0…``, tendons ``t0…``; its joint limits are [−π, π] and its
        arms are constant. Raises ``ModelError``."""
    @property
    def name(self) -> str: ...
    @property
    def joints(self) -> list[str]:
        """Joint names, in the order of R's rows."""
    @property
    def tendons(self) -> list[str]:
        """Tendon names, in the order of R's columns."""
    @property
    def n(self) -> int:
        """Number of joints."""
    @property
    def R(self) -> Array:
        """Tendon map R, shape (n, n+1), m (eq. 1); for a posture-dependent finger, R at
        ``reference_posture`` (as ``W``, ``A``, ``a`` and the other map properties)."""
    @property
    def posture_dependent(self) -> bool:
        """Whether the moment arms change with the posture (a tendon has ``<sinew:site>``
        guide sites): then ``R_at(q)`` differs from ``R`` away from ``reference_posture``."""
    @property
    def joint_limits(self) -> Array:
        """[lower, upper] of each joint from the URDF ``<limit>``, rad, shape (n, 2);
        [−π, π] for a continuous joint and for a finger from ``from_matrix``."""
    @property
    def reference_posture(self) -> Array:
        """The posture of ``R``, ``A``, ``a`` (and of a ``Distributor`` given no ``q``): q = 0
        clamped into the joint limits, rad, shape (n,)."""
    def R_at(self, q: ArrayLike) -> Array:
        """R(q) = R⁰ − ∂l/∂q at posture q (n angles, rad), shape (n, n+1), m: the pulley radii
        plus the arms of the guide-site paths (``R`` itself for a finger with constant arms).
        Raises ``ModelError`` for a wrong length or a non-finite angle."""
    def P_inv_at(self, q: ArrayLike) -> Array:
        """P⁻¹(q) = [A a] at posture q, shape (n+1, n+1): the inverse of [R(q); W] (W the
        file's, kept, or the unit null vector of R(q)). Raises ``ModelError`` where the map is
        not valid (rank-deficient, not tendon-controllable) or for a bad q."""
    def torque_polytope(self, q: Optional[ArrayLike] = None) -> Tuple[Array, Array]:
        """T = { R f : f_min ≤ f ≤ f_max } at posture q (default: the reference posture) as
        ``(normals, offsets)``, shapes (k, n) and (k,), with T = { τ : normals · τ ≤ offsets };
        unit normals, offsets in N·m. Exact (hyperplane shifting), at most n (n + 1) facets."""
    def torque_vertices(self, q: Optional[ArrayLike] = None) -> Array:
        """The vertices of T at q, shape (k, n), N·m; for n ≤ 3 (``ArgumentError`` beyond)."""
    def max_joint_torques(self, q: Optional[ArrayLike] = None) -> Array:
        """[lowest, highest] torque each joint produces alone (the others at zero) with
        tensions in the bounds, at q, shape (n, 2), N·m."""
    def capacity_margin(self, lo: ArrayLike, hi: ArrayLike, q: Optional[ArrayLike] = None) -> float:
        """The capacity margin of the required torque box [lo, hi] (n entries each, N·m) at q:
        the smallest distance from a box corner to T's boundary when the box is inside T,
        otherwise minus the worst facet violation, N·m."""
    def tendon_lengths(self, q: ArrayLike) -> Array:
        """l(q), each tendon's path length through its guide sites at posture q, m, shape
        (n+1,); 0 for a tendon without sites. Raises ``ModelError`` for a bad q."""
    @property
    def W(self) -> Array:
        """Internal-tension row W, shape (n+1,)."""
    @property
    def A(self) -> Array:
        """A = R⁺ of P⁻¹ = [A a], shape (n+1, n), 1/m (eq. 3)."""
    @property
    def a(self) -> Array:
        """a = W⁺, shape (n+1,), all positive (eq. 3)."""
    @property
    def balanced(self) -> bool:
        """Whether the finger is in a balanced configuration (eq. 11)."""
    @property
    def imbalance(self) -> float:
        """max a / min a (1 when balanced, larger the more biased)."""
    @property
    def condition_number(self) -> float:
        """Ratio of the largest to the smallest singular value of R."""
    @property
    def singular_values(self) -> Array: ...
    @property
    def f_min(self) -> float:
        """Default lower tension bound, N (from the hand file)."""
    @property
    def f_max(self) -> float:
        """Default upper tension bound, N."""
    @property
    def bounds(self) -> tuple[float, float]:
        """(f_min, f_max), N."""
    @property
    def tension_gauge(self) -> Optional[str]:
        """Where the file puts the finger's tension gauges, ``"actuator"`` or ``"finger"``, or
        None when it does not say (a simulation then reads the actuator side)."""
    @property
    def tendon_stiffness(self) -> list[Optional[float]]:
        """Each tendon's ``stiffness`` attribute, N/m, or None where the file gives none."""
    def required_f_max(self, f_min: float) -> float:
        """The least f_max for which every torque direction is feasible at f_min (eq. 9), N.
        Raises ``ModelError`` for a negative or non-finite f_min, ``ArgumentError`` for one
        above 1e9 N."""
    def apply(self, f: ArrayLike) -> tuple[Array, float]:
        """(τ = R f, t = W f) for tensions f (N): joint torques (N·m) and internal tension.
        Raises ``ArgumentError`` for a wrong length or a tension that is not finite or beyond
        ±1e9 N (named ``f[k]``)."""

class Hand:
    """A hand file: its fingers by name, each a validated n + 1 tendon finger."""

    @staticmethod
    def load(path: Union[str, os.PathLike[str]]) -> Hand:
        """Loads and validates a hand file (URDF with ``urn:sinew:tendon:1`` annotations).
        Raises ``HandError`` with ``.problems``."""
    @staticmethod
    def from_string(text: str, name: str = "<string>") -> Hand:
        """Loads a hand from URDF text; ``name`` is used as the file name in problems (and
        written into ``to_mjcf``'s model): ``ArgumentError`` for a name with control
        characters."""
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str:
        """The file name or source name given."""
    @property
    def finger_names(self) -> list[str]:
        """Finger names, in file order."""
    @property
    def fingers(self) -> dict[str, Finger]:
        """Fingers by name (in file order)."""
    def mass_matrix(self, finger: FingerKey, q: ArrayLike) -> Array:
        """The joint-space mass matrix M(q) of a finger's chain, kg·m², shape (n, n): the
        actuated joints in the order of R's rows, mimic joints and locked branches folded in
        (what the simulator integrates)."""
    def bias(
        self,
        finger: FingerKey,
        q: ArrayLike,
        q_dot: Optional[ArrayLike] = None,
        gravity: tuple[float, float, float] = (0.0, 0.0, -9.80665),
    ) -> Array:
        """The bias torques h = C(q, q̇) q̇ + g(q), N·m (n,), with ``gravity`` (m/s²) in the
        hand's root frame (default standard gravity along −z, as the Rust ``PlantOptions``;
        ``(0, 0, 0)`` for C(q, q̇) q̇ alone). Raises ``ArgumentError`` for a gravity that is
        not finite or above 1000 m/s², a non-finite ``q_dot``, or one so fast that the torques
        overflow."""
    def to_mjcf(
        self,
        actuator: Literal["ideal", "elastic"] = "ideal",
        *,
        timestep: Optional[float] = None,
        integrator: Optional[Literal["euler", "implicitfast", "implicit", "rk4"]] = None,
        gravity: Optional[tuple[float, float, float]] = None,
        collision: Optional[Literal["from_visual", "none"]] = None,
        visuals: bool = True,
        passive_joints: Optional[Literal["lock", "keep"]] = None,
        tendon_stiffness: Optional[float] = None,
        tendon_damping: Optional[float] = None,
        solref: Union[Literal["stiff", "mujoco"], tuple[float, float], None] = None,
    ) -> str:
        """The hand as an MJCF model for MuJoCo (docs/mujoco.md). One ``<fixed>`` tendon per
        sinew tendon with coef = its column of R (so ``ten_length`` = Rᵀ q, growing as the
        tendon is pulled in) and one actuator per tendon (gear 1, force in [0, f_max], so
        ``qfrc_actuator`` = R f); a tendon through guide sites is a ``<spatial>`` tendon through
        ``<site>``s instead (``ten_length`` = ``Finger.tendon_lengths(q)``, gear −1, so
        ``qfrc_actuator`` = R(q) f still). ``actuator="ideal"``: ctrl is the tension, N;
        ``"elastic"``: ctrl is the drive position x, m, tension clamp(k (x − e) − c ė, 0,
        f_max) with the tendon's stiffness and damping (defaults ``tendon_stiffness`` 20000
        N/m, ``tendon_damping`` 5 N·s/m for tendons the file leaves without). Defaults:
        ``timestep`` 1e-4 s, ``integrator`` "implicitfast", ``gravity`` (0, 0, −9.80665)
        m/s², ``collision`` "from_visual" (links without <collision> collide with their
        visual primitives), ``passive_joints`` "lock" (joints no finger drives are fixed, as
        the simulator locks them), ``solref`` "stiff" (the mimic equalities and joint limits
        get a time constant of two steps; "mujoco" leaves MuJoCo's 0.02 s, or give
        (time constant, damping ratio)). Raises ``ArgumentError`` (a ``ValueError``) naming a bad
        option (also a ``gravity`` not finite or above 1000 m/s²),
        ``ModelError`` for a hand MJCF cannot express (also a tendon with both pulleys and
        guide sites, named)."""
    def __getitem__(self, key: FingerKey) -> Finger: ...
    def __len__(self) -> int: ...
    def __iter__(self) -> Iterator[Finger]: ...
    def __contains__(self, name: str) -> bool: ...

class Distributor:
    """Tension distribution for one finger within [f_min, f_max] (Sec. II), no LP.

    ``method="exact"``: the closed-form optimum (maximise α, then minimise t), always within
    bounds; ``"paper"``: the paper's algorithm with ``iterations`` re-solves of eq. 8 (1 = the
    paper's cap, 0 = stop after the first scaled solution). Bounds default to the finger's.
    Raises ``ModelError`` when the bounds fail eq. 9 or are implausible (f_max above 1e9 N, or
    f_max − f_min below 1e-6 N: a subnormal range gave α = 0)."""

    def __init__(
        self,
        finger: Finger,
        f_min: Optional[float] = None,
        f_max: Optional[float] = None,
        method: MethodName = "exact",
        iterations: int = 1,
    ) -> None: ...
    @property
    def f_min(self) -> float: ...
    @property
    def f_max(self) -> float: ...
    @property
    def method(self) -> str: ...
    @property
    def iterations(self) -> int: ...
    @property
    def n(self) -> int: ...
    @property
    def posture_dependent(self) -> bool:
        """Whether the finger's arms change with the posture (then ``q`` matters)."""
    def distribute(self, tau: ArrayLike, q: Optional[ArrayLike] = None) -> tuple[Array, float, float]:
        """(tensions (n+1,), α, t) for joint torques τ (n,), N·m: f = α A τ + a t, the torques
        produced are α τ. ``q`` (n angles, rad): the posture, for a posture-dependent finger
        (then R(q) f = α τ); without it, the finger's ``reference_posture``. A finger with
        constant arms checks q and ignores it. Raises ``DistributionError`` for a wrong length
        or a NaN torque, ``ModelError`` for a bad q or one where the map or the bounds (eq. 9)
        fail."""
    def distribute_batch(
        self,
        taus: ArrayLike,
        threads: Optional[int] = None,
        out: Optional[tuple[Array, Array, Array]] = None,
        q: Optional[ArrayLike] = None,
    ) -> tuple[Array, Array, Array]:
        """``distribute`` for every row of an (N, n) array: (tensions (N, n+1), α (N,), t (N,)).
        Releases the GIL; splits the rows over ``threads`` (default: all cores; at most 4 per
        core, else ``ArgumentError`` naming ``threads``). Runs in chunks of some milliseconds,
        checking for signals between them: Ctrl-C raises ``KeyboardInterrupt``. ``out``: three
        preallocated C-contiguous float64 arrays of those shapes to write into (and return),
        which saves allocating and faulting in fresh result memory on every call. Without
        ``out``, the distributor keeps the arrays it returns and writes the next batch of the
        same shape into them once you have dropped every reference to all three (views
        included), so repeated batches do not fault in new pages either; arrays you still hold
        are never written. ``q``: one posture (n,) for every row, or one per row (N, n), rad;
        default the reference posture. Raises ``DistributionError`` naming the first bad row,
        or ``ModelError`` (with ``.row`` for a per-row q) for a posture that fails."""
    def release_batch_arrays(self) -> None:
        """Lets go of the arrays kept from the last ``distribute_batch`` without ``out`` (their
        memory is freed once you drop yours too)."""

class Fault:
    """Why a tick produced a holding command instead of the law's (bad sensor data or
    setpoint). The next tick with valid inputs resumes control."""

    @property
    def kind(self) -> str:
        """``wrong_size``, ``non_finite``, ``tension_out_of_range``, ``out_of_range``,
        ``overflow``, ``posture`` (a guided finger at a posture where its map is not valid or
        the bounds break eq. 9) or ``other``."""
    @property
    def signal(self) -> Optional[str]:
        """The input it was found in (``q``, ``x``, ``x_dot``, ``f``, ``q_d``, …), if any."""
    @property
    def index(self) -> Optional[int]:
        """Entry index in that input, if any."""
    @property
    def value(self) -> Optional[float]:
        """The offending value, if any."""
    @property
    def message(self) -> str: ...

class Command:
    """One controller tick's output for one finger."""

    @property
    def x_d(self) -> Array:
        """Commanded actuator positions, m (n+1,)."""
    @property
    def f_d(self) -> Array:
        """Desired tensions, N (n+1,), within the bounds."""
    @property
    def tau_d(self) -> Array:
        """Desired joint torques before scaling, N·m (n,)."""
    @property
    def correction(self) -> Array:
        """The law's feedback correction Δx = x_d − base + k_d ẋ, m (n+1,): base is x for the
        tendon- and joint-space laws, the engagement position x_ref for the PI baselines;
        k_p (f_d − f) for eq. 18, Pᵀ K_p (τ̄_d − τ̄) for eq. 22. Where the taut guard
        releases a tendon's k_d ẋ brake (below f_min, taking up) x_d = base + Δx for it. Zero
        in a fault."""
    @property
    def error(self) -> Array:
        """The law's error vector (tendon-space: f_d − f, N; joint-space: τ̄_d − τ̄)."""
    @property
    def alpha(self) -> float:
        """Torque scale α ∈ (0, 1] of eq. 7 (< 1: the request was saturated)."""
    @property
    def t_d(self) -> float:
        """Internal tension of the distribution, N."""
    @property
    def fault(self) -> Optional[Fault]: ...
    @property
    def fault_ticks(self) -> int:
        """Ticks spent in a fault since the controller was built (``reset`` keeps it)."""

class FingerController:
    """A finger's controller (Sec. III): a torque law (``mode``) and a tension ``law``.

    Gains default to the ones derived from the finger (as ``ClosedLoop.for_hand`` in Rust):
    stiffness K from the tendon map and bounds, the law's gains from R, the bounds, the tendon
    stiffness (the file's, else the default) and ``period``. ``gains`` overrides entries of
    the law's gains by name (``k_p``, ``k_d``, ``k_p_internal``, ``k_i``, ``k_i_internal``,
    ``windup``, ``windup_joint``, ``windup_internal``, ``integrator_k_i``,
    ``integrator_limit``); ``gains="table_i"`` takes the paper's Table I instead.
    ``mode="impedance"`` needs ``damping`` (sinew has no default D). ``taut_guard`` (default
    on) keeps the lowest sensed tension at f_min through the internal tension (and, under the
    joint-space law, by pulling a tendon below f_min directly), an addition to
    eqs. 18 and 22 (docs/controllers.md); ``taut_guard=False`` gives the paper's laws exactly.
    ``position_integrator`` adds a limited-range integrator on the position error to the
    stiffness and impedance laws, τ_d = K (q_d − q + z) with z ← clamp(z + rate (q_d − q) Δt,
    ±limit) while |q_d − q| ≤ limit: ``None`` (default) turns it on with the derived gains
    (rate 5 /s, limit 0.2 rad, or wider on a finger whose conduits can hold more torque than
    K gives at 0.2 rad, docs/controllers.md) and off with ``gains="table_i"``;
    ``True``/``False`` switch it; ``{"rate": 1/s, "limit": rad}`` replaces those of the
    derived one. Raises ``ControlError`` for any configuration it cannot use (law, mode, gains, bounds,
    method)."""

    def __init__(
        self,
        finger: Finger,
        law: LawName = "joint_space",
        mode: ModeName = "stiffness",
        *,
        period: float = 1e-3,
        f_min: Optional[float] = None,
        f_max: Optional[float] = None,
        method: MethodName = "exact",
        iterations: int = 1,
        stiffness: Union[None, float, ArrayLike] = None,
        damping: Union[None, float, ArrayLike] = None,
        gains: Union[None, str, Mapping[str, Any]] = None,
        taut_guard: bool = True,
        position_integrator: Union[None, bool, Mapping[str, float]] = None,
    ) -> None: ...
    @property
    def law(self) -> str: ...
    @property
    def mode(self) -> str: ...
    @property
    def n(self) -> int: ...
    @property
    def period(self) -> float: ...
    @property
    def f_min(self) -> float: ...
    @property
    def f_max(self) -> float: ...
    @property
    def stiffness(self) -> Array:
        """Diagonal of K, N·m/rad (zeros in torque mode)."""
    @property
    def gains(self) -> dict[str, Any]:
        """The tension law's gains, SI."""
    @property
    def taut_guard(self) -> bool:
        """Whether the taut guard is on."""
    @property
    def position_integrator(self) -> Optional[dict[str, float]]:
        """The position integrator, ``{"rate": 1/s, "limit": rad}``, or None when off."""
    @property
    def position_integral(self) -> list[float]:
        """The position integrator's state z, rad (n entries; zeros when off)."""
    @property
    def fault_events(self) -> int: ...
    @property
    def fault_ticks(self) -> int: ...
    @property
    def last_command(self) -> Command: ...
    def tick(
        self,
        q: ArrayLike,
        x: ArrayLike,
        f: ArrayLike,
        x_dot: Optional[ArrayLike] = None,
        *,
        q_dot: Optional[ArrayLike] = None,
        q_d: Optional[ArrayLike] = None,
        q_dot_d: Optional[ArrayLike] = None,
        tau: Optional[ArrayLike] = None,
    ) -> tuple[Command, Optional[Fault]]:
        """One tick: joint positions q (n, rad), actuator positions x and velocities ẋ
        (n+1, m and m/s; ẋ default 0), sensed tensions f (n+1, N); setpoint q_d (rad), q̇_d
        and τ (N·m: feed-forward, or τ_d in torque mode), each default 0. Returns the
        command and its fault (None when healthy); a fault (a NaN or implausible reading) is a
        value, never an exception. Raises ``ControlError`` only for an array of the wrong
        length, ``TypeError``/``ValueError`` for one that is not a 1-D array of numbers."""
    def set_stiffness(self, stiffness: ArrayLike) -> None: ...
    def set_k_d(self, k_d: float) -> None: ...
    def set_taut_guard(self, on: bool) -> None: ...
    def set_position_integrator(self, integrator: Union[None, bool, Mapping[str, float]]) -> None:
        """None or False: off (state cleared); True: the default; or ``{"rate", "limit"}``."""
    def set_bounds(self, f_min: float, f_max: float) -> None: ...
    def reset(self) -> None:
        """Clears the integrators and re-engages the PI baselines (x_ref is taken again on the
        next valid tick); the fault counters are kept."""

class HandController:
    """One ``FingerController`` per finger of a hand, in file order; ``fingers`` overrides
    the keyword arguments per finger by name (``{"thumb": {"mode": "torque"}}``)."""

    def __init__(
        self,
        hand: Hand,
        law: LawName = "joint_space",
        mode: ModeName = "stiffness",
        *,
        period: float = 1e-3,
        method: MethodName = "exact",
        gains: Union[None, str, Mapping[str, Any]] = None,
        fingers: Optional[Mapping[str, Mapping[str, Any]]] = None,
    ) -> None: ...
    @property
    def finger_names(self) -> list[str]: ...
    def __len__(self) -> int: ...
    def __getitem__(self, key: FingerKey) -> FingerController:
        """A copy of that finger's controller (for reading its configuration)."""
    def tick(
        self,
        q: Sequence[ArrayLike],
        x: Sequence[ArrayLike],
        f: Sequence[ArrayLike],
        x_dot: Optional[Sequence[ArrayLike]] = None,
        *,
        q_d: Optional[Sequence[ArrayLike]] = None,
        tau: Optional[Sequence[ArrayLike]] = None,
    ) -> list[tuple[Command, Optional[Fault]]]:
        """One tick of every finger; each argument has one array per finger, in order."""

class ClosedLoop:
    """A hand in closed loop: the simulated plant (dynamics from the URDF, tendons, conduit
    friction, drives), its sensors and a controller per finger. ``tick`` advances one control
    period: read the sensors, tick the controllers, step the physics ``substeps`` times.

    Built for a hand with the defaults (every finger at rest at q = 0, pre-tensioned,
    stiffness mode with the position integrator, gains derived from the finger), or from a
    scenario file's run
    (``ClosedLoop.from_scenario``), which is then stepped exactly as ``sinew simulate`` does."""

    def __init__(
        self,
        hand: Hand,
        law: LawName = "joint_space",
        *,
        control_period: float = 1e-3,
        dt: Optional[float] = None,
        gravity: ArrayLike = (0.0, 0.0, -9.80665),
        conduit_friction: bool = True,
        tension_gauge: Optional[str] = None,
        seed: int = 0,
        fingers: Optional[Mapping[str, Mapping[str, Any]]] = None,
        integrator: str = "semi_implicit",
    ) -> None:
        """``gravity`` (m/s², hand root frame) defaults to standard gravity along −z, as the
        Rust ``PlantOptions::default()`` and the MJCF export; ``(0, 0, 0)`` turns it off; it
        must be finite with a magnitude of at most 1000 m/s² (else ``ArgumentError``).
        ``tension_gauge`` says where every finger's strain gauges sit: ``"actuator"`` (between
        drive and conduit) or ``"finger"`` (between conduit and finger, so the controllers see
        the tension that makes the joint torque; an assumption either way,
        docs/simulation.md); None (the default) takes each finger's ``tension_gauge`` from the
        hand file, else the actuator side.
        ``fingers`` sets a finger's controller by name with ``FingerController``'s keywords
        (``{"thumb": {"mode": "torque"}}``, ``{"left": {"gains": {"k_d": 0.005}}}``); the
        controller always runs at ``control_period``.
        ``integrator`` is the physics scheme: ``"semi_implicit"`` (the default, a 0.1 ms
        step) or ``"implicit"`` (the stiff terms implicit; with ``dt=None`` a 1 ms step, one
        per control tick; docs/simulation.md, "Implicit step"); another name is
        ``SimulationError``."""
    @staticmethod
    def from_scenario(
        path: Union[str, os.PathLike[str]], run: Optional[FingerKey] = None
    ) -> ClosedLoop:
        """The closed loop of run ``run`` (index or label; default the first) of a scenario
        file, at its start
        state. Its setpoints start at zero: set them each tick (``set_position``,
        ``set_torque``), or use ``scenario_setpoints`` to follow the file's waveforms."""
    @property
    def finger_names(self) -> list[str]: ...
    @property
    def time(self) -> float:
        """Time of the next tick, s."""
    @property
    def ticks(self) -> int: ...
    @property
    def control_period(self) -> float: ...
    @property
    def dt(self) -> float:
        """Physics step, s."""
    @property
    def substeps(self) -> int: ...
    def finger_index(self, key: FingerKey) -> int: ...
    def joints(self, finger: FingerKey) -> int: ...
    def tick(self, ticks: int = 1) -> None:
        """Advances ``ticks`` control periods with the setpoints held (GIL released). Checks
        for signals about every 10 ms of work: Ctrl-C raises ``KeyboardInterrupt`` (the loop
        stays at the last whole tick, usable)."""
    def set_position(self, finger: FingerKey, q_d: ArrayLike) -> None: ...
    def set_torque(self, finger: FingerKey, tau: ArrayLike) -> None: ...
    def set_external_torque(self, finger: FingerKey, tau: ArrayLike) -> None:
        """A torque on the joints (N·m) from outside (disturbance), held until changed."""
    def scenario_setpoints(self) -> None:
        """Sets every finger's setpoint and disturbance from the scenario's waveforms at the
        current time (``from_scenario`` loops only; what ``sinew simulate`` does each tick)."""
    def q(self, finger: FingerKey) -> Array:
        """True joint positions, rad (n,)."""
    def q_dot(self, finger: FingerKey) -> Array: ...
    def x(self, finger: FingerKey) -> Array:
        """True actuator positions, m (n+1,)."""
    def tensions(self, finger: FingerKey) -> Array:
        """Tensions sensed on the last tick (what the controller read), N (n+1,)."""
    def finger_tensions(self, finger: FingerKey) -> Array:
        """True tensions at the finger (after conduit friction), N (n+1,)."""
    def actuator_tensions(self, finger: FingerKey) -> Array:
        """True tensions at the actuator end of the conduits, N (n+1,) (``tensions`` is what
        the controller read, at its gauge side and with the scenario's noise)."""
    def tension_gauge(self, finger: FingerKey) -> str:
        """Where the finger's tension gauges sit, ``"actuator"`` or ``"finger"``: the
        constructor's ``tension_gauge``, else the hand file's, else the actuator side."""
    def measured_q(self, finger: FingerKey) -> Array:
        """Joint positions the controller read on the last tick, rad."""
    def command(self, finger: FingerKey) -> Command:
        """The controller's command of the last tick."""
    def torques(self, finger: FingerKey) -> Array:
        """R f of the sensed tensions, N·m (n,)."""
    # Co-simulation with another engine that steps the joints (``sinew.mujoco.Bridge``):
    # per control tick ``sync_joints``, ``control``, then ``substeps`` × (``substep``, the
    # engine's step), then ``count_tick``.
    def control(self) -> None:
        """The control half of a tick: read the sensors, tick the controllers, hold x_d."""
    def count_tick(self) -> None:
        """Counts one control tick done by hand, so that ``time`` advances."""
    def attach(
        self,
        qpos_index: Sequence[Sequence[int]],
        qvel_index: Sequence[Sequence[int]],
        ctrl_index: Sequence[Sequence[int]],
    ) -> None:
        """Per finger, the indices of its joints in the engine's qpos and qvel arrays and of
        its tendons' force inputs in its ctrl array."""
    def sync_joints(self, qpos: Array, qvel: Array) -> None:
        """Copies the engine's joint positions and velocities into the plant's state."""
    def substep(self, qpos: Array, qvel: Array, ctrl: Array) -> None:
        """``sync_joints``, one step of sinew's tendons and drives with the held commands, and
        the tensions at the finger (N) written into ``ctrl`` in place."""

def simulate_raw(
    path: str, duration: Optional[float] = None, units: str = "si", out_dir: Optional[str] = None
) -> tuple[str, list[dict[str, Any]], list[str]]:
    """Runs a scenario file: (summary JSON text, one dict per run of label, conduit_friction
    and fingers (each with names, bounds and the trace as arrays), warnings). Use
    ``sinew.simulate``. Checks for signals during the runs: Ctrl-C raises
    ``KeyboardInterrupt``."""

def design_radii(
    text: str,
    finger: str,
    lo: ArrayLike,
    hi: ArrayLike,
    radius_range: Optional[Tuple[float, float]] = None,
    keep_balanced: bool = False,
    name: str = "<string>",
) -> str:
    """The hand file ``text`` with finger ``finger``'s tendon radii optimised (COBYLA) for the
    capacity margin of the required torque box [lo, hi] (N·m) with the file's bounds, keeping
    each radius's sign and zeros, tendon-controllability and eq. 9 (and balance, eq. 11, with
    ``keep_balanced``); ``radius_range`` (m) bounds every |radius| (default ½ · the smallest,
    2 · the largest). Only the changed radius values differ from ``text`` (``sinew design``).
    Raises ``HandError`` when ``text`` does not load, ``ArgumentError`` for a bad box, range,
    finger or a finger with guide sites."""

def identify_raw(
    text: str,
    finger: str,
    columns: Any,
    fit: Optional[str] = None,
    tension_gauge: Optional[str] = None,
    name: str = "<string>",
) -> Tuple[str, str, Optional[Tuple[np.ndarray, np.ndarray]]]:
    """Identifies finger ``finger`` of the hand ``text`` from the log ``columns`` (a mapping
    of the CSV column names ``t_s``, ``q_<joint>_rad``, ``f_<tendon>_n``, ``x_<tendon>_m`` to
    1-D arrays): (the identification as JSON text, the corrected hand text, the excursion
    residuals (tendons, rows) with the file's and with the identified values, or None for a
    guided finger). Use
    ``sinew.identify``. Raises ``IdentifyError`` (``.column``, ``.row``), ``HandError`` or
    ``ArgumentError``."""

def excite_raw(
    text: str,
    finger: str,
    hand_ref: str,
    hold_s: float = 0.4,
    levels: int = 20,
    range_fraction: float = 0.7,
    control_rate_hz: float = 1000.0,
    name: str = "<string>",
) -> str:
    """The excitation scenario's text for finger ``finger`` of the hand ``text`` (naming the
    hand file ``hand_ref``). Use ``sinew.excite``. Raises ``HandError`` or ``ArgumentError``."""
