"""sinew.ClosedLoop and sinew.simulate: a hand in closed loop reaches its setpoint with its
tensions in bounds; a scenario stepped tick by tick from Python, and `sinew.simulate`, give
exactly what `sinew simulate` writes (CSV, JSON summary, warnings); bad scenario files raise
sinew.ScenarioError with the key."""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest

import sinew
from _cli import run_cli
from _hands import HANDS_DIR, parse_hand

PLANAR = HANDS_DIR / "examples" / "planar_2dof.urdf"
GRIPPER = HANDS_DIR / "examples" / "gripper_3finger.urdf"
STEP_RESPONSE = HANDS_DIR / "robonaut2" / "scenarios" / "step-response.toml"
GRIPPER_STEP = HANDS_DIR / "examples" / "scenarios" / "gripper-step.toml"

TICKS = 500


def _targets(path: Path, hand: sinew.Hand, fraction: float = 0.3):
    """Per finger, each joint at `fraction` of its URDF range (as the Rust tests step them)."""
    limits = parse_hand(path).limits
    return {
        f.name: np.array([limits[j][0] + fraction * (limits[j][1] - limits[j][0]) for j in f.joints])
        for f in hand
    }


@pytest.mark.parametrize("law", ["joint_space", "tendon_space"])
@pytest.mark.parametrize("path", [PLANAR, GRIPPER], ids=["planar_2dof", "gripper_3finger"])
def test_reaches_setpoint_in_bounds(path, law):
    hand = sinew.Hand.load(path)
    cl = sinew.ClosedLoop(hand, law)
    assert cl.finger_names == hand.finger_names
    assert cl.ticks == 0 and cl.time == 0.0
    assert cl.control_period == pytest.approx(1e-3)
    assert cl.substeps >= 1
    assert cl.dt * cl.substeps == pytest.approx(cl.control_period, rel=1e-12)
    targets = _targets(path, hand)
    start = {}
    for i, f in enumerate(hand):
        assert cl.finger_index(f.name) == i and cl.finger_index(i) == i
        assert cl.joints(f.name) == f.n and cl.joints(i) == f.n
        q0 = cl.q(f.name)
        assert q0.shape == (f.n,) and np.all(np.abs(q0) < 1e-3)
        start[f.name] = q0
        assert cl.x(i).shape == (f.n + 1,)
        # By index for the first finger, by name for the others.
        cl.set_position(i if i == 0 else f.name, targets[f.name])
    low = {f.name: np.inf for f in hand}
    high = {f.name: -np.inf for f in hand}
    for tick in range(TICKS):
        cl.tick()
        for f in hand:
            fs = cl.tensions(f.name)
            for arr in (fs, cl.q(f.name), cl.q_dot(f.name), cl.x(f.name), cl.finger_tensions(f.name), cl.measured_q(f.name)):
                assert np.all(np.isfinite(arr))
            if tick >= 50:  # after the first 50 ms, as the summary's in-bounds fraction
                low[f.name] = min(low[f.name], fs.min())
                high[f.name] = max(high[f.name], fs.max())
    assert cl.ticks == TICKS
    assert cl.time == pytest.approx(TICKS * cl.control_period, rel=1e-12)
    for f in hand:
        q = cl.q(f.name)
        step = targets[f.name] - start[f.name]
        # Every joint has covered most of its step.
        assert np.all(np.abs(targets[f.name] - q) <= 0.15 * np.abs(step)), (f.name, q, targets[f.name])
        assert low[f.name] >= 0.9 * f.f_min, (f.name, low[f.name])
        assert high[f.name] <= 1.1 * f.f_max, (f.name, high[f.name])
        cmd = cl.command(f.name)
        assert cmd.fault is None
        assert np.all(np.isfinite(cmd.x_d)) and cmd.x_d.shape == (f.n + 1,)
        np.testing.assert_allclose(cl.torques(f.name), f.R @ cl.tensions(f.name), rtol=1e-12, atol=1e-12)
    cl.tick(100)
    assert cl.ticks == TICKS + 100
    assert cl.time == pytest.approx((TICKS + 100) * cl.control_period, rel=1e-12)


