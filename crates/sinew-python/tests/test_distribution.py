"""Tension distribution from Python: the tendon model, ``Distributor`` against the numpy
reference (tests/reference.py) and scipy's linprog, the Sec. II-D study through
``distribute_batch``, bad input, and ``sinew.units``.

Run: ``python -m pytest tests/test_distribution.py -q`` (from crates/sinew-python).
"""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest

import reference as ref
import sinew
from conftest import hand_files
from sinew import units

LBF = 4.4482216152605  # N per lbf, by definition
INLBF = 0.0254 * LBF  # N·m per in·lbf

# (method, iterations) of every distribution tested.
METHODS = [("exact", 1), ("paper", 0), ("paper", 1), ("paper", 3)]
METHOD_IDS = ["exact", "paper-0", "paper-1", "paper-3"]


# ----------------------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------------------


def assert_close(actual, expected, rel, scale=None, what=""):
    """max |actual − expected| ≤ rel · scale (scale: max |expected|, at least 1e-300)."""
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    if scale is None:
        scale = max(float(np.max(np.abs(expected))) if expected.size else 0.0, 1e-300)
    err = float(np.max(np.abs(actual - expected))) if expected.size else 0.0
    assert err <= rel * scale, f"{what}: max error {err:.3e} > {rel:.1e} × {scale:.3e}"


def fingers_of(repo, hand_file):
    hand = sinew.Hand.load(repo / hand_file)
    names = hand.finger_names
    assert len(names) >= 1
    return [(name, hand[name]) for name in names]


def random_torques(finger, rng, count):
    """Torques from far inside the feasible set (α = 1) to ~10× beyond it (α ≪ 1), plus a few
    special rows: zero, single-joint torques, and equal torques on every joint."""
    n = finger.n
    # A torque scale: what f_max on the strongest tendon of each joint produces.
    reach = finger.f_max * np.max(np.abs(finger.R), axis=1)
    mag = np.exp(rng.uniform(np.log(1e-3), np.log(10.0), (count, 1)))
    taus = rng.uniform(-1.0, 1.0, (count, n)) * reach[None, :] * mag
    special = [np.zeros(n)]
    for j in range(n):
        for s in (-1.0, 0.3, 1.0, 5.0):
            e = np.zeros(n)
            e[j] = s * reach[j]
            special.append(e)
    special.append(np.full(n, reach.mean()))
    special.append(np.full(n, -2.0 * reach.mean()))
    return np.vstack([np.array(special), taus])


def reference_distribute(finger, dist, taus, method, iterations):
    """The numpy reference with the finger's own A and a and the distributor's bounds."""
    return ref.distribute(finger.A, finger.a, dist.f_min, dist.f_max, taus, method, iterations)


def t_scale(finger, f_max):
    return f_max / float(np.min(finger.a))


@pytest.fixture(scope="module")
def r2_hand(r2_hand_path):
    return sinew.Hand.load(r2_hand_path)


@pytest.fixture(scope="module")
def r2(r2_hand):
    return r2_hand["index"]


# ----------------------------------------------------------------------------------------
# The tendon model (Sec. II-A, eq. 12)
# ----------------------------------------------------------------------------------------


def test_hand_files_are_found(repo):
    files = hand_files()
    assert "hands/robonaut2/hand.urdf" in files
    assert all((repo / f).is_file() for f in files)


def test_r2_model_matches_eq12(r2):
    model = ref.r2_index_model()
    assert r2.n == 3
    assert len(r2.joints) == 3 and len(r2.tendons) == 4
    assert r2.R.shape == (3, 4) and r2.W.shape == (4,)
    assert r2.A.shape == (4, 3) and r2.a.shape == (4,)
    for arr in (r2.R, r2.W, r2.A, r2.a, r2.singular_values):
        assert isinstance(arr, np.ndarray) and arr.dtype == np.float64
    assert_close(r2.R, model.R, 1e-12, what="R")
    assert_close(r2.W, model.W, 1e-12, what="W")
    assert_close(r2.A, model.A, 1e-12, what="A")
    assert_close(r2.a, model.a, 1e-12, what="a")
    # [A a] = P⁻¹ (eq. 2), a > 0.
    P = np.vstack([r2.R, r2.W])
    assert_close(P @ np.column_stack([r2.A, r2.a]), np.eye(4), 1e-12, scale=1.0, what="P P⁻¹")
    assert np.all(r2.a > 0)


