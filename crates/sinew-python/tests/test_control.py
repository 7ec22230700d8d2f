"""sinew.FingerController and sinew.HandController: every law and torque mode on fingers of
several hands, the laws' equations checked on the returned commands, faults as values, the
derived default gains against a numpy re-derivation of docs/controllers.md ("Default gains
for any finger"), Table I, overrides and errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import sinew
from _hands import DEFAULT_TENDON_STIFFNESS, HANDS_DIR, ROOT, hand_files, null_vector, p_inverse, parse_hand

LAWS = ["tendon_space", "joint_space", "tendon_space_pi", "joint_space_pi"]
MODES = ["stiffness", "impedance", "torque"]

GAIN_KEYS = {
    "tendon_space": {"k_p", "k_d"},
    "joint_space": {"k_p", "k_p_internal", "k_d"},
    "tendon_space_pi": {"k_p", "k_i", "k_d", "windup"},
    "joint_space_pi": {"k_p", "k_p_internal", "k_i", "k_i_internal", "k_d", "windup_joint", "windup_internal"},
}

# (hand file, finger): n = 1, 2, 3 (custom W), 4.
FINGERS = [
    ("examples/gripper_3finger.urdf", "hook"),
    ("examples/planar_2dof.urdf", "finger"),
    ("robonaut2/hand.urdf", "index"),
    ("examples/gripper_3finger.urdf", "thumb"),
]


def _finger(hand: str, name: str) -> sinew.Finger:
    return _hand(hand)[name]


_HANDS = {}


def _hand(rel: str) -> sinew.Hand:
    if rel not in _HANDS:
        _HANDS[rel] = sinew.Hand.load(HANDS_DIR / rel)
    return _HANDS[rel]


@pytest.fixture(params=FINGERS, ids=[f"{h.split('/')[-1][:-5]}:{f}" for h, f in FINGERS])
def finger(request):
    return _finger(*request.param)


def _stiffnesses(finger):
    return np.array([DEFAULT_TENDON_STIFFNESS if k is None else k for k in finger.tendon_stiffness])


def _pretension(finger):
    """Tensions that apply no torque, the lowest at f_min + 0.1 (f_max − f_min)."""
    a = finger.a
    f = a * (finger.f_min + 0.1 * (finger.f_max - finger.f_min)) / a.min()
    assert f.max() <= finger.f_max
    return f


def _inputs(finger, seed=0):
    """Plausible readings: q near 0, f around the pre-tension, x = Rᵀ q + f / k_s, ẋ small."""
    rng = np.random.default_rng(seed)
    n = finger.n
    q = rng.uniform(-0.1, 0.1, n)
    f = _pretension(finger) * rng.uniform(0.95, 1.05, n + 1)
    x = finger.R.T @ q + f / _stiffnesses(finger)
    x_dot = rng.uniform(-1e-3, 1e-3, n + 1)
    return q, x, f, x_dot


# ---------------------------------------------------------------------------------------
# Default gains, re-derived with numpy from docs/controllers.md.


def _available_torque(A, a, f_min, f_max, i):
    hat = A[:, i] / a
    best = [math.inf, math.inf]
    for lo in range(len(a)):
        for hi in range(len(a)):
            gap = f_max / a[hi] - f_min / a[lo]
            slope = hat[hi] - hat[lo]
            for b, sign in enumerate((1.0, -1.0)):
                if sign * slope > 0:
                    best[b] = min(best[b], gap / (sign * slope))
    return 0.5 * (best[0] + best[1])


def derived_defaults(finger, period=1e-3, f_min=None, f_max=None):
    f_min = finger.f_min if f_min is None else f_min
    f_max = finger.f_max if f_max is None else f_max
    R = finger.R
    n = R.shape[0]
    W = finger.W
    P = np.vstack([R, W])
    inv = np.linalg.inv(P)
    A, a = inv[:, :n], inv[:, n]
    ks = _stiffnesses(finger)
    G = P @ np.diag(ks) @ P.T
    d = 1.0 / np.diag(G)
    S = G * np.sqrt(np.outer(d, d))
    d = d * 1.5 / np.linalg.eigvalsh(S).max()
    k_p_tendon = 1.0 / ks.max()
    ti = 50.0 * period
    windup_tendon = max(np.abs(R[:, k]).sum() * math.pi + f_max / ks[k] for k in range(n + 1))
    windup_internal = max(f_max / (abs(W[k]) * ks[k]) for k in range(n + 1))
    return {
        "stiffness": np.array([_available_torque(A, a, f_min, f_max, i) for i in range(n)]),
        "tendon_space": {"k_p": k_p_tendon, "k_d": 0.01},
        "joint_space": {"k_p": d[:n], "k_p_internal": d[n], "k_d": 0.01},
        "tendon_space_pi": {"k_p": k_p_tendon, "k_i": k_p_tendon / ti, "k_d": 0.0, "windup": windup_tendon},
        "joint_space_pi": {
            "k_p": d[:n],
            "k_p_internal": d[n],
            "k_i": d[:n] / ti,
            "k_i_internal": d[n] / ti,
            "k_d": 0.0,
            "windup_joint": math.pi,
            "windup_internal": windup_internal,
        },
    }


def _assert_gains(actual, expected, rtol=1e-9):
    for key, value in expected.items():
        assert key in actual, f"gain {key!r} missing from {sorted(actual)}"
        np.testing.assert_allclose(np.asarray(actual[key], dtype=float), value, rtol=rtol, atol=0, err_msg=key)


@pytest.mark.parametrize("law", LAWS)
def test_default_gains_are_the_derived_ones(finger, law):
    c = sinew.FingerController(finger, law)
    ref = derived_defaults(finger)
    assert set(c.gains) >= GAIN_KEYS[law]
    _assert_gains(c.gains, ref[law])
    np.testing.assert_allclose(c.stiffness, ref["stiffness"], rtol=1e-9)
    assert np.all(c.stiffness > 0)
    assert c.law == law and c.mode == "stiffness"
    assert c.n == finger.n and c.period == 1e-3
    assert (c.f_min, c.f_max) == finger.bounds


def test_derived_gains_follow_period_and_bounds(finger):
    ref = derived_defaults(finger, period=4e-3)
    c = sinew.FingerController(finger, "joint_space_pi", period=4e-3)
    assert c.period == 4e-3
    _assert_gains(c.gains, ref["joint_space_pi"])
    f_min, f_max = finger.f_min * 2, finger.f_max * 0.8
    c = sinew.FingerController(finger, "tendon_space_pi", f_min=f_min, f_max=f_max)
    ref = derived_defaults(finger, f_min=f_min, f_max=f_max)
    assert (c.f_min, c.f_max) == (f_min, f_max)
    _assert_gains(c.gains, ref["tendon_space_pi"])
    np.testing.assert_allclose(c.stiffness, ref["stiffness"], rtol=1e-9)


def test_table_i_gains():
    index = _finger("robonaut2/hand.urdf", "index")
    m_per_n = sinew.units.METRES_PER_INCH / sinew.units.NEWTONS_PER_LBF
    ts = sinew.FingerController(index, "tendon_space", gains="table_i").gains
    _assert_gains(ts, {"k_p": 0.01 * m_per_n, "k_d": 0.01})
    js = dict(sinew.FingerController(index, "joint_space", gains="table_i").gains)
    # Table I's per-joint K_p may come as one value for every joint.
    js["k_p"] = np.broadcast_to(np.asarray(js["k_p"], dtype=float), (3,))
    _assert_gains(
        js,
        {
            "k_p": [0.05 / sinew.units.NEWTON_METRES_PER_INCH_LBF] * 3,
            "k_p_internal": 0.003 * m_per_n,
            "k_d": 0.01,
        },
    )
    assert ts["k_p"] != sinew.FingerController(index, "tendon_space").gains["k_p"]


def test_gain_overrides(finger):
    c = sinew.FingerController(finger, "tendon_space", gains={"k_p": 1e-5})
    assert c.gains["k_p"] == 1e-5
    assert c.gains["k_d"] == pytest.approx(0.01)
    n = finger.n
    c = sinew.FingerController(finger, "joint_space", gains={"k_p": [0.1] * n, "k_d": 0.002})
    np.testing.assert_array_equal(np.asarray(c.gains["k_p"], dtype=float), [0.1] * n)
    assert c.gains["k_d"] == 0.002
    ref = derived_defaults(finger)["joint_space"]
    assert c.gains["k_p_internal"] == pytest.approx(ref["k_p_internal"], rel=1e-9)
    c = sinew.FingerController(finger, "joint_space_pi", gains={"windup_joint": 1.0})
    assert c.gains["windup_joint"] == 1.0


@pytest.mark.parametrize(
    "law, gains",
    [
        ("tendon_space", {"k_q": 1.0}),  # unknown name
        ("tendon_space", {"k_p": -1.0}),  # negative
        ("tendon_space", {"k_p": float("nan")}),
        ("tendon_space", {"k_i": 1.0}),  # a gain of another law
        ("joint_space", {"k_p": [0.1] * 9}),  # wrong length
        ("joint_space_pi", {"windup_internal": -0.1}),
        ("joint_space", "table_ii"),
    ],
)
def test_bad_gains(law, gains):
    with pytest.raises(sinew.ControlError):
        sinew.FingerController(_finger("examples/planar_2dof.urdf", "finger"), law, gains=gains)


def test_unknown_law_and_mode_name_the_allowed_values():
    f = _finger("examples/planar_2dof.urdf", "finger")
    with pytest.raises(sinew.ControlError) as info:
        sinew.FingerController(f, "pid")
    assert isinstance(info.value, ValueError)
    for law in LAWS:
        assert law in str(info.value)
    with pytest.raises(sinew.ControlError) as info:
        sinew.FingerController(f, "joint_space", "position")
    for mode in MODES:
        assert mode in str(info.value)
    with pytest.raises(sinew.ControlError) as info:
        sinew.HandController(_hand("examples/planar_2dof.urdf"), "tendon_spaces")
    for law in LAWS:
        assert law in str(info.value)
    with pytest.raises(sinew.ControlError) as info:
        sinew.HandController(_hand("examples/planar_2dof.urdf"), mode="stiff")
    for mode in MODES:
        assert mode in str(info.value)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"period": 0.0},
        {"period": float("nan")},
        {"f_min": -1.0},
        {"f_min": 50.0, "f_max": 40.0},
        {"f_min": 10.0, "f_max": 10.5},  # eq. 9 (planar: factor 4/3)
        {"stiffness": [1.0, 2.0, 3.0]},  # 3 values for 2 joints
        {"stiffness": [-1.0, 1.0]},
        {"damping": [0.1, 0.1, 0.1]},
        {"method": "simplex"},
    ],
)
def test_bad_configuration(kwargs):
    f = _finger("examples/planar_2dof.urdf", "finger")
    mode = "impedance" if "damping" in kwargs else "stiffness"
    with pytest.raises(sinew.ControlError):
        sinew.FingerController(f, "joint_space", mode, **kwargs)


# ---------------------------------------------------------------------------------------
# Ticks.


def _check_command(finger, c, cmd, f, law, q, x, x_dot, tau_d_expected):
    n = finger.n
    lo, hi = c.f_min, c.f_max
    for name, shape in [("x_d", (n + 1,)), ("f_d", (n + 1,)), ("tau_d", (n,)), ("correction", (n + 1,)), ("error", (n + 1,))]:
        arr = getattr(cmd, name)
        assert isinstance(arr, np.ndarray) and arr.dtype == np.float64, name
        assert arr.shape == shape, name
        assert np.all(np.isfinite(arr)), name
    assert cmd.fault is None and cmd.fault_ticks == 0
    assert 0.0 < cmd.alpha <= 1.0
    assert math.isfinite(cmd.t_d)
    span = hi - lo
    assert np.all(cmd.f_d >= lo - 1e-9 * span) and np.all(cmd.f_d <= hi + 1e-9 * span)
    np.testing.assert_allclose(cmd.tau_d, tau_d_expected, rtol=1e-12, atol=1e-12)
    # f_d = P⁻¹ (α τ_d, t_d): R f_d = α τ_d, W f_d = t_d.
    np.testing.assert_allclose(finger.R @ cmd.f_d, cmd.alpha * cmd.tau_d, atol=1e-9 * max(1.0, span))
    assert finger.W @ cmd.f_d == pytest.approx(cmd.t_d, rel=1e-9, abs=1e-9)
    P = np.vstack([finger.R, finger.W])
    g = c.gains
    # The taut guard (tendon- and joint-space laws, on by default): the internal-tension
    # target is max(t_d, t_s + lift), lift = max_k (f_min − f_k) / a_k; a tendon below f_min
    # taking up (ẋ > 0) is not braked by k_d ẋ.
    guard = c.taut_guard and law in ("tendon_space", "joint_space")
    lift = np.max((lo - f) / finger.a)
    raise_ = max(finger.W @ f + lift - cmd.t_d, 0.0) if guard else 0.0
    brake = np.where(guard & (f < lo) & (x_dot > 0.0), 0.0, x_dot)
    if law in ("tendon_space", "tendon_space_pi"):
        np.testing.assert_allclose(cmd.error, cmd.f_d + finger.a * raise_ - f, rtol=1e-12, atol=1e-9)
    else:
        tau_bar_d = np.append(cmd.alpha * cmd.tau_d, cmd.t_d)
        lifted = np.append(np.zeros(n), raise_)
        np.testing.assert_allclose(cmd.error, tau_bar_d - P @ f + lifted, rtol=1e-9, atol=1e-9)
    if law == "tendon_space":  # eq. 18
        expected = x - g["k_d"] * brake + g["k_p"] * cmd.error
        np.testing.assert_allclose(cmd.x_d, expected, rtol=1e-12, atol=1e-15)
    elif law == "joint_space":  # eq. 22
        k_p = np.append(np.asarray(g["k_p"], dtype=float), g["k_p_internal"])
        # The guard's take-up: a tendon below f_min is pulled by (Pᵀ K_p P)_kk (f_min − f_k).
        take_up = (k_p @ P**2) * np.maximum(lo - f, 0.0) if guard else 0.0
        expected = x - g["k_d"] * brake + P.T @ (k_p * cmd.error) + take_up
        np.testing.assert_allclose(cmd.x_d, expected, rtol=1e-9, atol=1e-15)
    return brake


def _position_integral(c, z, e):
    """The position integrator's next state (docs/controllers.md): z + rate·Δt·e while
    |e| ≤ limit, clamped to ±limit; unchanged when off or in torque mode."""
    p = c.position_integrator
    if p is None or c.mode == "torque":
        return z
    grow = np.where(np.abs(e) <= p["limit"], p["rate"] * c.period * e, 0.0)
    return np.clip(z + grow, -p["limit"], p["limit"])


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("law", LAWS)
def test_tick(finger, law, mode):
    n = finger.n
    kwargs = {"damping": np.full(n, 0.02)} if mode == "impedance" else {}
    c = sinew.FingerController(finger, law, mode, **kwargs)
    assert c.mode == mode and c.law == law
    if mode == "torque":
        np.testing.assert_array_equal(c.stiffness, np.zeros(n))
    else:
        assert np.all(c.stiffness > 0)
    K = c.stiffness
    corrections = []
    # The derived defaults include the position integrator (not in torque mode's use).
    assert c.position_integrator == {"rate": 5.0, "limit": 0.2}
    z = np.zeros(n)
    for seed in range(3):
        q, x, f, x_dot = _inputs(finger, seed)
        rng = np.random.default_rng(100 + seed)
        q_d = rng.uniform(-0.3, 0.3, n)
        q_dot = rng.uniform(-0.5, 0.5, n)
        tau = rng.uniform(-0.05, 0.05, n)
        cmd, fault = c.tick(q, x, f, x_dot, q_dot=q_dot, q_d=q_d, tau=tau)
        assert isinstance(cmd, sinew.Command)
        assert fault is None
        z = _position_integral(c, z, q_d - q)
        np.testing.assert_allclose(c.position_integral, z, rtol=1e-12, atol=1e-15)
        if mode == "torque":
            expected = tau
        elif mode == "stiffness":
            expected = K * (q_d - q + z) + tau
        else:
            expected = K * (q_d - q + z) + 0.02 * (0.0 - q_dot) + tau
        brake = _check_command(finger, c, cmd, f, law, q, x, x_dot, expected)
        last = c.last_command
        np.testing.assert_array_equal(last.x_d, cmd.x_d)
        corrections.append((cmd.correction, cmd.x_d - x + c.gains["k_d"] * brake))
    assert c.fault_ticks == 0 and c.fault_events == 0
    # The stub: correction Δx = x_d − base + k_d ẋ (ẋ where not released by the taut guard),
    # base = x for the tendon- and joint-space laws (the PI baselines act from their
    # engagement position x_ref instead).
    if law in ("tendon_space", "joint_space"):
        for got, expected in corrections:
            np.testing.assert_allclose(
                got, expected, rtol=1e-9, atol=1e-15, err_msg="correction = x_d − x + k_d ẋ"
            )


def test_tick_defaults_and_lists(finger):
    """ẋ, q_d, q̇_d, τ default to zero; lists are accepted as arrays."""
    c1 = sinew.FingerController(finger, "joint_space")
    c2 = sinew.FingerController(finger, "joint_space")
    q, x, f, _ = _inputs(finger, 3)
    a, _ = c1.tick(q, x, f)
    z = np.zeros(finger.n)
    b, _ = c2.tick(list(q), list(x), list(f), list(np.zeros(finger.n + 1)), q_d=z, q_dot_d=z, tau=z)
    np.testing.assert_array_equal(a.x_d, b.x_d)
    z = _position_integral(c1, np.zeros(finger.n), -q)
    np.testing.assert_allclose(a.tau_d, c1.stiffness * (z - q), rtol=1e-12, atol=1e-15)


def test_saturation_scales_alpha():
    f = _finger("robonaut2/hand.urdf", "index")
    c = sinew.FingerController(f, "tendon_space", "torque")
    q, x, fs, _ = _inputs(f)
    cmd, fault = c.tick(q, x, fs, tau=np.array([0.0, 1e3, -1e3]))
    assert fault is None
    assert 0.0 < cmd.alpha < 1.0
    assert np.all(cmd.f_d <= f.f_max * (1 + 1e-9)) and np.all(cmd.f_d >= f.f_min * (1 - 1e-9))
    np.testing.assert_allclose(f.R @ cmd.f_d, cmd.alpha * np.array([0.0, 1e3, -1e3]), rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("law", LAWS)
def test_fault_is_a_value_and_clears(finger, law):
    n = finger.n
    c = sinew.FingerController(finger, law)
    q, x, f, x_dot = _inputs(finger)
    cmd, fault = c.tick(q, x, f, x_dot, q_d=np.full(n, 0.2))
    assert fault is None
    # NaN in q: a fault, x_d holds x.
    bad_q = q.copy()
    bad_q[n - 1] = np.nan
    x2 = x + 1e-4
    cmd, fault = c.tick(bad_q, x2, f, x_dot, q_d=np.full(n, 0.2))
    assert isinstance(fault, sinew.Fault)
    assert fault.kind == "non_finite"
    assert fault.signal == "q" and fault.index == n - 1
    assert fault.value is not None and math.isnan(fault.value)
    assert isinstance(fault.message, str) and fault.message
    assert cmd.fault is not None and cmd.fault.kind == "non_finite" and cmd.fault.signal == "q"
    np.testing.assert_array_equal(cmd.x_d, x2)
    np.testing.assert_array_equal(cmd.correction, np.zeros(n + 1))
    assert cmd.fault_ticks == 1 and c.fault_ticks == 1 and c.fault_events >= 1
    # NaN in f, on the next tick: another fault, counted as consecutive.
    bad_f = f.copy()
    bad_f[n] = np.inf
    cmd, fault = c.tick(q, x, bad_f, x_dot)
    assert fault.kind == "non_finite" and fault.signal == "f" and fault.index == n
    assert fault.value == np.inf
    np.testing.assert_array_equal(cmd.x_d, x)
    assert cmd.fault_ticks == 2 and c.fault_ticks == 2
    events = c.fault_events
    assert events >= 1
    # A valid tick resumes control.
    cmd, fault = c.tick(q, x, f, x_dot, q_d=np.full(n, 0.2))
    assert fault is None and cmd.fault is None
    assert c.fault_events == events
    assert np.all(np.isfinite(cmd.x_d))
    assert not np.array_equal(cmd.x_d, x)
    # The stub: ticks spent in a fault since construction or reset (the two faulty ones).
    assert c.fault_ticks == 2
    assert cmd.fault_ticks == 2, "Command.fault_ticks counts since construction"


def test_fault_in_x_and_setpoint(finger):
    n = finger.n
    c = sinew.FingerController(finger, "joint_space")
    q, x, f, x_dot = _inputs(finger)
    c.tick(q, x, f, x_dot)
    bad_x = x.copy()
    bad_x[0] = np.nan
    cmd, fault = c.tick(q, bad_x, f, x_dot)
    assert fault.kind == "non_finite" and fault.signal == "x" and fault.index == 0
    assert np.all(np.isfinite(cmd.x_d))
    np.testing.assert_array_equal(cmd.x_d[1:], x[1:])
    cmd, fault = c.tick(q, x, f, x_dot, q_d=np.full(n, np.nan))
    assert fault.kind == "non_finite" and fault.signal == "q_d" and fault.index == 0
    np.testing.assert_array_equal(cmd.x_d, x)
    cmd, fault = c.tick(q, x, f, np.full(n + 1, np.nan))
    assert fault.signal == "x_dot"
    cmd, fault = c.tick(q, x, f, x_dot, tau=np.full(n, -np.inf))
    assert fault.signal == "tau"
    cmd, fault = c.tick(q, x, f * 0 + 3 * finger.f_max, x_dot)
    assert fault.kind in ("tension_out_of_range", "out_of_range") and fault.signal in (None, "f")
    np.testing.assert_array_equal(cmd.x_d, x)
    cmd, fault = c.tick(q, x, f, x_dot)
    assert fault is None


def _wrong_size(c, *args, **kwargs):
    """A tick with a wrong-length array: a ValueError, or (as the stub's Fault kinds allow) a
    `wrong_size` Fault with a holding command; never a crash or another exception."""
    try:
        cmd, fault = c.tick(*args, **kwargs)
    except ValueError as e:
        assert str(e)
        return
    assert fault is not None and fault.kind == "wrong_size"
    assert np.all(np.isfinite(cmd.x_d))


def test_wrong_length_raises_value_error_or_faults(finger):
    n = finger.n
    c = sinew.FingerController(finger, "tendon_space")
    q, x, f, x_dot = _inputs(finger)
    for args in [(q[:-1], x, f), (np.append(q, 0.0), x, f), (q, x[:-1], f), (q, x, np.append(f, 1.0)), (q, x, f, x_dot[:-1])]:
        _wrong_size(c, *args)
    for key in ("q_d", "q_dot", "q_dot_d", "tau"):
        _wrong_size(c, q, x, f, x_dot, **{key: np.zeros(n + 2)})
    cmd, fault = c.tick(q, x, f, x_dot)
    assert fault is None
    hc = sinew.HandController(_hand("examples/gripper_3finger.urdf"))
    ins = [_inputs(g) for g in _hand("examples/gripper_3finger.urdf")]
    qs = [i[0] for i in ins]
    qs[1] = np.zeros(3)
    try:
        out = hc.tick(qs, [i[1] for i in ins], [i[2] for i in ins])
    except ValueError:
        pass
    else:
        assert out[1][1] is not None and out[1][1].kind == "wrong_size"


@pytest.mark.parametrize(
    "bad",
    [np.zeros((2, 3)), "abc", [["a"]], object(), [1.0, "x"]],
    ids=["2d", "str", "nested-str", "object", "mixed-list"],
)
def test_non_array_arguments_raise_value_or_type_error(bad):
    f = _finger("examples/planar_2dof.urdf", "finger")
    c = sinew.FingerController(f, "joint_space")
    q, x, fs, x_dot = _inputs(f)
    for args in [(bad, x, fs), (q, bad, fs), (q, x, bad)]:
        with pytest.raises((TypeError, ValueError)):
            c.tick(*args)
    with pytest.raises((TypeError, ValueError)):
        c.tick(q, x, fs, q_d=bad)
    # The controller is still usable.
    cmd, fault = c.tick(q, x, fs, x_dot)
    assert fault is None and np.all(np.isfinite(cmd.x_d))


def test_setters_and_reset(finger):
    n = finger.n
    c = sinew.FingerController(finger, "tendon_space")
    c.set_stiffness(np.full(n, 0.5))
    np.testing.assert_array_equal(c.stiffness, np.full(n, 0.5))
    c.set_k_d(0.002)
    assert c.gains["k_d"] == 0.002
    lo, hi = finger.f_min * 1.5, finger.f_max * 0.9
    c.set_bounds(lo, hi)
    assert (c.f_min, c.f_max) == (lo, hi)
    q, x, f, x_dot = _inputs(finger)
    cmd, fault = c.tick(q, x, f, x_dot, q_d=np.full(n, 0.5))
    assert fault is None
    z = _position_integral(c, np.zeros(n), 0.5 - q)
    np.testing.assert_allclose(cmd.tau_d, 0.5 * (0.5 - q + z), rtol=1e-12)
    assert np.all(cmd.f_d >= lo * (1 - 1e-9)) and np.all(cmd.f_d <= hi * (1 + 1e-9))
    for bad in [(hi, lo), (-1.0, hi), (lo, lo), (np.nan, hi)]:
        with pytest.raises(sinew.ControlError):
            c.set_bounds(*bad)
    assert (c.f_min, c.f_max) == (lo, hi)
    with pytest.raises(sinew.ControlError):
        c.set_stiffness(np.full(n + 1, 0.5))
    with pytest.raises(sinew.ControlError):
        c.set_k_d(-1.0)
    bad_q = q.copy()
    bad_q[0] = np.nan
    c.tick(bad_q, x, f)
    assert c.fault_ticks == 1
    c.reset()  # clears the integrators; the fault counters are kept
    assert c.fault_ticks == 1 and c.fault_events == 1


def test_pi_integrates_and_reset_clears():
    f = _finger("examples/planar_2dof.urdf", "finger")
    c = sinew.FingerController(f, "tendon_space_pi", "torque")
    q, x, fs, _ = _inputs(f)
    tau = np.array([0.1, -0.05])
    first, _ = c.tick(q, x, fs, tau=tau)
    later = [c.tick(q, x, fs, tau=tau)[0].x_d for _ in range(5)]
    # A constant error: the integral keeps moving x_d the same way each tick.
    steps = np.diff(np.array([first.x_d] + later), axis=0)
    assert np.all(np.abs(steps) > 0)
    assert np.all(np.sign(steps) == np.sign(steps[0]))
    c.reset()
    again, _ = c.tick(q, x, fs, tau=tau)
    np.testing.assert_allclose(again.x_d, first.x_d, rtol=1e-12, atol=1e-15)


# ---------------------------------------------------------------------------------------
# HandController.


def test_hand_controller_matches_finger_controllers():
    hand = _hand("examples/gripper_3finger.urdf")
    hc = sinew.HandController(
        hand,
        "joint_space",
        fingers={"thumb": {"mode": "torque"}, "hook": {"law": "tendon_space", "gains": {"k_p": 2e-5}}},
    )
    assert hc.finger_names == hand.finger_names and len(hc) == len(hand)
    assert hc["thumb"].mode == "torque" and hc["thumb"].law == "joint_space"
    assert hc["hook"].law == "tendon_space" and hc["hook"].gains["k_p"] == 2e-5
    assert hc["left"].law == "joint_space" and hc["left"].mode == "stiffness"
    assert hc[0].law == hc["left"].law
    singles = {
        "left": sinew.FingerController(hand["left"], "joint_space"),
        "hook": sinew.FingerController(hand["hook"], "tendon_space", gains={"k_p": 2e-5}),
        "thumb": sinew.FingerController(hand["thumb"], "joint_space", "torque"),
    }
    for tick in range(3):
        ins = [_inputs(hand[name], seed=tick * 10 + i) for i, name in enumerate(hand.finger_names)]
        q_d = [np.full(hand[name].n, 0.1 * (tick + 1)) for name in hand.finger_names]
        tau = [np.full(hand[name].n, 0.01) for name in hand.finger_names]
        out = hc.tick([i[0] for i in ins], [i[1] for i in ins], [i[2] for i in ins], [i[3] for i in ins], q_d=q_d, tau=tau)
        assert isinstance(out, list) and len(out) == len(hand)
        for name, (cmd, fault), inp, qd, t in zip(hand.finger_names, out, ins, q_d, tau):
            assert fault is None
            ref, ref_fault = singles[name].tick(*inp, q_d=qd, tau=t)
            assert ref_fault is None
            np.testing.assert_array_equal(cmd.x_d, ref.x_d)
            np.testing.assert_array_equal(cmd.f_d, ref.f_d)
            np.testing.assert_array_equal(cmd.tau_d, ref.tau_d)
        np.testing.assert_array_equal(out[2][0].tau_d, tau[2])  # torque mode: τ_d = τ


def test_hand_controller_fault_in_one_finger():
    hand = _hand("examples/gripper_3finger.urdf")
    hc = sinew.HandController(hand)
    ins = [_inputs(f) for f in hand]
    q = [i[0].copy() for i in ins]
    q[1][0] = np.nan
    out = hc.tick(q, [i[1] for i in ins], [i[2] for i in ins])
    assert out[0][1] is None and out[2][1] is None
    assert out[1][1].kind == "non_finite" and out[1][1].signal == "q" and out[1][1].index == 0
    np.testing.assert_array_equal(out[1][0].x_d, ins[1][1])


def test_hand_controller_errors():
    hand = _hand("examples/gripper_3finger.urdf")
    with pytest.raises(sinew.ControlError):
        sinew.HandController(hand, fingers={"pinky": {"mode": "torque"}})
    with pytest.raises(sinew.ControlError):
        sinew.HandController(hand, fingers={"thumb": {"mode": "wiggle"}})
    with pytest.raises(sinew.ControlError):
        sinew.HandController(hand, fingers={"thumb": {"gains": {"k_p": [0.1, 0.1]}}})  # 2 gains, 4 joints
    hc = sinew.HandController(hand)
    ins = [_inputs(f) for f in hand]
    with pytest.raises((ValueError, TypeError)):
        hc.tick([i[0] for i in ins][:2], [i[1] for i in ins], [i[2] for i in ins])
    with pytest.raises(LookupError):
        hc["pinky"]


def test_hand_controller_getitem_is_a_copy():
    hand = _hand("examples/planar_2dof.urdf")
    hc = sinew.HandController(hand, "tendon_space")
    copy = hc["finger"]
    copy.set_k_d(0.005)
    assert hc["finger"].gains["k_d"] == pytest.approx(0.01)


def test_default_w_in_from_matrix_controller():
    """A finger from a matrix: no tendon stiffness in a file, so the default 20 kN/m."""
    R = np.array([[0.010, -0.010, 0.0], [0.008, 0.008, -0.012]])
    f = sinew.Finger.from_matrix(R, 5.0, 100.0)
    np.testing.assert_allclose(f.W, null_vector(R), atol=1e-12)
    c = sinew.FingerController(f, "tendon_space")
    assert c.gains["k_p"] == pytest.approx(1.0 / DEFAULT_TENDON_STIFFNESS, rel=1e-12)
    _assert_gains(sinew.FingerController(f, "joint_space").gains, derived_defaults(f)["joint_space"])


@pytest.mark.parametrize("law", ["tendon_space", "joint_space"])
def test_taut_guard(finger, law):
    """A reading with one tendon at a tenth of f_min, taking up: the guard (default on) lifts
    the internal-tension target and releases that tendon's brake, exactly as the numpy check
    says; ``taut_guard=False`` (or ``set_taut_guard(False)``) gives eqs. 18 and 22."""
    n = finger.n
    q, x, f, x_dot = _inputs(finger, 7)
    on = sinew.FingerController(finger, law, "torque")
    off = sinew.FingerController(finger, law, "torque", taut_guard=False)
    assert on.taut_guard and not off.taut_guard
    tau = np.full(n, 0.01)
    f = f.copy()
    f[0] = 0.1 * on.f_min
    x_dot = np.abs(x_dot)
    a, _ = on.tick(q, x, f, x_dot, tau=tau)
    b, _ = off.tick(q, x, f, x_dot, tau=tau)
    brake = _check_command(finger, on, a, f, law, q, x, x_dot, tau)
    assert brake[0] == 0.0
    _check_command(finger, off, b, f, law, q, x, x_dot, tau)
    assert not np.allclose(a.x_d, b.x_d)
    on.set_taut_guard(False)
    assert not on.taut_guard
    c, _ = on.tick(q, x, f, x_dot, tau=tau)
    np.testing.assert_array_equal(c.x_d, b.x_d)


@pytest.mark.parametrize(
    "path", hand_files() + [ROOT / "tests" / "fixtures" / "stiff_conduits_2dof.urdf"], ids=lambda p: p.name
)
def test_derived_position_integrator_range(path):
    """The derived position integrator's range, re-derived in numpy from the file
    (docs/controllers.md): max(0.2 rad, max_i τ_c,i / K_i) with τ_c = |R| (f̄ (ρ − 1)),
    f̄ = f_min a / min(a), ρ = e^{μ_s Θ}. 0.2 rad on every shipped hand; wider on the test
    finger with strong conduit friction."""
    hand = sinew.Hand.load(path)
    for ff in parse_hand(path).fingers:
        if ff.guided:
            # A guided finger's defaults are sized over its joint box (the smallest K, the
            # widest range over the maps at its corners and centre): Rust's tests check those.
            continue
        _, _, a = p_inverse(ff.R, ff.W)
        f_bar = ff.f_min * a / a.min()
        holding = np.abs(ff.R) @ (f_bar * (ff.conduit_ratio() - 1.0))
        c = sinew.FingerController(hand.fingers[ff.name], "joint_space")
        want = max(0.2, float(np.max(holding / c.stiffness)))
        p = c.position_integrator
        assert p["rate"] == 5.0
        assert math.isclose(p["limit"], want, rel_tol=1e-9), (ff.name, p, want)
        if path.parent.name == "fixtures":
            assert want > 0.4
        else:
            assert want == 0.2


def test_position_integrator(finger):
    """The position integrator: on with the derived gains, off with Table I's; switched and
    sized by ``position_integrator=`` and ``set_position_integrator``; ``reset`` clears it;
    bad values raise ``ControlError`` naming what is wrong."""
    n = finger.n
    c = sinew.FingerController(finger, "joint_space")
    assert c.position_integrator == {"rate": 5.0, "limit": 0.2}
    assert sinew.FingerController(finger, "joint_space", gains="table_i").position_integrator is None
    assert sinew.FingerController(finger, position_integrator=False).position_integrator is None
    assert sinew.FingerController(finger, gains="table_i", position_integrator=True).position_integrator == {
        "rate": 5.0,
        "limit": 0.2,
    }
    c = sinew.FingerController(finger, position_integrator={"rate": 2.0, "limit": 0.1})
    assert c.position_integrator == {"rate": 2.0, "limit": 0.1}
    q, x, f, x_dot = _inputs(finger)
    q_d = q + np.linspace(-0.05, 0.3, n)  # the last error is outside the range when n > 1
    z = np.zeros(n)
    for _ in range(200):
        cmd, fault = c.tick(q, x, f, x_dot, q_d=q_d)
        assert fault is None
        z = _position_integral(c, z, q_d - q)
        np.testing.assert_allclose(cmd.tau_d, c.stiffness * (q_d - q + z), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(c.position_integral, z, rtol=1e-12, atol=1e-15)
    assert np.max(np.abs(z)) <= 0.1
    assert np.any(z != 0.0)
    c.reset()
    np.testing.assert_array_equal(c.position_integral, np.zeros(n))
    c.set_position_integrator(None)
    assert c.position_integrator is None
    c.tick(q, x, f, x_dot, q_d=q_d)
    np.testing.assert_array_equal(c.position_integral, np.zeros(n))
    c.set_position_integrator(True)
    assert c.position_integrator == {"rate": 5.0, "limit": 0.2}
    for bad, words in [
        ({"rate": -1.0}, "position_integrator.rate"),
        ({"limit": float("nan")}, "position_integrator.limit"),
        ({"speed": 1.0}, "unknown position_integrator key"),
        ("on", "position_integrator must be"),
    ]:
        with pytest.raises(sinew.ControlError, match=words):
            sinew.FingerController(finger, position_integrator=bad)
        with pytest.raises(sinew.ControlError, match=words):
            c.set_position_integrator(bad)
    assert c.position_integrator == {"rate": 5.0, "limit": 0.2}


def test_underivable_defaults_are_needed_only_where_used(tmp_path):
    """A finger whose defaults cannot be derived (a tendon of zero stiffness, which the hand
    format allows) still gets a controller from Table I's gains and a given K; only what
    needs the derived defaults raises, naming the cause."""
    text = (HANDS_DIR / "robonaut2" / "hand.urdf").read_text().replace('stiffness="20000"', 'stiffness="0"')
    path = tmp_path / "zero_stiffness.urdf"
    path.write_text(text)
    finger = sinew.Hand.load(path).fingers["index"]
    c = sinew.FingerController(finger, "joint_space", gains="table_i", stiffness=[1.0, 1.0, 1.0])
    assert c.position_integrator is None
    given = {"rate": 2.0, "limit": 0.1}
    c.set_position_integrator(given)
    assert c.position_integrator == given
    assert sinew.FingerController(finger, gains="table_i", stiffness=[1.0] * 3, position_integrator=given).position_integrator == given
    for kwargs in [{}, {"gains": "table_i"}, {"gains": "table_i", "stiffness": [1.0] * 3, "position_integrator": True}]:
        with pytest.raises(sinew.ControlError, match="tendon_stiffness"):
            sinew.FingerController(finger, **kwargs)
    with pytest.raises(sinew.ControlError, match="cannot be derived"):
        c.set_position_integrator(True)
    with pytest.raises(sinew.ControlError, match="cannot be derived"):
        c.set_position_integrator({"rate": 2.0})