def test_external_torque_deflects_the_joint():
    hand = sinew.Hand.load(PLANAR)
    cl = sinew.ClosedLoop(hand)
    cl.set_external_torque("finger", [0.05, 0.0])
    cl.tick(300)
    q = cl.q("finger")
    assert q[0] > 0.005
    cl.set_external_torque(0, [-0.05, 0.0])
    cl.tick(600)
    assert cl.q(0)[0] < -0.005


def test_conduit_friction_and_gravity_options():
    hand = sinew.Hand.load(PLANAR)
    a = sinew.ClosedLoop(hand, conduit_friction=False, gravity=(0.0, 0.0, -9.80665))
    b = sinew.ClosedLoop(hand)
    # The default gravity is standard gravity along −z (as Rust's PlantOptions::default()).
    g = sinew.ClosedLoop(hand, gravity=(0.0, 0.0, -9.80665))
    z = sinew.ClosedLoop(hand, gravity=(0.0, 0.0, 0.0))
    for cl in (a, b, g, z):
        cl.set_position(0, [0.3, 0.4])
        cl.tick(200)
    assert not np.array_equal(a.q(0), b.q(0))
    np.testing.assert_array_equal(b.q(0), g.q(0))
    assert not np.array_equal(b.q(0), z.q(0))
    q = np.array([0.2, 0.5])
    np.testing.assert_array_equal(hand.bias(0, q), hand.bias(0, q, gravity=(0.0, 0.0, -9.80665)))
    assert not np.array_equal(hand.bias(0, q), hand.bias(0, q, gravity=(0.0, 0.0, 0.0)))
    c = sinew.ClosedLoop(hand, control_period=2e-3)
    assert c.control_period == pytest.approx(2e-3)
    c.tick(10)
    assert c.time == pytest.approx(0.02)


def test_bad_setpoint_is_a_fault_and_setters_check_their_arguments():
    hand = sinew.Hand.load(GRIPPER)
    cl = sinew.ClosedLoop(hand)
    cl.tick(5)
    cl.set_position("hook", [float("nan")])
    x_before = cl.x("hook")
    cl.tick()
    fault = cl.command("hook").fault
    assert fault is not None and fault.kind == "non_finite" and fault.signal == "q_d"
    np.testing.assert_allclose(cl.command("hook").x_d, x_before, atol=1e-12)
    assert cl.command("left").fault is None
    cl.set_position("hook", [0.2])
    cl.tick()
    assert cl.command("hook").fault is None
    for key in ["pinky", 3, -10]:
        with pytest.raises((LookupError, ValueError)):
            cl.set_position(key, [0.1])
        with pytest.raises((LookupError, ValueError)):
            cl.q(key)
    with pytest.raises(ValueError):
        cl.set_position("hook", [0.1, 0.2])
    with pytest.raises(ValueError):
        cl.set_torque("thumb", np.zeros(3))
    with pytest.raises(ValueError):
        cl.set_external_torque("left", np.zeros(4))


# ---------------------------------------------------------------------------------------
# Scenario runs against `sinew simulate`.


def _read_csv(path: Path):
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], rows[1:]
    data = np.array([[float(v) for v in row] for row in body])
    return {name: data[:, i] for i, name in enumerate(header)}


def _slug(s: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]", "-", s)


def _cli_simulate(scenario: Path, out: Path, *extra):
    out.mkdir(parents=True, exist_ok=True)
    res = run_cli([*extra, "--json", "simulate", scenario, "--out", out])
    assert res.returncode == 0, res.stderr
    warnings = [line[len("warning: ") :] for line in res.stderr.splitlines() if line.startswith("warning: ")]
    return json.loads(res.stdout), warnings


@pytest.fixture(scope="module")
def cli_runs(tmp_path_factory):
    """`sinew simulate` of each scenario (once per module): (summary, warnings, out dir)."""
    cache = {}

    def get(scenario: Path, units: str = "si"):
        key = (scenario, units)
        if key not in cache:
            out = tmp_path_factory.mktemp(f"cli-{scenario.stem}-{units}")
            summary, warnings = _cli_simulate(scenario, out, "--units", units)
            cache[key] = (summary, warnings, out)
        return cache[key]

    return get


def _csv_of(out: Path, summary, label: str, finger: str):
    return _read_csv(out / f"{_slug(summary['scenario'])}-{_slug(label)}-{_slug(finger)}.csv")