def test_r2_model_figures(r2):
    model = ref.r2_index_model()
    assert r2.balanced is False
    # Eq. 12 gives max a / min a = 1.875 (docs/algorithm.md); `imbalance` (the ratio − 1) is
    # checked for every finger by test_imbalance_is_ratio_minus_one.
    assert model.ratio == pytest.approx(1.875, rel=1e-12)
    assert float(r2.a.max() / r2.a.min()) == pytest.approx(model.ratio, rel=1e-12)
    s = np.linalg.svd(model.R, compute_uv=False)
    assert_close(r2.singular_values, s, 1e-12, what="singular values")
    assert r2.condition_number == pytest.approx(s[0] / s[-1], rel=1e-12)
    # Eq. 9: f_max ≥ f_min · max a / min a.
    for f_min in (0.0, 1.0, 2 * LBF, 8.896443, 123.4):
        assert r2.required_f_max(f_min) == pytest.approx(f_min * model.ratio, rel=1e-12, abs=0)
    assert r2.required_f_max(2 * LBF) / LBF == pytest.approx(3.75, abs=5e-3)
    # Bounds as in the hand file (<sinew:tension min="8.896443" max="177.928865"/>).
    assert r2.f_min == 8.896443 and r2.f_max == 177.928865
    assert r2.bounds == (r2.f_min, r2.f_max)
    assert r2.tendon_stiffness == [20000.0] * 4


def test_r2_apply(r2):
    rng = np.random.default_rng(1)
    for _ in range(5):
        f = rng.uniform(0, 100, 4)
        tau, t = r2.apply(f)
        assert_close(tau, r2.R @ f, 1e-13, what="R f")
        assert t == pytest.approx(float(r2.W @ f), rel=1e-13)


def test_from_matrix_matches_numpy():
    # Default W: the positive unit null vector, and then eq. 3: A = R⁺, a = W⁺.
    R = ref.R2_INDEX_RADII_INCHES * 0.0254
    f = sinew.Finger.from_matrix(R, 2 * LBF, 40 * LBF)
    model = ref.tendon_model(R)
    assert_close(f.W, model.W, 1e-12, what="W")
    assert_close(np.linalg.norm(f.W), 1.0, 1e-12, what="|W|")
    assert_close(f.A, np.linalg.pinv(R), 1e-12, what="A = R⁺")
    assert_close(f.a, np.linalg.pinv(model.W[None, :])[:, 0], 1e-12, what="a = W⁺")
    assert f.joints == ["q0", "q1", "q2"] and f.tendons == ["t0", "t1", "t2", "t3"]
    assert f.bounds == (2 * LBF, 40 * LBF)
    # With W as printed: the same model as the hand file.
    g = sinew.Finger.from_matrix(R, 2 * LBF, 40 * LBF, W=ref.R2_INDEX_INTERNAL, name="r2")
    assert g.name == "r2"
    assert_close(g.A, ref.r2_index_model().A, 1e-12, what="A")


def test_every_finger_model_matches_numpy(repo, hand_file):
    for name, finger in fingers_of(repo, hand_file):
        model = ref.tendon_model(finger.R, finger.W)
        assert finger.R.shape == (finger.n, finger.n + 1), name
        assert_close(finger.A, model.A, 1e-11, what=f"{name}: A")
        assert_close(finger.a, model.a, 1e-11, what=f"{name}: a")
        assert finger.balanced == (model.ratio - 1.0 <= 1e-9), name
        s = np.linalg.svd(finger.R, compute_uv=False)
        assert finger.condition_number == pytest.approx(s[0] / s[-1], rel=1e-10), name
        assert finger.required_f_max(finger.f_min) == pytest.approx(
            finger.f_min * model.ratio, rel=1e-12
        ), name
        assert 0 <= finger.f_min < finger.f_max


