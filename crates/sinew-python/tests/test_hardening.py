"""Hostile input, second round (issue 25, part 5): every bad argument raises a sinew exception
that names it (and still derives from the built-in class a Python user expects), long calls
can be interrupted with Ctrl-C, and ``threads`` is capped."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
import _thread
from pathlib import Path

import numpy as np
import pytest

import sinew
from sinew import errors

ROOT = Path(__file__).resolve().parents[3]
R2 = ROOT / "hands" / "robonaut2" / "hand.urdf"
PLANAR = ROOT / "hands" / "examples" / "planar_2dof.urdf"
GUIDED = ROOT / "hands" / "examples" / "guided_3dof.urdf"
SCENARIO = ROOT / "hands" / "robonaut2" / "scenarios" / "step-response.toml"


@pytest.fixture(scope="module")
def hand():
    return sinew.Hand.load(R2)


@pytest.fixture(scope="module")
def finger(hand):
    return hand["index"]


# -- threads ------------------------------------------------------------------------------


def test_threads_is_capped_at_a_few_per_core(finger):
    d = sinew.Distributor(finger)
    taus = np.zeros((10, finger.n))
    cap = 4 * (os.cpu_count() or 1)
    start = time.perf_counter()
    for bad in (0, cap + 1, 5000, 10**6):
        with pytest.raises(sinew.ArgumentError, match="threads") as e:
            d.distribute_batch(taus, threads=bad)
        assert isinstance(e.value, ValueError)
    assert time.perf_counter() - start < 1.0  # refused up front: no pool of 10⁶ threads
    for ok in (1, cap):
        f, a, t = d.distribute_batch(taus, threads=ok)
        assert f.shape == (10, finger.n + 1)
    with pytest.raises(sinew.ArgumentOverflowError):
        d.distribute_batch(taus, threads=-1)


def test_a_batch_in_many_chunks_equals_the_one_row_calls(finger):
    """The batch runs in chunks (signals checked between them); rows across chunk borders
    are distributed as one at a time, and the first failing row is reported."""
    d = sinew.Distributor(finger)
    rng = np.random.default_rng(3)
    taus = rng.normal(size=(100_000, finger.n)) * 0.1
    f, a, t = d.distribute_batch(taus, threads=1)
    for i in (0, 8191, 8192, 8193, 99_999):
        fi, ai, ti = d.distribute(taus[i])
        np.testing.assert_array_equal(f[i], fi)
        assert a[i] == ai and t[i] == ti
    taus[70_000, 1] = np.nan
    taus[90_000, 0] = np.nan
    with pytest.raises(sinew.DistributionError) as e:
        d.distribute_batch(taus, threads=2)
    assert e.value.row == 70_000


# -- Ctrl-C -------------------------------------------------------------------------------


def _interrupt_after(seconds: float) -> threading.Timer:
    timer = threading.Timer(seconds, _thread.interrupt_main)
    timer.start()
    return timer


def _interrupted_within(call, limit: float = 2.0, after: float = 0.2) -> float:
    """Seconds from the interrupt (``after`` s after the start) to KeyboardInterrupt."""
    start = time.perf_counter()
    timer = _interrupt_after(after)
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
    finally:
        timer.cancel()
    took = time.perf_counter() - start - after
    assert took < limit, f"KeyboardInterrupt {took:.2f} s after the interrupt"
    return took


def test_ctrl_c_interrupts_a_long_tick(hand):
    loop = sinew.ClosedLoop(hand)
    _interrupted_within(lambda: loop.tick(10**12))
    # The loop is still usable, at a whole tick.
    before = loop.ticks
    assert before > 0
    loop.tick(2)
    assert loop.ticks == before + 2


def test_ctrl_c_interrupts_a_huge_batch():
    # A posture per row on a guided finger (~0.4 µs a row): about 1 s on one thread, 0.25 GB.
    finger = sinew.Hand.load(GUIDED)[0]
    assert finger.posture_dependent
    d = sinew.Distributor(finger)
    rows = 2_000_000
    taus = np.zeros((rows, finger.n))
    qs = np.zeros((rows, finger.n))
    start = time.perf_counter()
    d.distribute_batch(taus[:100_000], q=qs[:100_000], threads=1)
    per_row = (time.perf_counter() - start) / 100_000
    if per_row * rows < 0.4:  # pragma: no cover - a much faster machine
        pytest.skip(f"{rows} rows take only {per_row * rows:.2f} s here")
    _interrupted_within(lambda: d.distribute_batch(taus, q=qs, threads=1), after=0.1)


def test_ctrl_c_interrupts_simulate(tmp_path):
    text = SCENARIO.read_text(encoding="utf-8")
    hand = (SCENARIO.parent / "../hand.urdf").resolve().as_posix()
    import re

    text = re.sub(r'^hand\s*=\s*"[^"]+"', f'hand = "{hand}"', text, count=1, flags=re.M)
    path = tmp_path / "long.toml"
    path.write_text(text, encoding="utf-8")
    _interrupted_within(lambda: sinew.simulate(path, duration=60.0), limit=3.0)


def test_sigint_from_outside_stops_a_long_tick_in_a_subprocess():
    """As a user's Ctrl-C: SIGINT to a process in ClosedLoop.tick(10**12)."""
    code = textwrap.dedent(
        f"""
        import sys, sinew
        loop = sinew.ClosedLoop(sinew.Hand.load({str(PLANAR)!r}))
        print("ticking", flush=True)
        try:
            loop.tick(10**12)
        except KeyboardInterrupt:
            print("interrupted", loop.ticks > 0, flush=True)
            sys.exit(3)
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ticking"
        time.sleep(0.3)
        sent = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=10)
        assert time.perf_counter() - sent < 2.0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 3 and out.strip() == "interrupted True"


# -- garbage values -----------------------------------------------------------------------


def test_a_subnormal_tension_range_is_refused(finger):
    with pytest.raises(sinew.ModelError, match="f_max"):
        sinew.Distributor(finger, f_min=0.0, f_max=5e-324)
    with pytest.raises(sinew.ModelError, match="f_max"):
        sinew.Distributor(finger, f_min=10.0, f_max=10.0 + 1e-12)
    with pytest.raises(sinew.ModelError, match="f_max"):
        sinew.Distributor(finger, f_min=0.0, f_max=1e300)
    with pytest.raises(sinew.ModelError, match="f_max"):
        sinew.Finger.from_matrix([[0.01, -0.01]], 0.0, 5e-324)
    with pytest.raises(sinew.ControlError, match="f_max"):
        sinew.FingerController(finger, f_min=0.0, f_max=5e-324)
    with pytest.raises(sinew.ControlError, match="f_max"):
        sinew.FingerController(finger).set_bounds(0.0, 5e-324)
    # A narrow but sensible range still works, with α > 0.
    d = sinew.Distributor(sinew.Finger.from_matrix([[0.01, -0.01]], 0.0, 1e-3))
    _, alpha, _ = d.distribute([1e-6])
    assert alpha > 0


def test_apply_refuses_non_finite_tensions(finger):
    m = finger.n + 1
    for bad in (math.nan, math.inf):
        f = np.full(m, 10.0)
        f[2] = bad
        with pytest.raises(sinew.ArgumentError, match=r"f\[2\]"):
            finger.apply(f)
    with pytest.raises(sinew.ArgumentError, match=r"f\[0\]"):
        finger.apply(np.full(m, 1e308))
    with pytest.raises(sinew.ArgumentError, match="tendons"):
        finger.apply(np.zeros(m + 1))


def test_bias_refuses_bad_gravity_and_rates(hand):
    q = np.zeros(hand["index"].n)
    for g in ((math.nan, 0, 0), (math.inf, 0, 0), (1e308, 0, 0), (0, 0, -1001.0)):
        with pytest.raises(sinew.ArgumentError, match="gravity"):
            hand.bias("index", q, gravity=g)
    for v in (math.nan, 1e308):
        with pytest.raises(sinew.ArgumentError, match="q_dot"):
            hand.bias("index", q, q_dot=np.full(q.size, v))
    h = hand.bias("index", q, q_dot=np.full(q.size, 10.0), gravity=(0, 0, -100.0))
    assert np.all(np.isfinite(h))


def test_required_f_max_refuses_absurd_f_min(finger):
    for bad in (1e308, 1e10, math.inf, math.nan, -1.0):
        with pytest.raises(sinew.SinewError, match="f_min"):
            finger.required_f_max(bad)
    assert math.isfinite(finger.required_f_max(1e9))


def test_to_mjcf_refuses_absurd_gravity(hand):
    for g in ((1e308,) * 3, (math.nan, 0, 0), (0, 0, -2000.0)):
        with pytest.raises(sinew.ArgumentError, match="gravity"):
            hand.to_mjcf(gravity=g)
    assert "gravity" in hand.to_mjcf(gravity=(0, 0, -1000.0))
    with pytest.raises(sinew.ArgumentError, match="gravity"):
        sinew.ClosedLoop(hand, gravity=(1e308, 0, 0))


def test_names_with_control_characters_are_refused():
    text = PLANAR.read_text(encoding="utf-8")
    for name in ("a\x00b", "a\nb", "\x1b[31m", "tab\there"):
        with pytest.raises(sinew.ArgumentError, match="name"):
            sinew.Hand.from_string(text, name=name)
    assert sinew.Hand.from_string(text, name="é ☃.urdf").source == "é ☃.urdf"


# -- sinew's exception classes everywhere -------------------------------------------------


def _hostile_calls(hand, finger):
    d = sinew.Distributor(finger)
    c = sinew.FingerController(finger)
    loop = sinew.ClosedLoop(hand)
    hc = sinew.HandController(hand)
    return [
        (TypeError, lambda: sinew.Hand.from_string("<robot/>", 3)),
        (TypeError, lambda: sinew.Hand.load(None)),
        (ValueError, lambda: sinew.Hand.from_string("\ud800")),
        (ValueError, lambda: sinew.Finger.from_matrix("R", 1.0, 2.0)),
        (TypeError, lambda: sinew.Finger.from_matrix([[0.01, -0.01]], None, 2.0)),
        (OverflowError, lambda: sinew.Finger.from_matrix([[0.01, -0.01]], 10**400, 2.0)),
        (TypeError, lambda: sinew.Distributor(finger, f_min="x")),
        (TypeError, lambda: sinew.Distributor(None)),
        (ValueError, lambda: sinew.Distributor(finger, method="\ud800")),
        (TypeError, lambda: d.distribute(None)),
        (ValueError, lambda: d.distribute([1.0, "x", 2.0])),
        (TypeError, lambda: d.distribute_batch(np.zeros(3))),
        (TypeError, lambda: d.distribute_batch(np.zeros((2, finger.n)), threads="2")),
        (OverflowError, lambda: d.distribute_batch(np.zeros((2, finger.n)), threads=2**64)),
        (TypeError, lambda: sinew.FingerController(finger, object())),
        (OverflowError, lambda: sinew.FingerController(finger, period=10**400)),
        (TypeError, lambda: c.set_k_d(object())),
        (ValueError, lambda: c.tick([[1.0], [1.0, 2.0]], np.zeros(4), np.zeros(4))),
        (TypeError, lambda: sinew.HandController(hand, fingers="x")),
        (IndexError, lambda: hc[99]),
        (KeyError, lambda: hc["ghost"]),
        (OverflowError, lambda: loop.tick(-1)),
        (TypeError, lambda: loop.tick(1.5)),
        (IndexError, lambda: loop.q(99)),
        (KeyError, lambda: loop.q("ghost")),
        (TypeError, lambda: loop.q(b"x")),
        (ValueError, lambda: sinew.ClosedLoop(hand, gravity=(0.0, 0.0))),
        (TypeError, lambda: sinew.ClosedLoop.from_scenario(None)),
        (TypeError, lambda: hand[None]),
        (TypeError, lambda: 3 in hand),
        (TypeError, lambda: sinew.simulate(None)),
        (ValueError, lambda: sinew.simulate(SCENARIO, duration=0.002, units="furlongs")),
    ]


def test_every_bad_input_raises_a_sinew_subclass_of_the_builtin(hand, finger):
    for builtin, call in _hostile_calls(hand, finger):
        with pytest.raises(sinew.SinewError) as e:
            call()
        assert isinstance(e.value, builtin), (builtin, type(e.value), e.value)
        assert str(e.value), type(e.value)


def test_argument_errors_keep_pyo3s_message_and_cause(finger):
    with pytest.raises(sinew.ArgumentTypeError) as e:
        sinew.Distributor(finger).distribute_batch(np.zeros((2, finger.n)), threads="2")
    assert "threads" in str(e.value)
    with pytest.raises(sinew.ArgumentTypeError) as e:
        sinew.Distributor(finger, f_min="x")
    assert type(e.value.__cause__) is TypeError
    assert str(e.value) == str(e.value.__cause__)
    with pytest.raises(sinew.ArgumentKeyError) as k:
        sinew.ClosedLoop(sinew.Hand.load(PLANAR)).q("ghost")
    assert "ghost" in str(k.value) and isinstance(k.value, KeyError)


def test_guarded_methods_keep_their_signatures_and_docs():
    import inspect

    assert "tensions" in (sinew.Finger.apply.__doc__ or "")
    assert list(inspect.signature(sinew.Finger.apply).parameters) == ["self", "f"]
    assert "hand" in inspect.signature(sinew.ClosedLoop).parameters
    assert "stiffness" in inspect.signature(sinew.FingerController).parameters


# -- the rest -----------------------------------------------------------------------------


def test_stiffness_and_damping_take_one_value_for_every_joint(finger):
    c = sinew.FingerController(finger, stiffness=5.0)
    np.testing.assert_array_equal(c.stiffness, np.full(finger.n, 5.0))
    c = sinew.FingerController(finger, "joint_space", "impedance", stiffness=2, damping=0.1)
    np.testing.assert_array_equal(c.stiffness, np.full(finger.n, 2.0))
    hc = sinew.HandController(sinew.Hand.load(R2), fingers={"index": {"stiffness": 3.0}})
    np.testing.assert_array_equal(hc["index"].stiffness, np.full(finger.n, 3.0))
    with pytest.raises(sinew.SinewError, match="stiffness"):
        sinew.FingerController(finger, stiffness="5")
    with pytest.raises(sinew.ControlError):
        sinew.FingerController(finger, stiffness=[1.0, 2.0])


def test_the_ideal_bridge_refuses_an_elastic_model():
    mujoco = pytest.importorskip("mujoco")
    from sinew.mujoco import Bridge

    hand = sinew.Hand.load(PLANAR)
    loop = sinew.ClosedLoop(hand)
    model = mujoco.MjModel.from_xml_string(hand.to_mjcf(actuator="elastic", timestep=loop.dt))
    with pytest.raises(sinew.ArgumentError, match="ElasticBridge"):
        Bridge(model, mujoco.MjData(model), hand, loop)
    ideal = mujoco.MjModel.from_xml_string(hand.to_mjcf(timestep=loop.dt))
    Bridge(ideal, mujoco.MjData(ideal), hand, loop)


def test_errors_module_lists_every_class():
    for name in errors.__all__:
        cls = getattr(sinew, name)
        assert issubclass(cls, sinew.SinewError) and name in sinew.__all__


def test_simulation_and_bridge_lookups_raise_sinew_errors():
    sim = sinew.simulate(SCENARIO, duration=0.002)
    for key, cls in ((99, IndexError), ("ghost", KeyError)):
        with pytest.raises(sinew.SinewError) as e:
            sim.run(key)
        assert isinstance(e.value, cls)
        with pytest.raises(sinew.SinewError) as e:
            sim.trace(0, key)
        assert isinstance(e.value, cls)
    assert sim.run(-1) is sim.runs[-1]
    from sinew.mujoco import data_index

    values = np.arange(4.0)
    index = [np.array([0, 1]), np.array([2, 3])]
    np.testing.assert_array_equal(data_index(values, index, ["a", "b"], "b"), [2.0, 3.0])
    np.testing.assert_array_equal(data_index(values, index, ["a", "b"], -2), [0.0, 1.0])
    for key, cls in ((2, IndexError), ("c", KeyError), (None, TypeError)):
        with pytest.raises(sinew.SinewError) as e:
            data_index(values, index, ["a", "b"], key)
        assert isinstance(e.value, cls)