def _columns(trace_csv, prefix, names, unit):
    return np.column_stack([trace_csv[f"{prefix}_{n}_{unit}"] for n in names])


def _close(a, b, what):
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9, err_msg=what)


@pytest.mark.parametrize(
    "scenario, run",
    [(STEP_RESPONSE, "tendon_space"), (STEP_RESPONSE, 2), (GRIPPER_STEP, "joint_space")],
    ids=["step-response:tendon_space", "step-response:2", "gripper-step:joint_space"],
)
def test_from_scenario_stepped_from_python_matches_cli(scenario, run, cli_runs):
    summary, _, out = cli_runs(scenario)
    labels = [r["label"] for r in summary["runs"]]
    label = run if isinstance(run, str) else labels[run]
    cl = sinew.ClosedLoop.from_scenario(scenario, run)
    fingers = cl.finger_names
    assert fingers == [f["name"] for f in summary["runs"][labels.index(label)]["fingers"]]
    hand = sinew.Hand.load(scenario.parent / parse_toml_hand(scenario))
    ref = {name: _csv_of(out, summary, label, name) for name in fingers}
    ticks = len(next(iter(ref.values()))["t_s"])
    rec = {name: {k: [] for k in ("t", "q", "x", "f", "f_d", "x_d", "tau", "tau_d", "alpha")} for name in fingers}
    for _ in range(ticks):
        cl.scenario_setpoints()
        t = cl.time
        for name in fingers:
            r = rec[name]
            r["t"].append(t)
            r["q"].append(cl.q(name))
            r["x"].append(cl.x(name))
        cl.tick()
        for name in fingers:
            r = rec[name]
            cmd = cl.command(name)
            r["f"].append(cl.tensions(name))
            r["tau"].append(cl.torques(name))
            r["f_d"].append(cmd.f_d)
            r["x_d"].append(cmd.x_d)
            r["tau_d"].append(cmd.tau_d)
            r["alpha"].append(cmd.alpha)
    assert cl.ticks == ticks
    for name in fingers:
        joints, tendons = hand[name].joints, hand[name].tendons
        c, r = ref[name], {k: np.array(v) for k, v in rec[name].items()}
        _close(r["t"], c["t_s"], "t")
        _close(r["q"], _columns(c, "q", joints, "rad"), f"{name}: q")
        _close(r["tau"], _columns(c, "tau", joints, "nm"), f"{name}: tau")
        _close(r["tau_d"], _columns(c, "tau_d", joints, "nm"), f"{name}: tau_d")
        _close(r["f"], _columns(c, "f", tendons, "n"), f"{name}: f")
        _close(r["f_d"], _columns(c, "f_d", tendons, "n"), f"{name}: f_d")
        _close(r["x"], _columns(c, "x", tendons, "m"), f"{name}: x")
        _close(r["x_d"], _columns(c, "x_d", tendons, "m"), f"{name}: x_d")
        _close(r["alpha"], c["alpha"], f"{name}: alpha")
        # The run does something: the joints move.
        assert np.ptp(r["q"], axis=0).max() > 0.1


def parse_toml_hand(scenario: Path) -> str:
    m = re.search(r'^hand\s*=\s*"([^"]+)"', scenario.read_text(encoding="utf-8"), re.M)
    return m.group(1)


def test_from_scenario_run_by_index_and_label():
    a = sinew.ClosedLoop.from_scenario(STEP_RESPONSE, 1)
    b = sinew.ClosedLoop.from_scenario(str(STEP_RESPONSE), "joint_space")
    for cl in (a, b):
        for _ in range(600):
            cl.scenario_setpoints()
            cl.tick()
    np.testing.assert_array_equal(a.q("index"), b.q("index"))
    assert a.q("index")[2] > 0.1  # the 90° step of the medial joint started at 0.5 s
    for bad in [99, "no_such_run", -10]:  # step-response.toml has 9 runs
        with pytest.raises((LookupError, ValueError)):
            sinew.ClosedLoop.from_scenario(STEP_RESPONSE, bad)


def test_from_scenario_setpoints_start_at_zero():
    cl = sinew.ClosedLoop.from_scenario(STEP_RESPONSE, 0)
    held = sinew.ClosedLoop.from_scenario(STEP_RESPONSE, 0)
    for _ in range(700):
        cl.scenario_setpoints()
        cl.tick()
    held.tick(700)
    assert abs(held.q("index")[2]) < 0.05 < cl.q("index")[2]