def test_imbalance_is_the_ratio_of_a(repo, hand_file):
    # imbalance = max a / min a (1 when balanced, eq. 11), as in the Rust API and the CLI.
    for name, finger in fingers_of(repo, hand_file):
        model = ref.tendon_model(finger.R, finger.W)
        assert finger.imbalance == pytest.approx(model.ratio, rel=1e-9, abs=1e-12), name
        assert (finger.imbalance - 1.0 <= 1e-9) == finger.balanced, name


def test_balanced_examples_are_balanced(repo):
    assert sinew.Hand.load(repo / "hands/examples/balanced_3dof.urdf")["finger"].balanced
    assert sinew.Hand.load(repo / "hands/examples/gripper_3finger.urdf")["hook"].balanced


# ----------------------------------------------------------------------------------------
# Distributor against the numpy reference
# ----------------------------------------------------------------------------------------


def test_distributor_properties(r2):
    d = sinew.Distributor(r2)
    assert (d.f_min, d.f_max) == r2.bounds
    assert d.method == "exact" and d.n == 3
    d = sinew.Distributor(r2, f_min=2 * LBF, f_max=40 * LBF, method="paper", iterations=0)
    assert (d.f_min, d.f_max) == (2 * LBF, 40 * LBF)
    assert d.method == "paper" and d.iterations == 0


@pytest.mark.parametrize("method,iterations", METHODS, ids=METHOD_IDS)
def test_distribute_matches_reference(repo, hand_file, method, iterations):
    rng = np.random.default_rng(zlib.crc32(f"{hand_file}/{method}/{iterations}".encode()))
    for name, finger in fingers_of(repo, hand_file):
        d = sinew.Distributor(finger, method=method, iterations=iterations)
        taus = random_torques(finger, rng, 1500)
        f, alpha, t = d.distribute_batch(taus)
        assert f.shape == (len(taus), finger.n + 1) and f.dtype == np.float64
        assert alpha.shape == (len(taus),) and t.shape == (len(taus),)
        rf, ralpha, rt = reference_distribute(finger, d, taus, method, iterations)
        what = f"{hand_file}:{name} {method}/{iterations}"
        assert_close(f, rf, 1e-9, scale=d.f_max, what=what + " f")
        assert_close(alpha, ralpha, 1e-9, scale=1.0, what=what + " α")
        assert_close(t, rt, 1e-9, scale=t_scale(finger, d.f_max), what=what + " t")
        # Both the unscaled and the scaled case were exercised.
        assert np.any(alpha == 1.0) and np.any(alpha < 0.5), what
        # Independently of the reference: R f = α τ, W f = t, α ∈ (0, 1].
        assert_close(f @ finger.R.T, alpha[:, None] * taus, 1e-9,
                     scale=d.f_max * np.abs(finger.R).max(), what=what + " R f = α τ")
        assert_close(f @ finger.W, t, 1e-9, scale=d.f_max * np.abs(finger.W).sum(),
                     what=what + " W f = t")
        assert np.all((alpha > 0) & (alpha <= 1)), what
        if method == "exact":
            # Always within bounds, lowest tension at f_min.
            assert np.all((f >= d.f_min) & (f <= d.f_max)), what
            assert_close(f.min(axis=1), np.full(len(f), d.f_min), 1e-9, scale=d.f_max,
                         what=what + " min f = f_min")


@pytest.mark.parametrize("method,iterations", METHODS, ids=METHOD_IDS)
def test_distribute_matches_reference_other_bounds(r2, method, iterations):
    # f_min = 0 and bounds right at eq. 9, on the unbalanced R2 finger.
    rng = np.random.default_rng(7)
    taus = random_torques(r2, rng, 1000)
    for f_min, f_max in ((0.0, 50.0), (1 * LBF, 8 * LBF), (3.0, r2.required_f_max(3.0) * 1.01)):
        d = sinew.Distributor(r2, f_min=f_min, f_max=f_max, method=method, iterations=iterations)
        f, alpha, t = d.distribute_batch(taus)
        rf, ralpha, rt = reference_distribute(r2, d, taus, method, iterations)
        what = f"[{f_min}, {f_max}] {method}/{iterations}"
        assert_close(f, rf, 1e-9, scale=f_max, what=what + " f")
        assert_close(alpha, ralpha, 1e-9, scale=1.0, what=what + " α")
        assert_close(t, rt, 1e-9, scale=t_scale(r2, f_max), what=what + " t")


