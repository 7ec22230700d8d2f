"""Fingers whose tendons run through guide sites (``<sinew:site>``), so that the moment arms
change with the posture: ``Finger.R_at``, ``P_inv_at``, ``tendon_lengths``, the distribution
at a posture (``Distributor.distribute(…, q=…)``, ``distribute_batch(…, q=…)``), and the MJCF
export against MuJoCo itself (``<spatial>`` tendons through ``<site>``s).

The test hand ``tests/hands/guided_sites.urdf`` has two tendons through sites only (one of
whose sites sits on a link behind a rotated fixed joint) and one over pulleys only; the pulley
radii are read from the file with xml.etree (``_hands.parse_hand``), independently of sinew.
The shared fixture ``tests/fixtures/guided_2dof.urdf`` has a tendon with both pulleys and
sites (used where present)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sinew
from _hands import p_inverse, parse_hand

HERE = Path(__file__).resolve().parent
GUIDED = HERE / "hands" / "guided_sites.urdf"
#: Random postures per check (kept small: CI runs the suite on 2 cores).
SAMPLES = 12
#: Central-difference step, rad, and the tolerance on R it gives (O(h²) ≈ 1e-12 m).
H = 1e-5
FD_TOL = 1e-9


def guided_files(repo: Path) -> list[Path]:
    files = [GUIDED]
    shared = repo / "tests" / "fixtures" / "guided_2dof.urdf"
    if shared.is_file():
        files.append(shared)
    return files


def postures(finger: sinew.Finger, rng: np.random.Generator, count: int = SAMPLES) -> np.ndarray:
    lim = finger.joint_limits
    return rng.uniform(lim[:, 0], lim[:, 1], (count, finger.n))


@pytest.fixture(scope="module")
def guided() -> sinew.Finger:
    return sinew.Hand.load(GUIDED)["finger"]


def test_the_guided_finger_is_posture_dependent_and_a_plain_one_is_not(repo, guided):
    assert guided.posture_dependent
    assert np.array_equal(guided.joint_limits, [[-0.2, 1.4], [0.0, 1.5]])
    assert np.array_equal(guided.reference_posture, [0.0, 0.0])
    assert np.allclose(guided.R_at(guided.reference_posture), guided.R, rtol=0, atol=1e-15)
    plain = sinew.Hand.load(repo / "hands" / "examples" / "planar_2dof.urdf")[0]
    assert not plain.posture_dependent
    q = [0.3, 0.7]
    assert np.array_equal(plain.R_at(q), plain.R)
    assert np.array_equal(plain.tendon_lengths(q), np.zeros(3))
    assert not sinew.Distributor(plain).posture_dependent
    assert sinew.Distributor(guided).posture_dependent


def test_joint_limits_are_the_urdf_limits_for_every_finger(repo, hand_file):
    path = repo / hand_file
    file = parse_hand(path)
    for f in sinew.Hand.load(path):
        assert f.joint_limits.shape == (f.n, 2)
        for i, j in enumerate(f.joints):
            want = file.limits.get(j, (-np.pi, np.pi))
            assert tuple(f.joint_limits[i]) == pytest.approx(want, abs=0), (hand_file, j)
        ref = f.reference_posture
        assert np.all(ref >= f.joint_limits[:, 0]) and np.all(ref <= f.joint_limits[:, 1])
    matrix = sinew.Finger.from_matrix([[0.01, -0.01, 0.0], [0.0, 0.01, -0.01]], 1.0, 50.0)
    assert np.array_equal(matrix.joint_limits, [[-np.pi, np.pi]] * 2)
    assert not matrix.posture_dependent


def test_r_at_is_the_pulley_radii_minus_the_derivative_of_the_site_lengths(repo):
    rng = np.random.default_rng(3)
    for path in guided_files(repo):
        f = sinew.Hand.load(path)[0]
        R0 = parse_hand(path).fingers[0].R  # the <sinew:route> radii, read from the file
        for q in postures(f, rng):
            dl = np.zeros((f.n, f.n + 1))
            for i in range(f.n):
                e = np.zeros(f.n)
                e[i] = H
                dl[i] = (f.tendon_lengths(q + e) - f.tendon_lengths(q - e)) / (2 * H)
            R = f.R_at(q)
            assert np.max(np.abs(R - (R0 - dl))) <= FD_TOL, (path.name, q, R, R0 - dl)
        # Lengths are site paths: positive for tendons with sites, 0 for the pulley-only.
        lengths = f.tendon_lengths(f.reference_posture)
        with_sites = np.any(R0 == 0, axis=0) | (lengths > 0)
        assert np.all(lengths[with_sites] > 0)


def test_p_inv_at_inverts_r_at_and_w(guided):
    rng = np.random.default_rng(5)
    n = guided.n
    for q in postures(guided, rng):
        R = guided.R_at(q)
        P_inv = guided.P_inv_at(q)
        assert P_inv.shape == (n + 1, n + 1)
        W, A, a = p_inverse(R, None)  # the file gives no W: the positive unit null vector
        P = np.vstack([R, W])
        assert np.allclose(P @ P_inv, np.eye(n + 1), rtol=0, atol=1e-9)
        assert np.allclose(P_inv, np.column_stack([A, a]), rtol=1e-9, atol=1e-9)
        assert np.all(P_inv[:, n] > 0)
    # At the reference posture it is the finger's own [A a].
    ref = guided.P_inv_at(guided.reference_posture)
    assert np.allclose(ref, np.column_stack([guided.A, guided.a]), rtol=1e-12, atol=1e-9)


def test_distribute_at_a_posture_stays_in_bounds_and_gives_alpha_tau(guided):
    rng = np.random.default_rng(9)
    d = sinew.Distributor(guided)
    qs = postures(guided, rng)
    taus = rng.uniform(-0.6, 0.6, (len(qs), guided.n))
    rows = []
    for q, tau in zip(qs, taus):
        f, alpha, t = d.distribute(tau, q=q)
        assert np.all(f >= d.f_min - 1e-9) and np.all(f <= d.f_max + 1e-9)
        assert 0.0 <= alpha <= 1.0
        assert np.allclose(guided.R_at(q) @ f, alpha * tau, rtol=0, atol=1e-9)
        # It differs from the reference posture's distribution where R differs.
        rows.append((f, alpha, t))
    # One posture per row: the same as one call per row, threaded or not.
    for threads in (None, 1):
        F, A, T = d.distribute_batch(taus, q=qs, threads=threads)
        for k, (f, alpha, t) in enumerate(rows):
            assert np.array_equal(F[k], f) and A[k] == alpha and T[k] == t
    # One posture for every row.
    F, A, _ = d.distribute_batch(taus, q=qs[0])
    assert np.allclose(guided.R_at(qs[0]) @ F.T, A * taus.T, rtol=0, atol=1e-9)
    # Into preallocated arrays.
    out = (np.empty((len(qs), 3)), np.empty(len(qs)), np.empty(len(qs)))
    got = d.distribute_batch(taus, q=qs, out=out)
    assert got[0] is out[0] and np.array_equal(out[0], np.array([r[0] for r in rows]))


def test_without_q_the_distribution_is_the_reference_posture(guided, repo):
    d = sinew.Distributor(guided)
    tau = np.array([0.3, -0.2])
    # (The same map up to rounding: the loader's and the closed form's P⁻¹.)
    same = lambda a, b: np.allclose(a, b, rtol=1e-12, atol=1e-12)  # noqa: E731
    assert same(d.distribute(tau)[0], d.distribute(tau, q=guided.reference_posture)[0])
    taus = np.array([tau, -tau])
    assert same(d.distribute_batch(taus)[0], d.distribute_batch(taus, q=[0.0, 0.0])[0])
    # A finger with constant arms: q is checked and changes nothing.
    plain = sinew.Hand.load(repo / "hands" / "examples" / "planar_2dof.urdf")[0]
    dp = sinew.Distributor(plain)
    assert np.array_equal(dp.distribute(tau)[0], dp.distribute(tau, q=[1.0, 1.0])[0])
    assert np.array_equal(dp.distribute_batch(taus)[0], dp.distribute_batch(taus, q=[[1.0, 0.5], [0.0, 1.0]])[0])


def test_bad_postures_are_model_errors(guided):
    d = sinew.Distributor(guided)
    tau = np.zeros(2)
    for bad in ([0.1], [0.1, 0.2, 0.3], [0.1, np.nan], [np.inf, 0.0]):
        for call in (guided.R_at, guided.P_inv_at, guided.tendon_lengths, lambda q: d.distribute(tau, q=q)):
            with pytest.raises(sinew.errors.ModelError):
                call(bad)
    taus = np.zeros((3, 2))
    with pytest.raises(sinew.errors.ModelError, match=r"shape"):
        d.distribute_batch(taus, q=np.zeros((2, 2)))
    qs = np.zeros((3, 2))
    qs[2, 1] = np.nan
    with pytest.raises(sinew.errors.ModelError) as err:
        d.distribute_batch(taus, q=qs)
    assert err.value.row == 2
    # Torques are still DistributionErrors, naming the row.
    taus[1, 0] = np.nan
    with pytest.raises(sinew.errors.DistributionError) as err:
        d.distribute_batch(taus, q=np.zeros((3, 2)))
    assert err.value.row == 1


# -- MuJoCo ----------------------------------------------------------------------------------


def dense_ten_J(m, d) -> np.ndarray:
    """MuJoCo's tendon Jacobian ∂L/∂qpos (ntendon × nv): dense in older versions, sparse
    (values in data, row structure in the model) from MuJoCo 4."""
    J = np.asarray(d.ten_J)
    if J.ndim == 2:
        return J.copy()
    out = np.zeros((m.ntendon, m.nv))
    for r in range(m.ntendon):
        a = int(m.ten_J_rowadr[r])
        for t in range(int(m.ten_J_rownnz[r])):
            out[r, int(m.ten_J_colind[a + t])] = J[a + t]
    return out


def test_the_export_has_sinews_lengths_and_moment_arms_in_mujoco():
    mujoco = pytest.importorskip("mujoco")
    hand = sinew.Hand.load(GUIDED)
    f = hand["finger"]
    R0 = parse_hand(GUIDED).fingers[0].R
    spatial = np.all(R0 == 0, axis=0)  # flex1, flex2: sites only; ext2: pulleys only
    assert spatial.tolist() == [True, True, False]
    l0 = f.tendon_lengths(np.zeros(f.n))
    rng = np.random.default_rng(13)
    for actuator in ("ideal", "elastic"):
        xml = hand.to_mjcf(actuator=actuator)
        m = mujoco.MjModel.from_xml_string(xml)
        d = mujoco.MjData(m)
        assert m.nsite == 11 and m.ntendon == 3 and m.nu == 3
        tens = [m.tendon(t).id for t in f.tendons]
        acts = [m.actuator(t).id for t in f.tendons]
        dofs = [int(m.joint(j).dofadr[0]) for j in f.joints]
        qadr = [int(m.joint(j).qposadr[0]) for j in f.joints]
        assert m.nv == f.n
        assert list(m.actuator_gear[acts, 0]) == [-1.0, -1.0, 1.0]
        for q in postures(f, rng, 6):
            d.qpos[qadr] = q
            d.qvel[:] = 0.0
            d.ctrl[:] = 0.0
            mujoco.mj_forward(m, d)
            R = f.R_at(q)
            L = d.ten_length[tens]
            # Spatial tendons: the site path itself (no offset); fixed: the excursion R⁰ᵀ q.
            assert np.allclose(L[spatial], f.tendon_lengths(q)[spatial], rtol=0, atol=1e-14)
            assert np.allclose(L[~spatial], (R0.T @ q)[~spatial], rtol=0, atol=1e-15)
            # MuJoCo's moment arms ∂L/∂q: −R(q) for the spatial tendons, +R for the fixed.
            J = dense_ten_J(m, d)[np.ix_(tens, dofs)].T
            sign = np.where(spatial, -1.0, 1.0)
            assert np.allclose(J * sign, R, rtol=0, atol=1e-14)
            if actuator == "ideal":
                # Pull-only tensions through the actuators: qfrc_actuator = R(q) f.
                tension = rng.uniform(0.0, f.f_max, f.n + 1)
                d.ctrl[acts] = tension
                mujoco.mj_forward(m, d)
                assert np.allclose(d.qfrc_actuator[dofs], R @ tension, rtol=0, atol=1e-12)
                d.ctrl[acts] = -5.0
                mujoco.mj_forward(m, d)
                assert np.all(d.actuator_force[acts] == 0.0)
            else:
                # x measured like the excursion e = R⁰ᵀ q − (l(q) − l(0)), x = e just taut.
                ks = m.actuator_gainprm[acts, 0]
                cs = -m.actuator_biasprm[acts, 2]
                q_dot = rng.uniform(-1.0, 1.0, f.n)
                d.qvel[dofs] = q_dot
                e = R0.T @ q - np.where(spatial, f.tendon_lengths(q) - l0, 0.0)
                e_dot = R.T @ q_dot
                x = e + rng.uniform(-0.5, 1.5, f.n + 1) * f.f_max / ks
                d.ctrl[acts] = x
                mujoco.mj_forward(m, d)
                want = np.clip(ks * (x - e) - cs * e_dot, 0.0, f.f_max)
                assert np.allclose(d.actuator_force[acts], want, rtol=1e-9, atol=1e-9)
                assert np.allclose(d.qfrc_actuator[dofs], R @ want, rtol=1e-9, atol=1e-9)


def test_a_tendon_with_pulleys_and_sites_is_refused_naming_it(repo):
    path = repo / "tests" / "fixtures" / "guided_2dof.urdf"
    if not path.is_file():
        pytest.skip("the shared guided fixture is not there")
    hand = sinew.Hand.load(path)
    with pytest.raises(sinew.errors.ModelError, match=r"tendon `ext2`.*pulley routes and guide sites"):
        hand.to_mjcf()


def test_controllers_of_a_guided_finger_use_r_at_the_measured_posture(guided):
    # The joint-space law's command at a posture away from the reference one is the plain
    # controller's on a finger built from R(q) there (same gains, given explicitly).
    q = np.array([0.9, 1.1])
    at_q = sinew.Finger.from_matrix(guided.R_at(q), guided.f_min, guided.f_max)
    K = np.array([0.5, 0.3])
    c = sinew.FingerController(guided, "joint_space", stiffness=K, gains="table_i")
    ref = sinew.FingerController(at_q, "joint_space", stiffness=K, gains="table_i")
    rng = np.random.default_rng(17)
    x = rng.uniform(-0.01, 0.01, 3)
    f = np.full(3, 20.0)
    got, _ = c.tick(q, x, f, np.zeros(3), q_d=q + 0.05)
    want, _ = ref.tick(q, x, f, np.zeros(3), q_d=q + 0.05)
    assert got.fault is None and want.fault is None
    assert np.allclose(got.f_d, want.f_d, rtol=1e-9, atol=1e-9)
    assert np.allclose(got.x_d, want.x_d, rtol=1e-9, atol=1e-12)


def test_the_elastic_bridge_starts_a_guided_finger_pre_tensioned():
    mujoco = pytest.importorskip("mujoco")
    from sinew.mujoco import ElasticBridge

    hand = sinew.Hand.load(GUIDED)
    f = hand["finger"]
    model = mujoco.MjModel.from_xml_string(hand.to_mjcf(actuator="elastic"))
    data = mujoco.MjData(model)
    ElasticBridge(model, data, hand, sinew.HandController(hand, "joint_space"))
    acts = [model.actuator(t).id for t in f.tendons]
    want = 1.5 * f.f_min * f.a / f.a.min()
    assert np.allclose(data.actuator_force[acts], want, rtol=1e-9)
