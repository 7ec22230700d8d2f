"""The torque capability of a finger (``Finger.torque_polytope``, ``torque_vertices``,
``max_joint_torques``, ``capacity_margin``) against independent oracles: scipy's ConvexHull of
the 2^(n+1) tension-box corners mapped through R, and pycapacity's hyperplane-shifting
``joint_torques_polytope``."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

import sinew

pycapacity_human = pytest.importorskip("pycapacity.human")


def corner_images(finger: sinew.Finger, q=None) -> np.ndarray:
    R = finger.R if q is None else finger.R_at(q)
    m = R.shape[1]
    f = np.array(list(itertools.product(*[finger.bounds] * m)))
    return f @ R.T


def unique_facets(normals: np.ndarray, offsets: np.ndarray, tol=1e-9):
    """Rows of (unit normal, offset), one per distinct facet (hull facets come triangulated)."""
    rows = []
    for n, b in zip(normals, offsets):
        if not any(np.linalg.norm(n - m) < 1e-7 and abs(b - c) <= tol for m, c in rows):
            rows.append((n, b))
    return rows


def same_facets(a, b, scale: float) -> bool:
    if len(a) != len(b):
        return False
    return all(
        any(np.linalg.norm(n - m) < 1e-7 and abs(c - d) <= 1e-9 * scale for m, d in b) for n, c in a
    )


def random_finger(rng: np.random.Generator, n: int) -> sinew.Finger:
    while True:
        null = rng.uniform(0.3, 1.0, n + 1)
        R = rng.uniform(-0.02, 0.02, (n, n + 1))
        R -= np.outer(R @ null / (null @ null), null)
        try:
            probe = sinew.Finger.from_matrix(R, 1.0, 1e6)
            f_max = probe.required_f_max(2.0) * rng.uniform(1.2, 4.0)
            return sinew.Finger.from_matrix(R, 2.0, f_max)
        except sinew.errors.SinewError:
            continue


def fingers():
    rng = np.random.default_rng(21)
    out = [("r2_index", None)]
    for n in (1, 2, 3, 4, 5):
        out.append((f"random_{n}", random_finger(rng, n)))
    return out


@pytest.fixture(params=fingers(), ids=lambda p: p[0])
def finger(request, r2_hand_path):
    name, f = request.param
    return sinew.Hand.load(r2_hand_path)["index"] if f is None else f


def test_facets_match_the_convex_hull_of_the_corner_images(finger):
    normals, offsets = finger.torque_polytope()
    n = finger.n
    assert normals.shape[1] == n and offsets.shape == (normals.shape[0],)
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0)
    pts = corner_images(finger)
    scale = np.abs(pts).max()
    if n == 1:
        ours = sorted(zip(normals[:, 0], offsets))
        assert np.allclose([o for _, o in ours], [-pts.min(), pts.max()])
        return
    hull = ConvexHull(pts)
    theirs = unique_facets(hull.equations[:, :-1], -hull.equations[:, -1], 1e-9 * scale)
    ours = list(zip(normals, offsets))
    assert same_facets(ours, theirs, scale), f"{len(ours)} facets vs hull {len(theirs)}"


def test_facets_match_pycapacity(finger):
    if finger.n == 1:
        pytest.skip("pycapacity's hyperplane shifting fails for one joint (no (n−1)-subsets)")
    normals, offsets = finger.torque_polytope()
    lo, hi = finger.bounds
    m = finger.n + 1
    poly = pycapacity_human.joint_torques_polytope(finger.R, np.full(m, lo), np.full(m, hi))
    H, d = np.asarray(poly.H), np.asarray(poly.d).ravel()
    scale = np.abs(corner_images(finger)).max()
    norm = np.linalg.norm(H, axis=1)
    theirs = unique_facets(H / norm[:, None], d / norm, 1e-9 * scale)
    assert same_facets(list(zip(normals, offsets)), theirs, scale)


def test_vertices_are_the_hull_vertices(finger):
    if finger.n > 3:
        with pytest.raises(sinew.errors.SinewError):
            finger.torque_vertices()
        return
    v = finger.torque_vertices()
    pts = corner_images(finger)
    if finger.n == 1:
        assert np.allclose(sorted(v[:, 0]), [pts.min(), pts.max()])
        return
    hull = ConvexHull(pts)
    ref = pts[hull.vertices]
    assert len(v) == len(ref)
    for x in ref:
        assert np.min(np.linalg.norm(v - x, axis=1)) < 1e-9 * np.abs(pts).max()


def test_max_joint_torques_and_margin_match_scipy_linprog(finger):
    n, m = finger.n, finger.n + 1
    R = finger.R
    lo, hi = finger.bounds
    got = finger.max_joint_torques()
    assert got.shape == (n, 2)
    for i in range(n):
        # Variables (f, τ): R f − τ eᵢ = 0.
        A = np.hstack([R, -np.eye(n)[:, [i]]])
        bounds = [(lo, hi)] * m + [(None, None)]
        for sign, col in ((-1.0, 1), (1.0, 0)):
            c = np.zeros(m + 1)
            c[-1] = sign
            r = linprog(c, A_eq=A, b_eq=np.zeros(n), bounds=bounds, method="highs")
            assert r.status == 0
            assert abs(r.x[-1] - got[i, col]) < 1e-7 * hi * np.abs(R).max()
    # The margin of a box: min over its corners of the smallest facet slack.
    normals, offsets = finger.torque_polytope()
    box_lo, box_hi = 0.3 * got[:, 0], 0.3 * got[:, 1]
    corners = np.array(list(itertools.product(*zip(box_lo, box_hi))))
    expected = np.min(offsets[None, :] - corners @ normals.T)
    assert abs(finger.capacity_margin(box_lo, box_hi) - expected) < 1e-12 * np.abs(offsets).max()
    assert finger.capacity_margin(np.zeros(n), np.zeros(n)) > 0


def test_guided_finger_posture(repo):
    f = sinew.Hand.load(repo / "hands" / "examples" / "guided_3dof.urdf")["finger"]
    q = np.array([0.5, 0.6, 0.3])
    normals, offsets = f.torque_polytope(q)
    hull = ConvexHull(corner_images(f, q))
    scale = np.abs(corner_images(f, q)).max()
    theirs = unique_facets(hull.equations[:, :-1], -hull.equations[:, -1], 1e-9 * scale)
    assert same_facets(list(zip(normals, offsets)), theirs, scale)
    assert not np.allclose(offsets, f.torque_polytope()[1])


def test_bad_arguments_raise():
    f = random_finger(np.random.default_rng(1), 2)
    with pytest.raises(sinew.errors.SinewError, match="tau_lo has 3 entries"):
        f.capacity_margin([0, 0, 0], [0, 0])
    with pytest.raises(sinew.errors.SinewError, match="lower end"):
        f.capacity_margin([1, 0], [0, 0])
    with pytest.raises(sinew.errors.SinewError):
        f.capacity_margin([np.nan, 0], [0, 0])
    with pytest.raises(sinew.errors.SinewError):
        f.torque_polytope([0.0])


def test_design_radii_returns_a_better_hand_text(r2_hand_path):
    text = r2_hand_path.read_text(encoding="utf-8")
    lo, hi = [-0.5, -0.5, -0.3], [0.5, 1.0, 0.3]
    new = sinew.design_radii(text, "index", lo, hi)
    before = sinew.Hand.from_string(text)["index"].capacity_margin(lo, hi)
    after = sinew.Hand.from_string(new)["index"].capacity_margin(lo, hi)
    assert after >= before and after > 0 > before
    old_lines, new_lines = text.splitlines(), new.splitlines()
    assert len(old_lines) == len(new_lines)
    changed = [(a, b) for a, b in zip(old_lines, new_lines) if a != b]
    assert changed and all("radius=" in a for a, _ in changed)
    balanced = sinew.design_radii(text, "index", lo, hi, keep_balanced=True)
    assert sinew.Hand.from_string(balanced)["index"].balanced
    with pytest.raises(sinew.errors.SinewError, match="radius range"):
        sinew.design_radii(text, "index", lo, hi, radius_range=(0.02, 0.01))
    with pytest.raises(sinew.errors.SinewError, match="no finger"):
        sinew.design_radii(text, "nope", lo, hi)