def test_paper_equals_exact_when_balanced_or_f_min_zero(repo, r2):
    # Sec. II-C: no iteration is needed for a balanced finger or f_min = 0.
    rng = np.random.default_rng(3)
    bal = sinew.Hand.load(repo / "hands/examples/balanced_3dof.urdf")["finger"]
    for finger, f_min, f_max in ((bal, bal.f_min, bal.f_max), (r2, 0.0, 40 * LBF)):
        taus = random_torques(finger, rng, 2000)
        fe, ae, _ = sinew.Distributor(finger, f_min, f_max, "exact").distribute_batch(taus)
        fp, ap, _ = sinew.Distributor(finger, f_min, f_max, "paper", 0).distribute_batch(taus)
        assert_close(fp, fe, 1e-9, scale=f_max, what="f")
        assert_close(ap, ae, 1e-9, scale=1.0, what="α")


@pytest.mark.parametrize("method,iterations", METHODS, ids=METHOD_IDS)
def test_batch_equals_single_calls(repo, hand_file, method, iterations):
    rng = np.random.default_rng(11)
    for name, finger in fingers_of(repo, hand_file):
        d = sinew.Distributor(finger, method=method, iterations=iterations)
        taus = random_torques(finger, rng, 300)
        f, alpha, t = d.distribute_batch(taus)
        for i, tau in enumerate(taus):
            fi, ai, ti = d.distribute(tau)
            assert isinstance(fi, np.ndarray) and fi.shape == (finger.n + 1,)
            assert isinstance(ai, float) and isinstance(ti, float)
            assert np.array_equal(fi, f[i]) and ai == alpha[i] and ti == t[i], (name, i)
        # One thread or all: the same numbers.
        f1, a1, t1 = d.distribute_batch(taus, threads=1)
        assert np.array_equal(f1, f) and np.array_equal(a1, alpha) and np.array_equal(t1, t)
        f2, a2, t2 = d.distribute_batch(taus, threads=2)
        assert np.array_equal(f2, f) and np.array_equal(a2, alpha) and np.array_equal(t2, t)


def test_distribute_accepts_array_likes(r2):
    d = sinew.Distributor(r2, method="paper")
    rng = np.random.default_rng(5)
    taus = random_torques(r2, rng, 200)
    f, alpha, t = d.distribute_batch(taus)
    # Lists, strided views and integer arrays give the same results.
    for other in (taus.tolist(), np.repeat(taus, 2, axis=0)[::2], taus[:, ::-1][:, ::-1]):
        g, b, u = d.distribute_batch(other)
        assert np.array_equal(g, f) and np.array_equal(b, alpha) and np.array_equal(u, t)
    g, b, u = d.distribute(list(taus[3]))
    assert np.array_equal(g, f[3]) and b == alpha[3] and u == t[3]
    ints = np.array([[1, -2, 3], [0, 0, 0]])
    g, b, u = d.distribute_batch(ints)
    rf, ralpha, _ = reference_distribute(r2, d, ints.astype(float), "paper", 1)
    assert_close(g, rf, 1e-9, scale=d.f_max, what="int torques")
    # Empty batch: empty results (or a clean ValueError), never a crash.
    try:
        g, b, u = d.distribute_batch(np.zeros((0, 3)))
    except ValueError:
        pass
    else:
        assert g.shape == (0, 4) and b.shape == (0,) and u.shape == (0,)


def test_distribute_batch_fortran_order(r2):
    # A column-major (Fortran-ordered) or transposed array is the same (N, n) matrix.
    d = sinew.Distributor(r2)
    taus = random_torques(r2, np.random.default_rng(6), 50)
    f, alpha, t = d.distribute_batch(taus)
    # (numpy's own fancy indexing `taus[:, [0, 1, 2]]` returns such an array.)
    for other in (np.asfortranarray(taus), np.ascontiguousarray(taus.T).T, taus[:, [0, 1, 2]]):
        assert other.flags["F_CONTIGUOUS"] and not other.flags["C_CONTIGUOUS"]
        g, b, u = d.distribute_batch(other)
        assert np.array_equal(g, f) and np.array_equal(b, alpha) and np.array_equal(u, t)