def _trace_matches_csv(trace, c, force="n", torque="nm", length="m"):
    assert isinstance(trace, sinew.Trace)
    j, k = trace.joints, trace.tendons
    _close(trace.t, c["t_s"], "t")
    for name, prefix, names, unit in [
        ("q", "q", j, "rad"),
        ("q_d", "q_d", j, "rad"),
        ("tau", "tau", j, torque),
        ("tau_d", "tau_d", j, torque),
        ("f", "f", k, force),
        ("f_d", "f_d", k, force),
        ("x", "x", k, length),
        ("x_d", "x_d", k, length),
    ]:
        arr = getattr(trace, name)
        assert arr.shape == (len(trace.t), len(names)), name
        _close(arr, _columns(c, prefix, names, unit), f"{trace.name}: {name}")
    _close(trace.alpha, c["alpha"], "alpha")
    assert trace.fault.shape == trace.t.shape and trace.fault.dtype == np.bool_
    assert trace.f_finger.shape == trace.f.shape and np.all(np.isfinite(trace.f_finger))
    assert trace.tau_ref.shape == trace.q.shape


@pytest.mark.parametrize("scenario", [STEP_RESPONSE, GRIPPER_STEP], ids=["step-response", "gripper-step"])
def test_simulate_matches_cli(scenario, cli_runs, tmp_path):
    summary, warnings, out = cli_runs(scenario)
    sim = sinew.simulate(scenario, out_dir=tmp_path)
    assert isinstance(sim, sinew.Simulation)
    assert sim.summary == summary
    assert sim.warnings == warnings
    assert [r.label for r in sim.runs] == [r["label"] for r in summary["runs"]]
    assert [r.controller for r in sim.runs] == [r["controller"] for r in summary["runs"]]
    assert [r.conduit_friction for r in sim.runs] == [r["conduit_friction"] for r in summary["runs"]]
    assert [r.taut_guard for r in sim.runs] == [r["taut_guard"] for r in summary["runs"]]
    assert [r.tension_gauge for r in sim.runs] == [r["tension_gauge"] for r in summary["runs"]]
    for run, rs in zip(sim.runs, summary["runs"]):
        assert [t.tension_gauge for t in run.traces.values()] == [f["tension_gauge"] for f in rs["fingers"]]
    # The summary names each finger's position integrator in SI keys; the Trace in the
    # package's.
    for run, rs in zip(sim.runs, summary["runs"]):
        for trace, fs in zip(run.traces.values(), rs["fingers"]):
            p = fs["position_integrator"]
            want = None if p is None else {"rate": p["rate_per_s"], "limit": p["limit_rad"]}
            assert trace.position_integrator == want
    # step-response.toml keeps Table I's gains: the paper's laws, no position integrator;
    # gripper-step.toml derives its gains, and with them the integrator.
    derived = scenario == GRIPPER_STEP
    assert all(
        (f["position_integrator"] is not None) == derived for r in summary["runs"] for f in r["fingers"]
    )
    hand = sinew.Hand.load(scenario.parent / parse_toml_hand(scenario))
    for run, rs in zip(sim.runs, summary["runs"]):
        assert list(run.traces) == [f["name"] for f in rs["fingers"]]
        for name, trace in run.traces.items():
            assert trace.name == name
            assert trace.joints == hand[name].joints and trace.tendons == hand[name].tendons
            fs = [f for f in rs["fingers"] if f["name"] == name][0]
            assert (trace.f_min, trace.f_max) == (fs["f_min_n"], fs["f_max_n"])
            assert trace.mode == "stiffness"
            _trace_matches_csv(trace, _csv_of(out, summary, run.label, name))
            assert int(trace.fault.sum()) == fs["fault_ticks"]
            assert np.nanmin(trace.f) == fs["tension_min_n"]
    # out_dir: the CLI's files, byte for byte (CSV and summary).
    cli_files = sorted(p.name for p in out.iterdir())
    assert sorted(p.name for p in tmp_path.iterdir()) == cli_files
    for name in cli_files:
        if name.endswith(".csv") or name.endswith(".json"):
            assert (tmp_path / name).read_bytes() == (out / name).read_bytes(), name
    assert sim.trace(0, 0) is list(sim.runs[0].traces.values())[0]
    assert sim.run(sim.runs[-1].label) is sim.runs[-1]


