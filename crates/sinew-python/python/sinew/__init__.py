"""sinew: robot fingers driven by n + 1 pull-only tendons, from Python.

Hand files (URDF with tendon annotations) load into validated fingers (``Hand.load``); each
finger's tendon map R, W, A = R⁺ and a = W⁺ are numpy arrays. ``Distributor`` distributes
joint torques to tensions within [f_min, f_max] without linear programming (Sec. II of
Abdallah et al.), one vector or a whole batch at a time. ``FingerController`` and
``HandController`` run the paper's tendon-space and joint-space laws (Sec. III).
``ClosedLoop`` steps a simulated hand tick by tick; ``simulate`` runs a scenario file.

Everything is SI (m, N, N·m, rad, s); ``sinew.units`` converts the paper's inches and pounds.
See ``docs/python.md`` in the repository."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Union

import numpy as np

from . import units
from ._sinew import (
    GAIN_NAMES,
    MAX_JOINTS,
    ClosedLoop,
    Command,
    Distributor,
    Fault,
    Finger,
    FingerController,
    Hand,
    HandController,
    __version__,
    design_radii,
    excite_raw,
    identify_raw,
    simulate_raw,
)
from .errors import (
    ArgumentError,
    ArgumentIndexError,
    ArgumentKeyError,
    ArgumentOverflowError,
    ArgumentTypeError,
    ControlError,
    DistributionError,
    HandError,
    IdentifyError,
    ModelError,
    ScenarioError,
    SimulationError,
    SinewError,
    guard_class,
    guarded,
)

# Every entry point raises sinew's exception classes for bad input (the plain TypeError,
# ValueError, OverflowError, IndexError and KeyError of argument conversion become their
# ``Argument…Error`` subclasses, which derive from both): ``except SinewError`` catches all.
for _cls in (ClosedLoop, Distributor, Finger, FingerController, Hand, HandController):
    guard_class(_cls)
simulate_raw = guarded(simulate_raw)
design_radii = guarded(design_radii)
identify_raw = guarded(identify_raw)
excite_raw = guarded(excite_raw)

#: Per-sample trace columns holding one value per joint.
JOINT_COLUMNS = ("q", "q_d", "tau", "tau_d", "tau_ref")
#: Per-sample trace columns holding one value per tendon.
TENDON_COLUMNS = ("f", "f_finger", "f_d", "x", "x_d")


@dataclass
class Trace:
    """One finger's time series from a scenario run, SI (or the units ``simulate`` was asked
    for), one row per control tick.

    ``t`` (N,) s; ``q``, ``q_d`` (N, n) rad; ``tau`` (R f of the sensed tensions), ``tau_d``,
    ``tau_ref`` (N, n) N·m; ``f`` (sensed), ``f_finger`` (at the finger), ``f_d`` (N, n+1) N;
    ``x``, ``x_d`` (N, n+1) m; ``alpha`` (N,); ``fault`` (N,) bool. ``tension_gauge`` says
    which end of the conduits ``f`` was read at (``"actuator"`` or ``"finger"``);
    ``position_integrator`` is the finger's (``{"rate": 1/s, "limit": rad}``, None when off)."""

    name: str
    joints: List[str]
    tendons: List[str]
    mode: str
    tension_gauge: str
    position_integrator: Optional[Dict[str, float]]
    f_min: float
    f_max: float
    t: np.ndarray
    q: np.ndarray
    q_d: np.ndarray
    tau: np.ndarray
    tau_d: np.ndarray
    tau_ref: np.ndarray
    f: np.ndarray
    f_finger: np.ndarray
    f_d: np.ndarray
    x: np.ndarray
    x_d: np.ndarray
    alpha: np.ndarray
    fault: np.ndarray

    def to_frame(self) -> Any:
        """The trace as a pandas DataFrame indexed by ``t``, one column per joint or tendon
        and quantity (``q[mcp]``, ``f[flexor]``, …). Needs pandas (``pip install pandas``)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError(
                "Trace.to_frame needs pandas, which is not installed: pip install pandas"
            ) from e
        columns: Dict[str, np.ndarray] = {}
        for name in JOINT_COLUMNS:
            values = getattr(self, name)
            for j, joint in enumerate(self.joints):
                columns[f"{name}[{joint}]"] = values[:, j]
        for name in TENDON_COLUMNS:
            values = getattr(self, name)
            for k, tendon in enumerate(self.tendons):
                columns[f"{name}[{tendon}]"] = values[:, k]
        columns["alpha"] = self.alpha
        columns["fault"] = self.fault
        return pd.DataFrame(columns, index=pd.Index(self.t, name="t"))


@dataclass
class Run:
    """One run of a scenario: its label, whether conduit friction was on, where the run put
    every finger's tension gauges (``"actuator"`` or ``"finger"``; None: as each finger's hand
    file says, see ``Trace.tension_gauge``), whether the taut guard was on, and one trace per
    finger by name (each with its position integrator)."""

    label: str
    controller: str
    conduit_friction: bool
    tension_gauge: Optional[str] = None
    taut_guard: bool = True
    traces: Dict[str, Trace] = field(default_factory=dict)


@dataclass
class Simulation:
    """What ``simulate`` returns: the summary (the same dict as ``sinew simulate --json``
    prints), the runs in file order, and the scenario's warnings."""

    summary: Dict[str, Any]
    runs: List[Run]
    warnings: List[str]

    def run(self, key: Union[int, str] = 0) -> Run:
        """A run by index or label (``ArgumentIndexError``/``ArgumentKeyError`` if none)."""
        if isinstance(key, int):
            if not -len(self.runs) <= key < len(self.runs):
                raise ArgumentIndexError(f"run index {key} is out of range: there are {len(self.runs)} runs")
            return self.runs[key]
        for r in self.runs:
            if r.label == key:
                return r
        labels = ", ".join(r.label for r in self.runs)
        raise ArgumentKeyError(f"no run labelled {key!r}; the runs are: {labels}")

    def trace(self, run: Union[int, str] = 0, finger: Union[int, str] = 0) -> Trace:
        """One finger's trace of one run (each by index or name)."""
        r = self.run(run)
        if isinstance(finger, int):
            traces = list(r.traces.values())
            if not -len(traces) <= finger < len(traces):
                raise ArgumentIndexError(
                    f"finger index {finger} is out of range: run {r.label!r} has {len(traces)} fingers"
                )
            return traces[finger]
        try:
            return r.traces[finger]
        except KeyError:
            names = ", ".join(r.traces)
            raise ArgumentKeyError(f"no finger {finger!r} in run {r.label!r}; the fingers are: {names}") from None

    def frame(self, run: Union[int, str] = 0, finger: Union[int, str] = 0) -> Any:
        """``trace(run, finger).to_frame()``: a pandas DataFrame (needs pandas)."""
        return self.trace(run, finger).to_frame()