def test_huge_torques(r2):
    # Torques beyond 1e150 N·m are normalised first: finite, in bounds, α τ reproduced.
    taus = np.array([[1e200, -3e199, 5e199], [1e300, 1e300, 1e300], [-1e308, 0.0, 1.0]])
    for method, iterations in METHODS:
        d = sinew.Distributor(r2, method=method, iterations=iterations)
        f, alpha, t = d.distribute_batch(taus)
        assert np.all(np.isfinite(f)) and np.all(np.isfinite(alpha)) and np.all(np.isfinite(t))
        rf, ralpha, rt = reference_distribute(r2, d, taus, method, iterations)
        assert_close(f, rf, 1e-9, scale=d.f_max, what=f"{method} f")
        assert_close(alpha, ralpha, 1e-9, what=f"{method} α")
        if method == "exact":
            assert np.all((f >= d.f_min) & (f <= d.f_max))


# ----------------------------------------------------------------------------------------
# Against scipy's linprog (the exact method is the lexicographic LP optimum)
# ----------------------------------------------------------------------------------------


def test_exact_matches_linprog(repo, hand_file):
    pytest.importorskip("scipy")
    rng = np.random.default_rng(17)
    for name, finger in fingers_of(repo, hand_file):
        d = sinew.Distributor(finger, method="exact")
        taus = random_torques(finger, rng, 40)
        f, alpha, t = d.distribute_batch(taus)
        for i, tau in enumerate(taus):
            la, lt = ref.lp_exact(finger.A, finger.a, d.f_min, d.f_max, tau)
            assert abs(alpha[i] - la) <= 1e-7, (name, i, alpha[i], la)
            assert abs(t[i] - lt) <= 1e-7 * t_scale(finger, d.f_max), (name, i, t[i], lt)


# ----------------------------------------------------------------------------------------
# The Sec. II-D computational study (docs/reproduction.md)
# ----------------------------------------------------------------------------------------

# The figures of docs/reproduction.md, "Sec. II-D computational study": per method, the points
# out of bounds beyond 1e-9 · f_max, the max / min tension (lbf, 4 decimals), the percentage
# of points out of bounds beyond 1e-9 · f_max and beyond further margins (lbf: percent, 4
# decimals), and the percentage of scaled points (3 decimals).
STUDY = {
    ("paper", 0): dict(out=77451, max=41.1144, min=1.1831, pct=2.2496,
                       margins={0.05: 2.0613, 0.1: 1.8737}),
    ("paper", 1): dict(out=34, max=40.2384, min=1.8988, pct=0.0010,
                       margins={0.1: 0.0004, 0.5: 0.0}),
    ("exact", 1): dict(out=0, max=40.0000, min=2.0000, pct=0.0, margins={}),
}
STUDY_SCALED_PERCENT = 99.914


@pytest.fixture(scope="module")
def study_grid():
    # 151 values −50..100 in·lbf on each joint, converted to N·m with sinew.units, as
    # `sinew sweep --units imperial --torque-range=-50,100 --points 151`.
    values = units.inch_lbf_to_newton_metres(-50.0 + 150.0 * np.arange(151.0) / 150.0)
    g = np.meshgrid(values, values, values, indexing="ij")
    return np.stack([x.ravel() for x in g], axis=1)


