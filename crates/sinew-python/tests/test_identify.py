"""sinew.identify and sinew.excite: a simulated hand whose truth is known (radii and
stiffness perturbed from the file), identified from its excitation log given the nominal
file; the log as a Trace, a DataFrame and a dict; bad logs named by column and row."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import sinew

PLANAR = "hands/examples/planar_2dof.urdf"


def _perturbed(text: str) -> str:
    """`text` with every radius × (1 + 6 %, −4 %, …) and a tendon stiffness of 25 kN/m,
    28 kN/m, … on each tendon (the "true" hand)."""
    factors = iter([1.06, 0.96, 1.08, 0.95, 1.04, 0.97, 1.05, 0.93])
    text = re.sub(
        r'radius="([-0-9.e]+)"',
        lambda m: f'radius="{float(m.group(1)) * next(factors):.6g}"',
        text,
    )
    stiff = iter([25e3, 28e3, 22e3, 31e3])
    return re.sub(
        r'(<sinew:tendon name="[^"]+")',
        lambda m: f'{m.group(1)} stiffness="{next(stiff):.0f}"',
        text,
    )


@pytest.fixture(scope="module")
def truth(repo: Path, tmp_path_factory: pytest.TempPathFactory):
    """(nominal path, true hand, the true hand's trace from its excitation scenario)."""
    nominal = repo / PLANAR
    d = tmp_path_factory.mktemp("identify")
    true_path = d / "true.urdf"
    true_path.write_text(_perturbed(nominal.read_text()))
    scenario = d / "excite.toml"
    scenario.write_text(sinew.excite(true_path, "finger", hand_ref="true.urdf", levels=12))
    sim = sinew.simulate(scenario)
    return nominal, sinew.Hand.load(true_path), sim.trace(0, "finger")


def test_excite_writes_a_scenario_that_runs(truth):
    _, _, trace = truth
    assert trace.t.size > 1000
    # Every joint moved over a good part of its range.
    assert np.all(np.ptp(trace.q, axis=0) > 0.3)


def test_identify_recovers_the_true_radii_and_stiffness(truth):
    nominal, true_hand, trace = truth
    id_ = sinew.identify(trace, nominal, "finger")
    true_r = true_hand["finger"].R
    nominal_r = sinew.Hand.load(nominal)["finger"].R
    scale = np.abs(true_r).max()
    # The nominal file is off by up to 8 % of a radius; the fit (with the file's conduit
    # friction, the default) lands within 2 % of the largest radius.
    assert np.abs(nominal_r - true_r).max() > 0.03 * scale
    assert np.abs(id_.radii - true_r).max() < 0.02 * scale
    truth_k = np.array([25e3, 28e3, 22e3])
    assert np.all(np.abs(id_.stiffness / truth_k - 1) < 0.10)
    assert id_.radii.shape == (2, 3) and id_.std_errors["radii"].shape == (2, 3)
    assert np.all(id_.std_errors["stiffness"] > 0)
    assert np.all(np.isfinite(id_.residual_rms)) and id_.condition >= 1
    # The corrected file loads and holds the identified radii (7 significant digits).
    fixed = sinew.Hand.from_string(id_.text, "fixed.urdf")["finger"]
    np.testing.assert_allclose(fixed.R, id_.radii, rtol=1e-6, atol=1e-12)
    assert id_.report["finger"] == "finger" and len(id_.report["tendons"]) == 3
    # The residual series: with the identified values at the fit's residual RMS, with the
    # file's far larger.
    after = np.sqrt(np.mean(id_.residuals**2, axis=1))
    before = np.sqrt(np.mean(id_.nominal_residuals**2, axis=1))
    assert id_.residuals.shape == (3, trace.t.size)
    np.testing.assert_allclose(after, id_.residual_rms, rtol=0.02)
    assert np.all(before > 5 * after)


def test_a_dataframe_a_dict_and_a_trace_give_the_same_estimates(truth):
    pd = pytest.importorskip("pandas")
    nominal, _, trace = truth
    cols = {"t_s": trace.t, "alpha": trace.alpha}
    for j, joint in enumerate(trace.joints):
        cols[f"q_{joint}_rad"] = trace.q[:, j]
    for k, tendon in enumerate(trace.tendons):
        cols[f"f_{tendon}_n"] = trace.f[:, k]
        cols[f"x_{tendon}_m"] = trace.x[:, k]
    a = sinew.identify(trace, nominal, "finger", fit="radii,stiffness")
    b = sinew.identify(cols, nominal, "finger", fit=["radii", "stiffness"])
    c = sinew.identify(pd.DataFrame(cols), nominal, "finger", fit="radii,stiffness")
    for other in (b, c):
        np.testing.assert_array_equal(a.radii, other.radii)
        np.testing.assert_array_equal(a.stiffness, other.stiffness)
    # Only what was asked for is fitted: friction keeps the file's value.
    assert all(not t["conduit_friction"]["determined"] for t in a.report["tendons"])


def test_bad_logs_name_the_column_and_row(truth):
    nominal, _, trace = truth
    base = {"t_s": trace.t.copy()}
    for j, joint in enumerate(trace.joints):
        base[f"q_{joint}_rad"] = trace.q[:, j].copy()
    for k, tendon in enumerate(trace.tendons):
        base[f"f_{tendon}_n"] = trace.f[:, k].copy()
        base[f"x_{tendon}_m"] = trace.x[:, k].copy()

    missing = dict(base)
    del missing["x_planar_t2_m"]
    with pytest.raises(sinew.IdentifyError, match="x_planar_t2_m") as e:
        sinew.identify(missing, nominal, "finger")
    assert e.value.column == "x_planar_t2_m"

    nan = dict(base)
    nan["f_planar_t1_n"] = base["f_planar_t1_n"].copy()
    nan["f_planar_t1_n"][17] = np.nan
    with pytest.raises(sinew.IdentifyError) as e:
        sinew.identify(nan, nominal, "finger")
    assert (e.value.column, e.value.row) == ("f_planar_t1_n", 17)

    back = dict(base)
    back["t_s"] = base["t_s"].copy()
    back["t_s"][40] = back["t_s"][39]
    with pytest.raises(sinew.IdentifyError) as e:
        sinew.identify(back, nominal, "finger")
    assert (e.value.column, e.value.row) == ("t_s", 40)

    short = {k: v[:20] for k, v in base.items()}
    with pytest.raises(sinew.IdentifyError, match="20 data rows"):
        sinew.identify(short, nominal, "finger")

    ragged = dict(base)
    ragged["q_joint1_rad"] = base["q_joint1_rad"][:-1]
    with pytest.raises(sinew.IdentifyError) as e:
        sinew.identify(ragged, nominal, "finger")
    assert e.value.column == "q_joint1_rad"

    with pytest.raises(sinew.ArgumentError, match="fit"):
        sinew.identify(base, nominal, "finger", fit="radii,colour")
    with pytest.raises(sinew.ArgumentError, match="thumb"):
        sinew.identify(base, nominal, "thumb")
    with pytest.raises(sinew.SinewError):
        sinew.excite(nominal, "finger", levels=1)