def _shortened(scenario: Path, tmp_path: Path, duration: float) -> Path:
    text = scenario.read_text(encoding="utf-8")
    hand = (scenario.parent / parse_toml_hand(scenario)).resolve().as_posix()
    text = re.sub(r'^hand\s*=.*$', f'hand = "{hand}"', text, count=1, flags=re.M)
    text, count = re.subn(r"^duration_s\s*=.*$", f"duration_s = {duration!r}", text, count=1, flags=re.M)
    assert count == 1
    target = tmp_path / scenario.name
    target.write_text(text, encoding="utf-8")
    return target


def test_simulate_duration_override(tmp_path):
    short = _shortened(STEP_RESPONSE, tmp_path, 1.25)
    summary, warnings = _cli_simulate(short, tmp_path / "cli")
    sim = sinew.simulate(STEP_RESPONSE, duration=1.25)
    assert sim.summary == summary
    assert sim.warnings == warnings
    for run in sim.runs:
        for name, trace in run.traces.items():
            assert len(trace.t) == 1250
            _trace_matches_csv(trace, _csv_of(tmp_path / "cli", summary, run.label, name))
    for bad in [0.0, -1.0, float("nan"), float("inf"), 1e300]:
        with pytest.raises(sinew.ScenarioError):
            sinew.simulate(STEP_RESPONSE, duration=bad)


def test_simulate_imperial(cli_runs):
    summary, _, out = cli_runs(GRIPPER_STEP, "imperial")
    sim = sinew.simulate(GRIPPER_STEP, units="imperial")
    assert sim.summary == summary
    assert "imperial" in sim.summary["units"]
    si = sinew.simulate(GRIPPER_STEP)
    for run, run_si in zip(sim.runs, si.runs):
        for name, trace in run.traces.items():
            _trace_matches_csv(trace, _csv_of(out, summary, run.label, name), force="lbf", torque="inlbf", length="in")
            _close(trace.f, run_si.traces[name].f / sinew.units.NEWTONS_PER_LBF, "f in lbf")
            _close(trace.q, run_si.traces[name].q, "q stays rad")
    with pytest.raises((ValueError, sinew.SinewError)):
        sinew.simulate(GRIPPER_STEP, units="furlongs")


def test_frame():
    pd = pytest.importorskip("pandas")
    sim = sinew.simulate(GRIPPER_STEP, duration=0.2)
    trace = sim.trace("tendon_space", "thumb")
    frame = sim.frame("tendon_space", "thumb")
    assert isinstance(frame, pd.DataFrame)
    assert frame.index.name == "t" and len(frame) == 200
    np.testing.assert_array_equal(frame.index.to_numpy(), trace.t)
    for i, joint in enumerate(trace.joints):
        np.testing.assert_array_equal(frame[f"q[{joint}]"].to_numpy(), trace.q[:, i])
        np.testing.assert_array_equal(frame[f"tau_d[{joint}]"].to_numpy(), trace.tau_d[:, i])
    for k, tendon in enumerate(trace.tendons):
        np.testing.assert_array_equal(frame[f"f[{tendon}]"].to_numpy(), trace.f[:, k])
    np.testing.assert_array_equal(frame["alpha"].to_numpy(), trace.alpha)
    assert frame.shape[1] == 5 * len(trace.joints) + 5 * len(trace.tendons) + 2


# ---------------------------------------------------------------------------------------
# Bad scenario files.


def _variant(tmp_path: Path, replace, name="bad.toml") -> Path:
    text = _shortened(STEP_RESPONSE, tmp_path, 0.1).read_text(encoding="utf-8")
    old, new = replace
    assert old in text
    target = tmp_path / name
    target.write_text(text.replace(old, new, 1), encoding="utf-8")
    return target