@pytest.mark.parametrize("method,iterations", list(STUDY), ids=["paper_first", "paper_capped", "exact"])
def test_sec_2d_study(r2, study_grid, method, iterations):
    expected = STUDY[(method, iterations)]
    f_min, f_max = units.lbf_to_newtons(2.0), units.lbf_to_newtons(40.0)
    d = sinew.Distributor(r2, f_min=f_min, f_max=f_max, method=method, iterations=iterations)
    taus = study_grid
    assert taus.shape == (3_442_951, 3)
    f, alpha, t = d.distribute_batch(taus)
    points = len(taus)
    tol = 1e-9 * f_max
    out = ref.out_of_bounds(f, f_min, f_max, tol)
    assert int(out.sum()) == expected["out"]
    assert round(100.0 * out.sum() / points, 4) == pytest.approx(expected["pct"], abs=1e-9)
    assert round(units.newtons_to_lbf(float(f.max())), 4) == pytest.approx(expected["max"], abs=1e-9)
    assert round(units.newtons_to_lbf(float(f.min())), 4) == pytest.approx(expected["min"], abs=1e-9)
    for margin_lbf, pct in expected["margins"].items():
        beyond = ref.out_of_bounds(f, f_min, f_max, units.lbf_to_newtons(margin_lbf))
        assert round(100.0 * beyond.sum() / points, 4) == pytest.approx(pct, abs=1e-9), margin_lbf
        if pct == 0.0:  # "none beyond"
            assert not beyond.any(), margin_lbf
    assert round(100.0 * np.count_nonzero(alpha < 1.0) / points, 3) == pytest.approx(
        STUDY_SCALED_PERCENT, abs=1e-9
    )
    # The numpy reference agrees on every out-of-bounds point and on a subsample of the rest,
    # including τ = (38, −31, −50) in·lbf, where tendons 2 and 4 tie exactly for the highest
    # tension after the first scaled solution: the pair the re-solve picks (first of equals)
    # decides whether that point stays in bounds, so the count of 34 hinges on rounding there.
    tie = (38 + 50) * 151 * 151 + (-31 + 50) * 151 + (-50 + 50)
    assert np.allclose(taus[tie] / INLBF, [38.0, -31.0, -50.0])
    rows = np.union1d(np.nonzero(out)[0], np.append(np.arange(0, points, 101), tie))
    rf, ralpha, rt = reference_distribute(r2, d, taus[rows], method, iterations)
    assert_close(f[rows], rf, 1e-9, scale=f_max, what="f")
    assert_close(alpha[rows], ralpha, 1e-9, scale=1.0, what="α")
    assert_close(t[rows], rt, 1e-9, scale=t_scale(r2, f_max), what="t")


# ----------------------------------------------------------------------------------------
# Bad input
# ----------------------------------------------------------------------------------------


@pytest.fixture(params=METHODS, ids=METHOD_IDS)
def r2_distributor(request, r2):
    method, iterations = request.param
    return sinew.Distributor(r2, method=method, iterations=iterations)


def test_wrong_length_raises(r2_distributor):
    d = r2_distributor
    for tau in ([], [1.0], [1.0, 2.0], [1.0, 2.0, 3.0, 4.0], np.zeros(9)):
        with pytest.raises(sinew.DistributionError) as e:
            d.distribute(tau)
        assert isinstance(e.value, sinew.SinewError) and isinstance(e.value, ValueError)
        assert e.value.row is None


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_torque_raises(r2_distributor, bad):
    d = r2_distributor
    for joint in range(3):
        tau = [0.1, -0.2, 0.3]
        tau[joint] = bad
        with pytest.raises(sinew.DistributionError) as e:
            d.distribute(tau)
        assert e.value.joint == joint
        assert e.value.row is None
    taus = np.full((50, 3), 0.25)
    taus[17, 2] = bad
    taus[31, 0] = bad
    with pytest.raises(sinew.DistributionError) as e:
        d.distribute_batch(taus)
    assert e.value.row == 17 and e.value.joint == 2
    with pytest.raises(sinew.DistributionError) as e:
        d.distribute_batch(taus, threads=1)
    assert e.value.row == 17 and e.value.joint == 2
    # The distributor still works afterwards.
    f, alpha, t = d.distribute([0.1, 0.2, 0.3])
    assert np.all(np.isfinite(f))


def test_wrong_shaped_batch_raises(r2_distributor):
    d = r2_distributor
    bad_inputs = [
        np.zeros(3),  # 1-D
        np.zeros((4, 2)),
        np.zeros((4, 4)),
        np.zeros((2, 4, 3)),
        np.zeros((0,)),
        [[1.0, 2.0, 3.0], [1.0, 2.0]],  # ragged
        "not an array",
        None,
        [["a", "b", "c"]],
    ]
    for x in bad_inputs:
        with pytest.raises((ValueError, TypeError)):
            d.distribute_batch(x)
    for x in ("abc", None, [[1.0, 2.0, 3.0]], {"a": 1}):
        with pytest.raises((ValueError, TypeError)):
            d.distribute(x)