@guarded
def simulate(
    path: Union[str, "os.PathLike[str]"],
    *,
    duration: Optional[float] = None,
    units: str = "si",
    out_dir: Union[None, str, "os.PathLike[str]"] = None,
) -> Simulation:
    """Runs every run of a scenario file, as ``sinew simulate`` does.

    ``duration`` (s) overrides the file's; ``units="imperial"`` gives the summary and traces in
    lbf, in·lbf and in (as ``--units imperial``); ``out_dir`` also writes the CLI's outputs
    there (summary.json, one CSV and one PNG per finger and run). Returns a ``Simulation``:
    ``.summary`` (dict), ``.runs`` (traces as numpy arrays), ``.frame(run, finger)`` (a pandas
    DataFrame, if pandas is installed). Raises ``ScenarioError``, ``HandError`` or
    ``SimulationError``."""
    summary_json, raw_runs, warnings = simulate_raw(
        os.fspath(path),
        duration,
        units,
        None if out_dir is None else os.fspath(out_dir),
    )
    import json

    runs = []
    for r in raw_runs:
        run = Run(
            label=r["label"],
            controller=r["controller"],
            conduit_friction=r["conduit_friction"],
            tension_gauge=r["tension_gauge"],
            taut_guard=r["taut_guard"],
        )
        for tr in r["fingers"]:
            run.traces[tr["name"]] = Trace(**tr)
        runs.append(run)
    return Simulation(summary=json.loads(summary_json), runs=runs, warnings=list(warnings))