@pytest.mark.parametrize(
    "replace, key",
    [
        (("duration_s = 0.1", 'duration_s = "long"'), "duration_s"),  # wrong type
        (("duration_s = 0.1", "duration_s = -1.0"), "duration_s"),
        (('mode = "stiffness"', 'mode = "wiggle"'), "fingers[0].mode"),
        (("stiffness_nm_per_rad = [1.942066, 1.294711, 1.294711]", "stiffness_nm_per_rad = [1.0, 2.0]"), "fingers[0].stiffness_nm_per_rad"),
        (("seed = 1", "seed = 1\nbogus = 3"), "bogus"),  # unknown key
        (('controller = "tendon_space"', 'controller = "pid"'), "runs[0].controller"),
        (('joint = "index_medial"', 'joint = "index_distal"'), "fingers[0].setpoints[1].joint"),
        (("control_rate_hz = 1000", "control_rate_hz = 3000"), "control_rate_hz"),
        (('name = "index"', 'name = "pinky"'), "fingers[0].name"),
    ],
    ids=["wrong-type", "negative-duration", "unknown-mode", "stiffness-length", "unknown-key", "unknown-controller", "unknown-joint", "rate-ratio", "unknown-finger"],
)
def test_scenario_error_names_the_key(tmp_path, replace, key):
    path = _variant(tmp_path, replace)
    for call in (lambda: sinew.simulate(path), lambda: sinew.ClosedLoop.from_scenario(path, 0)):
        with pytest.raises(sinew.ScenarioError) as info:
            call()
        err = info.value
        assert isinstance(err, ValueError) and isinstance(err, sinew.SinewError)
        assert err.key == key, str(err)
        assert key in str(err)
    res = run_cli(["simulate", path, "--out", tmp_path / "out"])
    assert res.returncode == 1 and f"`{key}`" in res.stderr


def test_scenario_missing_key(tmp_path):
    path = _variant(tmp_path, ("duration_s = 0.1\n", ""))
    with pytest.raises(sinew.ScenarioError) as info:
        sinew.simulate(path)
    assert "duration_s" in str(info.value)
    assert info.value.key in (None, "duration_s")


def test_scenario_missing_file_and_bad_hand(tmp_path):
    with pytest.raises(sinew.ScenarioError) as info:
        sinew.simulate(tmp_path / "nothing.toml")
    assert info.value.key is None
    broken = tmp_path / "hand.urdf"
    hand_text = PLANAR.read_text(encoding="utf-8")
    at = hand_text.index('radius="', hand_text.index("<sinew:route"))
    broken.write_text(hand_text[:at] + "radious" + hand_text[at + len("radius") :], encoding="utf-8")
    text = _shortened(STEP_RESPONSE, tmp_path, 0.1).read_text(encoding="utf-8")
    text = re.sub(r'^hand\s*=.*$', 'hand = "hand.urdf"', text, count=1, flags=re.M)
    path = tmp_path / "bad-hand.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises((sinew.ScenarioError, sinew.HandError)) as info:
        sinew.ClosedLoop.from_scenario(path)
    assert "radious" in str(info.value)
    if isinstance(info.value, sinew.ScenarioError):
        assert info.value.key == "hand"


def test_per_finger_controller_options_in_a_closed_loop():
    """ClosedLoop(hand, fingers={...}) sets a finger's mode and gains; the others keep the
    defaults. In torque mode against nothing the finger's sensed torque follows τ."""
    hand = sinew.Hand.load(HANDS_DIR / "examples" / "gripper_3finger.urdf")
    cl = sinew.ClosedLoop(hand, fingers={"hook": {"mode": "torque"}, "left": {"gains": {"k_d": 0.004}}})
    ref = sinew.ClosedLoop(hand)
    tau = np.array([0.05])
    cl.set_torque("hook", tau)
    cl.set_position("left", [0.2, 0.2])
    ref.set_position("left", [0.2, 0.2])
    cl.tick(300)
    ref.tick(300)
    # hook: the commanded torque (torque mode), not a stiffness law about q_d = 0.
    np.testing.assert_allclose(cl.command("hook").tau_d, tau, rtol=1e-12)
    assert ref.command("hook").tau_d[0] != pytest.approx(0.05)
    # left: other gains, so another trajectory; the thumb, untouched, is identical.
    assert not np.array_equal(cl.q("left"), ref.q("left"))
    np.testing.assert_array_equal(cl.q("thumb"), ref.q("thumb"))
    # Per-finger options start from the same defaults as the loop's own (position
    # integrator included); switching the integrator off changes that finger only.
    base = sinew.ClosedLoop(hand)
    same = sinew.ClosedLoop(hand, fingers={"hook": {}})
    off = sinew.ClosedLoop(hand, fingers={"hook": {"position_integrator": False}})
    for loop in (base, same, off):
        loop.set_position("hook", [0.5])
        loop.set_position("left", [0.2, 0.2])
        loop.tick(600)
    np.testing.assert_array_equal(same.q("hook"), base.q("hook"))
    assert not np.array_equal(off.q("hook"), base.q("hook"))
    np.testing.assert_array_equal(off.q("left"), base.q("left"))
    with pytest.raises(sinew.ControlError, match="position_integrator must be"):
        sinew.ClosedLoop(hand, fingers={"hook": {"position_integrator": "on"}})
    with pytest.raises(sinew.ControlError, match="no finger"):
        sinew.ClosedLoop(hand, fingers={"pinky": {"mode": "torque"}})
    with pytest.raises(sinew.ControlError, match="unknown torque mode: use one of stiffness, impedance, torque"):
        sinew.ClosedLoop(hand, fingers={"hook": {"mode": "wiggle"}})