def test_bounds_failing_eq9_raise(r2):
    f_min = 2 * LBF
    required = r2.required_f_max(f_min)
    with pytest.raises(sinew.ModelError):
        sinew.Distributor(r2, f_min=f_min, f_max=required * 0.999)
    with pytest.raises(sinew.ModelError):
        sinew.Distributor(r2, f_min=f_min, f_max=3.7 * LBF, method="paper")
    # Exactly at eq. 9 is accepted; so is f_min = 0 with any f_max > 0.
    sinew.Distributor(r2, f_min=f_min, f_max=required)
    sinew.Distributor(r2, f_min=0.0, f_max=1e-3)
    # Invalid bounds.
    for lo, hi in ((-1.0, 10.0), (10.0, 10.0), (20.0, 10.0), (math.nan, 10.0), (1.0, math.inf)):
        with pytest.raises(sinew.ModelError):
            sinew.Distributor(r2, f_min=lo, f_max=hi)


def test_bad_method_raises(r2):
    with pytest.raises(ValueError):
        sinew.Distributor(r2, method="simplex")
    for it in (-1, 256, 10**30):
        with pytest.raises((ValueError, OverflowError, TypeError)):
            sinew.Distributor(r2, method="paper", iterations=it)


def test_uncontrollable_matrix_raises():
    # Null vector (1, 1, −1) · …: not all-positive, so not tendon-controllable.
    with pytest.raises(sinew.ModelError):
        sinew.Finger.from_matrix([[0.01, 0.0, 0.01], [0.0, 0.01, 0.01]], 1.0, 10.0)
    with pytest.raises(sinew.ModelError):
        sinew.Finger.from_matrix([[0.01, 0.01], [0.01, 0.01]], 1.0, 10.0)  # not n × (n+1)
    with pytest.raises(sinew.ModelError):
        sinew.Finger.from_matrix([[0.01, -0.01]], 5.0, 10.0, W=[1.0, 1.0, 1.0])


# ----------------------------------------------------------------------------------------
# sinew.units
# ----------------------------------------------------------------------------------------


def test_unit_constants():
    assert units.METRES_PER_INCH == 0.0254
    assert units.NEWTONS_PER_LBF == 4.4482216152605
    assert units.NEWTON_METRES_PER_INCH_LBF == 0.0254 * 4.4482216152605
    assert units.RADIANS_PER_DEGREE == math.pi / 180.0
    assert units.STANDARD_GRAVITY == 9.80665
    assert ref.NEWTONS_PER_LBF == units.NEWTONS_PER_LBF
    assert ref.NEWTON_METRES_PER_INCH_LBF == units.NEWTON_METRES_PER_INCH_LBF


CONVERSIONS = [
    (units.inches_to_metres, units.metres_to_inches, 0.0254),
    (units.lbf_to_newtons, units.newtons_to_lbf, 4.4482216152605),
    (units.inch_lbf_to_newton_metres, units.newton_metres_to_inch_lbf, 0.0254 * 4.4482216152605),
    (units.degrees_to_radians, units.radians_to_degrees, math.pi / 180.0),
]


@pytest.mark.parametrize("to_si,from_si,k", CONVERSIONS, ids=["in", "lbf", "in·lbf", "deg"])
def test_unit_conversions(to_si, from_si, k):
    for x in (0.0, 1.0, -2.5, 40.0, 1e6):
        y = to_si(x)
        assert isinstance(y, float) and y == x * k
        z = from_si(y)
        assert isinstance(z, float) and z == pytest.approx(x, rel=1e-15, abs=0)
        assert from_si(x) == x / k
    assert to_si(3) == 3 * k and isinstance(to_si(3), float)
    arr = np.array([[0.0, 1.0, -2.5], [40.0, 1e6, 0.15]])
    y = to_si(arr)
    assert isinstance(y, np.ndarray) and y.shape == arr.shape
    assert np.array_equal(y, arr * k)
    assert np.array_equal(from_si(arr), arr / k)
    assert_close(from_si(to_si(arr)), arr, 1e-15, what="round trip")
    assert units.lbf_to_newtons(40.0) == pytest.approx(177.92886461042, abs=1e-9)