@dataclass
class Identification:
    """What ``sinew.identify`` found for one finger (SI units).

    ``radii`` (n, n+1) m, ``stiffness`` (n+1,) N/m, ``friction`` (n+1,) conduit μ, ``offsets``
    (n+1,) N (the gauge reads f + offset; zero along the combinations the log cannot
    determine) and ``excursion_offsets`` (n+1,) m, each with its 1σ standard error in
    ``std_errors[name]`` (0 where not fitted); ``residual_rms`` (n+1,) m of each tendon's
    excursion equation; ``condition`` the largest condition number of the tendons'
    regressions (≳ 10⁴: weakly excited); ``undetermined`` the parameters the log cannot
    determine, named (their values stay the file's); ``warnings``; ``text`` the hand file
    with the identified values (every other byte unchanged); ``report`` the whole result as
    ``sinew identify --json`` prints it (per-estimate file values, the guide sites of a
    guided finger, the unobservable offset directions); ``residuals`` (n+1, N) m, each
    tendon's excursion-equation residual along the log with the identified values, and
    ``nominal_residuals`` the same with the file's (its constant c_k alone fitted), both None
    for a finger with guide sites."""

    finger: str
    joints: List[str]
    tendons: List[str]
    radii: np.ndarray
    stiffness: np.ndarray
    friction: np.ndarray
    offsets: np.ndarray
    excursion_offsets: np.ndarray
    std_errors: Dict[str, np.ndarray]
    residual_rms: np.ndarray
    condition: float
    undetermined: List[str]
    warnings: List[str]
    text: str
    report: Dict[str, Any]
    residuals: Optional[np.ndarray] = None
    nominal_residuals: Optional[np.ndarray] = None


def _log_columns(log: Any) -> Any:
    """``log`` as a mapping of CSV column names to arrays: a ``Trace`` is renamed
    (``q[j]`` → ``q_j_rad``, …); a DataFrame whose time is its index gets ``t_s`` from it."""
    if isinstance(log, Trace):
        cols: Dict[str, np.ndarray] = {"t_s": log.t}
        for j, joint in enumerate(log.joints):
            cols[f"q_{joint}_rad"] = log.q[:, j]
        for k, tendon in enumerate(log.tendons):
            cols[f"f_{tendon}_n"] = log.f[:, k]
            cols[f"x_{tendon}_m"] = log.x[:, k]
        return cols
    index = getattr(log, "index", None)
    columns = getattr(log, "columns", None)
    if index is not None and columns is not None and "t_s" not in columns:
        if getattr(index, "name", None) in ("t_s", "t"):
            cols = {str(c): log[c].to_numpy() for c in columns}
            cols["t_s"] = index.to_numpy()
            return cols
    return log


@guarded
def excite(
    hand: Union[str, "os.PathLike[str]"],
    finger: str,
    *,
    hand_ref: Optional[str] = None,
    hold_s: float = 0.4,
    levels: int = 20,
    range_fraction: float = 0.7,
    control_rate_hz: float = 1000.0,
) -> str:
    """The text of a scenario file (``docs/scenarios.md``) that excites every parameter
    ``identify`` fits, as ``sinew excite`` writes it: each joint of ``finger`` steps through
    ``levels`` setpoints across the middle ``range_fraction`` of its range, one every
    ``hold_s`` s. ``hand_ref`` is how the scenario names the hand file (default: ``hand``
    as given; a relative path is taken from the scenario's folder). Run it with
    ``sinew.simulate`` and pass the finger's trace to ``identify``."""
    name = os.fspath(hand)
    with open(name, encoding="utf-8") as fh:
        text = fh.read()
    return excite_raw(
        text,
        finger,
        name if hand_ref is None else hand_ref,
        hold_s,
        levels,
        range_fraction,
        control_rate_hz,
        name,
    )