def test_tension_gauge_side():
    """``tension_gauge`` picks which end of the conduits the controllers read: the actuator
    end by default, the finger end with ``"finger"``; with conduit friction and moving
    tendons the two differ, without friction they agree."""
    hand = sinew.Hand.load(HANDS_DIR / "examples" / "gripper_3finger.urdf")
    loops = {g: sinew.ClosedLoop(hand, tension_gauge=g) for g in ("actuator", "finger")}
    loops["default"] = sinew.ClosedLoop(hand)
    for loop in loops.values():
        loop.set_position("left", [0.4, 0.6])
    differ = 0.0
    for _ in range(150):
        for gauge, loop in loops.items():
            # A tick reads the (ideal) sensors on the state it starts from.
            side = loop.finger_tensions("left") if gauge == "finger" else loop.actuator_tensions("left")
            other = loop.actuator_tensions("left") if gauge == "finger" else loop.finger_tensions("left")
            loop.tick()
            np.testing.assert_array_equal(loop.tensions("left"), side)
            differ = max(differ, float(np.max(np.abs(side - other))))
    np.testing.assert_array_equal(loops["default"].q("left"), loops["actuator"].q("left"))
    assert not np.array_equal(loops["finger"].q("left"), loops["actuator"].q("left"))
    assert differ > 0.1, f"conduit friction should separate the two ends, {differ} N"
    assert [loops["default"].tension_gauge(f) for f in ("left", "thumb", "hook")] == ["actuator"] * 3
    assert loops["finger"].tension_gauge("left") == "finger"
    with pytest.raises(sinew.SimulationError, match="tension_gauge"):
        sinew.ClosedLoop(hand, tension_gauge="palm")
    # A hand file that puts the gauges at the finger (Robonaut-2's) is honoured by default and
    # can be overridden.
    r2 = sinew.Hand.load(HANDS_DIR / "robonaut2" / "hand.urdf")
    assert [sinew.ClosedLoop(r2).tension_gauge(f) for f in ("index", "middle")] == ["finger"] * 2
    assert sinew.ClosedLoop(r2, tension_gauge="actuator").tension_gauge("index") == "actuator"


def test_implicit_integrator():
    """``integrator="implicit"`` takes one 1 ms physics step per control tick and follows the
    default 0.1 ms plant closely on a step; an unknown name lists the accepted ones."""
    hand = sinew.Hand.load(HANDS_DIR / "examples" / "gripper_3finger.urdf")
    fast = sinew.ClosedLoop(hand, integrator="implicit")
    ref = sinew.ClosedLoop(hand)
    assert fast.dt == pytest.approx(1e-3) and ref.dt == pytest.approx(1e-4)
    for loop in (fast, ref):
        loop.set_position("left", [0.4, 0.6])
        loop.tick(500)
    np.testing.assert_allclose(fast.q("left"), ref.q("left"), atol=0.01)
    assert not np.array_equal(fast.q("left"), ref.q("left"))
    with pytest.raises(sinew.SimulationError, match="unknown integrator: use one of semi_implicit, implicit"):
        sinew.ClosedLoop(hand, integrator="rk4")