def test_distribute_batch_into_preallocated_arrays(repo):
    """out= writes the same results into the caller's arrays and returns them; wrong shapes,
    dtypes, read-only or non-contiguous arrays are refused with ValueError or TypeError."""
    finger = sinew.Hand.load(repo / "hands/robonaut2/hand.urdf")["index"]
    d = sinew.Distributor(finger)
    taus = np.random.default_rng(7).uniform(-0.5, 0.5, (1000, finger.n))
    ref = d.distribute_batch(taus)
    out = (np.full((1000, finger.n + 1), np.nan), np.full(1000, np.nan), np.full(1000, np.nan))
    got = d.distribute_batch(taus, out=out)
    assert all(g is o for g, o in zip(got, out))
    for g, r in zip(got, ref):
        np.testing.assert_array_equal(g, r)
    bad = [
        (np.empty((999, finger.n + 1)), np.empty(1000), np.empty(1000)),
        (np.empty((1000, finger.n)), np.empty(1000), np.empty(1000)),
        (np.empty((1000, finger.n + 1)), np.empty(1000), np.empty(10)),
        (np.empty((1000, finger.n + 1), dtype=np.float32), np.empty(1000), np.empty(1000)),
        (np.empty((finger.n + 1, 1000)).T, np.empty(1000), np.empty(1000)),
    ]
    ro = np.empty((1000, finger.n + 1))
    ro.flags.writeable = False
    bad.append((ro, np.empty(1000), np.empty(1000)))
    for b in bad:
        with pytest.raises((ValueError, TypeError)):
            d.distribute_batch(taus, out=b)
    # A failing row leaves the error, not a crash, also with out=.
    taus[500, 1] = np.nan
    with pytest.raises(sinew.DistributionError) as info:
        d.distribute_batch(taus, out=out)
    assert info.value.row == 500


def test_a_fresh_batch_reuses_the_last_ones_arrays_only_when_nobody_holds_them(repo):
    """A fresh batch writes into the arrays of the distributor's last fresh batch once the
    caller has dropped them (kept alive by the distributor until then), with every entry
    overwritten; arrays still held, or seen through a view, are never written;
    release_batch_arrays() lets them go."""
    import gc
    import weakref

    finger = sinew.Hand.load(repo / "hands/robonaut2/hand.urdf")["index"]
    d = sinew.Distributor(finger)
    rng = np.random.default_rng(11)
    x = rng.uniform(-2.0, 2.0, (500, finger.n))
    y = rng.uniform(-2.0, 2.0, (500, finger.n))
    expected_x = [r.copy() for r in d.distribute_batch(x, out=tuple(
        np.empty(s) for s in [(500, finger.n + 1), 500, 500]))]
    expected_y = [r.copy() for r in d.distribute_batch(y, out=tuple(
        np.empty(s) for s in [(500, finger.n + 1), 500, 500]))]

    first = d.distribute_batch(x)
    alive = [weakref.ref(r) for r in first]
    del first
    gc.collect()
    assert all(w() is not None for w in alive), "the distributor keeps its last arrays"
    second = d.distribute_batch(y)
    assert all(s is w() for s, w in zip(second, alive)), "dropped arrays are reused"
    for s, e in zip(second, expected_y):
        np.testing.assert_array_equal(s, e)

    # Held: a new batch gets new arrays and leaves these alone.
    third = d.distribute_batch(x)
    assert all(t is not s for t, s in zip(third, second))
    for s, e in zip(second, expected_y):
        np.testing.assert_array_equal(s, e)
    for t, e in zip(third, expected_x):
        np.testing.assert_array_equal(t, e)

    # A view of one of them keeps all three from being reused.
    view = third[0][:10]
    del third
    fourth = d.distribute_batch(y)
    np.testing.assert_array_equal(view, expected_x[0][:10])
    for f, e in zip(fourth, expected_y):
        np.testing.assert_array_equal(f, e)

    # Another shape gets new arrays.
    kept = [weakref.ref(r) for r in fourth]
    del fourth
    fifth = d.distribute_batch(x[:100])
    assert all(f is not w() for f, w in zip(fifth, kept))
    np.testing.assert_array_equal(fifth[0], expected_x[0][:100])

    # release_batch_arrays() drops the distributor's reference.
    kept = [weakref.ref(r) for r in fifth]
    del fifth
    d.release_batch_arrays()
    gc.collect()
    assert all(w() is None for w in kept)