@guarded
def identify(
    log: Any,
    hand: Union[str, "os.PathLike[str]"],
    finger: str,
    *,
    fit: Union[None, str, List[str]] = None,
    tension_gauge: Optional[str] = None,
    text: Optional[str] = None,
) -> Identification:
    """Identifies finger ``finger`` of the hand file ``hand`` from the logged motion ``log``,
    as ``sinew identify`` does (``docs/identification.md``).

    ``log`` is a pandas DataFrame (e.g. ``pd.read_csv`` of the CSV ``sinew simulate`` or a
    hand's logger writes), a dict of 1-D arrays with the same column names (``t_s``,
    ``q_<joint>_rad``, ``f_<tendon>_n``, ``x_<tendon>_m``; others ignored), or a ``Trace``.
    ``fit`` names what to fit (``"radii,stiffness"`` or a list of ``radii``, ``sites``,
    ``stiffness``, ``offsets``, ``friction``; default all that apply); ``tension_gauge``
    (``"actuator"`` or ``"finger"``) overrides where the file says the gauges sat; ``text``
    is the hand file's text when it is not to be read from ``hand`` (then ``hand`` only
    names it in messages). Raises ``IdentifyError`` for a bad log (``.column``, ``.row``)
    or a log that determines nothing, ``HandError`` for the hand file, ``ArgumentError`` for
    a bad ``finger``, ``fit`` or ``tension_gauge``."""
    import json

    name = os.fspath(hand)
    if text is None:
        with open(name, encoding="utf-8") as fh:
            text = fh.read()
    if isinstance(fit, (list, tuple)):
        fit = ",".join(fit)
    report_json, corrected, residuals = identify_raw(
        text, finger, _log_columns(log), fit, tension_gauge, name
    )
    report = json.loads(report_json)
    joints = list(report["joints"])
    tendons = [t["name"] for t in report["tendons"]]
    n, m = len(joints), len(tendons)

    def per_tendon(key: str, field: str) -> np.ndarray:
        return np.array([t[key][field] for t in report["tendons"]], dtype=float)

    radii = np.zeros((n, m))
    radii_se = np.zeros((n, m))
    for k, t in enumerate(report["tendons"]):
        for r in t["radii_m"]:
            i = joints.index(r["joint"])
            radii[i, k] = r["estimate"]["value"]
            radii_se[i, k] = r["estimate"]["std_error"]
    offsets = report["offsets"]
    off = np.zeros(m) if offsets is None else np.array([o["value"] for o in offsets["offsets_n"]])
    off_se = (
        np.zeros(m) if offsets is None else np.array([o["std_error"] for o in offsets["offsets_n"]])
    )
    return Identification(
        finger=report["finger"],
        joints=joints,
        tendons=tendons,
        radii=radii,
        stiffness=per_tendon("stiffness_n_per_m", "value"),
        friction=per_tendon("conduit_friction", "value"),
        offsets=off,
        excursion_offsets=per_tendon("excursion_offset_m", "value"),
        std_errors={
            "radii": radii_se,
            "stiffness": per_tendon("stiffness_n_per_m", "std_error"),
            "friction": per_tendon("conduit_friction", "std_error"),
            "offsets": off_se,
            "excursion_offsets": per_tendon("excursion_offset_m", "std_error"),
        },
        residual_rms=np.array([t["residual_rms_m"] for t in report["tendons"]]),
        condition=float(report["condition"]),
        undetermined=list(report["undetermined"]),
        warnings=list(report["warnings"]),
        text=corrected,
        report=report,
        nominal_residuals=None if residuals is None else residuals[0],
        residuals=None if residuals is None else residuals[1],
    )


__all__ = [
    "GAIN_NAMES",
    "MAX_JOINTS",
    "ArgumentError",
    "ArgumentIndexError",
    "ArgumentKeyError",
    "ArgumentOverflowError",
    "ArgumentTypeError",
    "ClosedLoop",
    "Command",
    "ControlError",
    "DistributionError",
    "Distributor",
    "Fault",
    "Finger",
    "FingerController",
    "Hand",
    "HandController",
    "HandError",
    "IdentifyError",
    "Identification",
    "ModelError",
    "Run",
    "ScenarioError",
    "Simulation",
    "SimulationError",
    "SinewError",
    "design_radii",
    "excite",
    "identify",
    "Trace",
    "__version__",
    "simulate",
    "units",
]
