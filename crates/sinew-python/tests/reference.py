"""A plain numpy reference of sinew's tension distribution, for the tests and the benchmark.

Everything is vectorised over rows: ``taus`` is an (N, n) array of joint torques (N·m) and the
results are tensions (N, n + 1), α (N,) and t (N,). It follows ``docs/algorithm.md`` and
``crates/sinew-core/src/distribution.rs`` operation by operation (same normalised form, same
order of floating-point operations), so that it agrees with the Rust kernels to rounding — in
practice bit for bit when it is given the same A and a:

* ``exact``: the closed-form optimum over f = α A τ + a t — maximise α ∈ (0, 1], then minimise
  t — evaluated as α* = min(1, min over pairs (l, h) with c_h > c_l of (hi_h − lo_l) /
  (c_h − c_l)) and t = max_i (lo_i − α* c_i), with c_i = (A τ)_i / a_i, lo_i = f_min / a_i and
  hi_i = f_max / a_i;
* ``paper``: Sec. II-B, steps 1–5 (eqs. 5–8), with ``iterations`` re-solves of eq. 8 after the
  first scaled solution (0 = stop after it, 1 = the paper's cap).

``tendon_model`` computes W, A and a of a tendon map with numpy (SVD, pinv) as sinew does;
``r2_index_model`` is the Robonaut-2 index finger of eq. 12 in SI. ``lp_exact`` solves the same
problem as ``exact`` with ``scipy.optimize.linprog`` (two-stage LP), if scipy is installed.

Only numpy is needed (scipy for ``lp_exact``); this file does not import sinew.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

#: Metres per inch, newtons per pound-force (exact by definition).
METRES_PER_INCH = 0.0254
NEWTONS_PER_LBF = 4.4482216152605
NEWTON_METRES_PER_INCH_LBF = METRES_PER_INCH * NEWTONS_PER_LBF

#: R of the Robonaut-2 index finger as printed in eq. 12, inches (rows: yaw, proximal, medial;
#: columns: tendons 1–4).
R2_INDEX_RADII_INCHES = np.array(
    [
        [0.15, 0.15, -0.15, -0.15],
        [0.265, -0.195, 0.265, -0.195],
        [0.0, 0.0, 0.195, -0.195],
    ]
)
#: W of the Robonaut-2 index finger as printed in eq. 12 (the last row of P).
R2_INDEX_INTERNAL = np.array([0.195, 0.367, 0.281, 0.281])
#: The bounds of the Sec. II-D study, lbf.
R2_STUDY_BOUNDS_LBF = (2.0, 40.0)

#: Torques beyond this magnitude are normalised before c = Â τ (as ``HUGE_TORQUE`` in Rust).
HUGE_TORQUE = 1e150
#: Relative slack (× f_max) of the paper's exit tests (``EXIT_TOLERANCE`` in Rust).
EXIT_TOLERANCE = 1e-12


# ----------------------------------------------------------------------------------------
# The tendon model (Sec. II-A)
# ----------------------------------------------------------------------------------------


@dataclass
class TendonModel:
    """R (n, n+1), W (n+1,), A (n+1, n), a (n+1,) and the singular values of R."""

    R: np.ndarray
    W: np.ndarray
    A: np.ndarray
    a: np.ndarray
    singular_values: np.ndarray

    @property
    def n(self) -> int:
        return self.R.shape[0]

    @property
    def ratio(self) -> float:
        """max a / min a (1 when balanced, eq. 11)."""
        return float(self.a.max() / self.a.min())

    @property
    def imbalance(self) -> float:
        """max a / min a − 1."""
        return self.ratio - 1.0

    @property
    def condition_number(self) -> float:
        return float(self.singular_values[0] / self.singular_values[-1])

    def required_f_max(self, f_min: float) -> float:
        """The least f_max for which a solution exists at f_min (eq. 9): f_min max a / min a."""
        return f_min * self.ratio

    @property
    def P(self) -> np.ndarray:
        """P = [R; W] (eq. 1)."""
        return np.vstack([self.R, self.W])


def tendon_model(R, W=None) -> TendonModel:
    """The tendon model of R with numpy: ν the positive unit null vector of R (SVD), W = ν by
    default, a = ν / (W·ν) and A = R⁺ − a (W R⁺) (R⁺ = ``np.linalg.pinv``), which is
    P⁻¹ = [A a] for any admissible W and A = R⁺, a = W⁺ (eq. 3) when R Wᵀ = 0."""
    R = np.asarray(R, dtype=float)
    n, m = R.shape
    if m != n + 1:
        raise ValueError(f"R must be n × (n+1); got {R.shape}")
    _, s, vt = np.linalg.svd(R)
    nu = vt[-1].copy()
    if nu.sum() < 0:
        nu = -nu
    if not np.all(nu > 0):
        raise ValueError(f"R is not tendon-controllable: null vector {nu}")
    W = nu.copy() if W is None else np.asarray(W, dtype=float)
    a = nu / (W @ nu)
    r_pinv = np.linalg.pinv(R)  # (n+1, n)
    A = r_pinv - np.outer(a, W @ r_pinv)
    return TendonModel(R=R, W=W, A=A, a=a, singular_values=s)


def r2_index_model() -> TendonModel:
    """The Robonaut-2 index finger of eq. 12 in SI (R in m, W as printed)."""
    return tendon_model(R2_INDEX_RADII_INCHES * METRES_PER_INCH, R2_INDEX_INTERNAL)


# ----------------------------------------------------------------------------------------
# Distribution (Sec. II-B)
# ----------------------------------------------------------------------------------------


def _prepare(A, a, f_min, f_max, taus):
    A = np.asarray(A, dtype=float)
    a = np.asarray(a, dtype=float)
    m, n = A.shape
    if a.shape != (m,) or m != n + 1:
        raise ValueError(f"A must be (n+1, n) and a (n+1,); got {A.shape} and {a.shape}")
    if not np.all(a > 0):
        raise ValueError("a must be all positive")
    if not (0.0 <= f_min < f_max):
        raise ValueError(f"bounds must satisfy 0 <= f_min < f_max; got {f_min}, {f_max}")
    if f_max < f_min * (a.max() / a.min()) * (1.0 - 4.0 * np.finfo(float).eps):
        raise ValueError("the bounds fail eq. 9")
    taus = np.asarray(taus, dtype=float)
    single = taus.ndim == 1
    taus = np.atleast_2d(taus)
    if taus.ndim != 2 or taus.shape[1] != n:
        raise ValueError(f"taus must be (N, {n}); got {taus.shape}")
    if not np.all(np.isfinite(taus)):
        raise ValueError("non-finite torque")
    a_hat = A / a[:, None]  # Â = diag(a)⁻¹ A
    lo = f_min / a
    hi = f_max / a
    gap = hi[None, :] - lo[:, None]  # gap[l, h] = hi_h − lo_l
    # Huge torques: c' = Â (τ / s), α' = α s, cap = s (as in Rust).
    largest = np.max(np.abs(taus), axis=1) if n else np.zeros(len(taus))
    huge = largest > HUGE_TORQUE
    cap = np.where(huge, largest, 1.0)
    unit = np.where(huge[:, None], taus / np.where(huge, largest, 1.0)[:, None], taus)
    # c = Â τ, accumulated joint by joint from 0 in the same order as the Rust kernel (no BLAS,
    # so the rounding is the same).
    c = np.zeros((taus.shape[0], m))
    for j in range(n):
        c = c + a_hat[:, j][None, :] * unit[:, j][:, None]
    return a, lo, hi, gap, c, cap, single


def _finish(a, alpha_p, t, c, cap, f_min, f_max, clamp, single):
    f = a[None, :] * (alpha_p[:, None] * c + t[:, None])
    f = np.where(clamp[:, None], np.clip(f, f_min, f_max), f)
    alpha = np.where(cap == 1.0, alpha_p, alpha_p / cap)
    if single:
        return f[0], float(alpha[0]), float(t[0])
    return f, alpha, t


def _least_internal(c, lo, alpha):
    """t = max_i (lo_i − α c_i) per row."""
    return np.max(lo[None, :] - alpha[:, None] * c, axis=1)


def _exact_kernel(c, lo, hi, gap, cap):
    """(α', t) of the exact optimum per row, as ``exact_kernel`` in Rust."""
    m = c.shape[1]
    ac = cap[:, None] * c
    low = np.max(lo[None, :] - ac, axis=1)
    high = np.min(hi[None, :] - ac, axis=1)
    fits = low <= high
    best = cap.copy()
    with np.errstate(divide="ignore", invalid="ignore"):
        for i in range(m):
            for j in range(i + 1, m):
                dc = c[:, j] - c[:, i]
                q = 1.0 / dc
                # Rust's f64::max ignores a NaN operand; fmax does the same.
                limit = np.fmax(gap[i, j] * q, -gap[j, i] * q)
                best = np.where(dc != 0.0, np.fmin(best, limit), best)
    alpha = np.maximum(best, 0.0)
    alpha = np.where(fits, cap, alpha)
    t = np.where(fits, low, _least_internal(c, lo, alpha))
    return alpha, t


def exact(A, a, f_min, f_max, taus) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The exact method: (f (N, n+1), α (N,), t (N,)) for torques ``taus`` (N, n).

    Maximises α ∈ (0, 1], then minimises t, over f = α A τ + a t within [f_min, f_max]; the
    tensions are clamped to the bounds (rounding only). A 1-D ``taus`` gives one row's
    (f, α, t) with float α and t."""
    a, lo, hi, gap, c, cap, single = _prepare(A, a, f_min, f_max, taus)
    # Normalised huge torques overflow cap · c to ±inf, as in Rust; that is intended.
    with np.errstate(over="ignore", invalid="ignore"):
        alpha_p, t = _exact_kernel(c, lo, hi, gap, cap)
        clamp = np.ones(len(c), dtype=bool)
        return _finish(a, alpha_p, t, c, cap, f_min, f_max, clamp, single)


def _extremes(f):
    """Indices of the lowest and highest tension per row (first of equals, as in Rust)."""
    return np.argmin(f, axis=1), np.argmax(f, axis=1)


def paper(A, a, f_min, f_max, taus, iterations: int = 1, return_info: bool = False):
    """The paper's algorithm (Sec. II-B, steps 1–5): (f, α, t) for torques ``taus`` (N, n).

    1. t₀ = max_i (f_min − A_i τ) / a_i (eq. 5), f = A τ + a t₀ (eq. 6); 2. l, h = lowest and
    highest tension; 3. if f_h ≤ f_max, stop, else the scaled solution of eq. 8 (in normalised
    form α = (hi_h − lo_l) / (c_h − c_l), t = lo_l − α c_l); 4. re-assign l and h; 5. if both fit,
    stop, else solve eq. 8 again — at most ``iterations`` re-solves. The exit tests allow
    1e-12 · f_max of rounding. A degenerate eq. 8 (only possible by rounding) falls back to the
    exact solution, as in Rust. Tensions are not clamped (except on a fallback).

    With ``return_info`` also returns a dict of per-row ``scaled_solutions`` and ``fallback``.
    """
    if iterations < 0:
        raise ValueError("iterations must be >= 0")
    a, lo, hi, gap, c, cap, single = _prepare(A, a, f_min, f_max, taus)
    with np.errstate(over="ignore", invalid="ignore"):
        return _paper(a, lo, hi, gap, c, cap, single, f_min, f_max, iterations, return_info)


def _paper(a, lo, hi, gap, c, cap, single, f_min, f_max, iterations, return_info):
    rows = np.arange(len(c))
    slack = EXIT_TOLERANCE * f_max
    # Step 1: the initial solution at α' = cap (f⁰ / cap for normalised huge torques).
    u = np.max(lo[None, :] / cap[:, None] - c, axis=1)
    f = a[None, :] * (c + u[:, None])
    # Steps 2–3.
    l, h = _extremes(f)
    done = f[rows, h] <= (f_max + slack) / cap
    alpha_p = cap.copy()
    t = cap * u
    solutions = np.zeros(len(c), dtype=np.int64)
    fallback = np.zeros(len(c), dtype=bool)
    active = ~done
    while np.any(active):
        idx = np.nonzero(active)[0]
        li, hi_idx = l[idx], h[idx]
        ci = c[idx]
        dc = ci[np.arange(len(idx)), hi_idx] - ci[np.arange(len(idx)), li]
        with np.errstate(divide="ignore", invalid="ignore"):
            ap = (hi[hi_idx] - lo[li]) / dc
        ok = (dc > 0.0) & (ap > 0.0) & (ap <= cap[idx])
        # Degenerate eq. 8: the exact solution instead.
        bad = idx[~ok]
        if len(bad):
            ea, et = _exact_kernel(c[bad], lo, hi, gap, cap[bad])
            alpha_p[bad] = ea
            t[bad] = et
            solutions[bad] += 1
            fallback[bad] = True
            active[bad] = False
        idx, li, hi_idx, ap = idx[ok], li[ok], hi_idx[ok], ap[ok]
        ci = c[idx]
        tt = lo[li] - ap * ci[np.arange(len(idx)), li]
        alpha_p[idx] = ap
        t[idx] = tt
        solutions[idx] += 1
        stop = solutions[idx] > iterations
        active[idx[stop]] = False
        idx, ap, tt, ci = idx[~stop], ap[~stop], tt[~stop], ci[~stop]
        # Steps 4–5: re-assign the extremes; exit if both fit.
        fi = a[None, :] * (ap[:, None] * ci + tt[:, None])
        nl, nh = _extremes(fi)
        k = np.arange(len(idx))
        fit = (fi[k, nh] <= f_max + slack) & (fi[k, nl] >= f_min - slack)
        l[idx], h[idx] = nl, nh
        active[idx[fit]] = False
    out = _finish(a, alpha_p, t, c, cap, f_min, f_max, fallback, single)
    if return_info:
        info = {"scaled_solutions": solutions, "fallback": fallback}
        if single:
            info = {k: v[0] for k, v in info.items()}
        return out + (info,)
    return out


def distribute(A, a, f_min, f_max, taus, method: str = "exact", iterations: int = 1):
    """``exact`` or ``paper`` by name, as ``sinew.Distributor(method=…, iterations=…)``."""
    if method == "exact":
        return exact(A, a, f_min, f_max, taus)
    if method == "paper":
        return paper(A, a, f_min, f_max, taus, iterations)
    raise ValueError(f"unknown method {method!r}")


# ----------------------------------------------------------------------------------------
# The same problem as a linear program (scipy), for cross-checks
# ----------------------------------------------------------------------------------------


def lp_exact(A, a, f_min, f_max, tau) -> Tuple[float, float]:
    """(α, t) of the lexicographic LP with ``scipy.optimize.linprog`` (HiGHS), one torque
    vector: first maximise α ∈ [0, 1] subject to f_min ≤ α (A τ)_i + a_i t ≤ f_max, then, with
    α fixed at that maximum, minimise t. Written in the normalised rows
    lo_i ≤ α c_i + t ≤ hi_i (each row divided by a_i > 0; the same feasible set)."""
    from scipy.optimize import linprog

    A = np.asarray(A, dtype=float)
    a = np.asarray(a, dtype=float)
    tau = np.asarray(tau, dtype=float)
    c = (A @ tau) / a
    lo, hi = f_min / a, f_max / a
    m = len(a)
    # x = (α, t); rows: α c_i + t ≤ hi_i and −α c_i − t ≤ −lo_i.
    a_ub = np.vstack([np.column_stack([c, np.ones(m)]), np.column_stack([-c, -np.ones(m)])])
    b_ub = np.concatenate([hi, -lo])
    opts = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}
    r1 = linprog(
        [-1.0, 0.0], A_ub=a_ub, b_ub=b_ub, bounds=[(0.0, 1.0), (None, None)], method="highs",
        options=opts,
    )
    if r1.status != 0:
        raise RuntimeError(f"stage 1 LP failed: {r1.message}")
    alpha = float(r1.x[0])
    # Stage 2: α fixed (exactly feasible α from the LP may be a hair above the true optimum, so
    # if fixing it is infeasible, back off by rounding).
    for shrink in (0.0, 1e-12, 1e-10, 1e-8):
        al = alpha * (1.0 - shrink)
        r2 = linprog(
            [0.0, 1.0], A_ub=a_ub, b_ub=b_ub, bounds=[(al, al), (None, None)], method="highs",
            options=opts,
        )
        if r2.status == 0:
            return alpha, float(r2.x[1])
    raise RuntimeError(f"stage 2 LP failed: {r2.message}")


# ----------------------------------------------------------------------------------------
# The Sec. II-D grid
# ----------------------------------------------------------------------------------------


def study_grid(points: int = 151, lo: float = -50.0, hi: float = 100.0, joints: int = 3):
    """The Sec. II-D torque grid in N·m: ``points`` values lo..hi in·lbf on every joint
    (lo + (hi − lo) i / (K − 1), as ``sinew sweep``), all K^n combinations, shape (K^n, n)."""
    k = np.arange(points, dtype=float)
    values = (lo + (hi - lo) * k / (points - 1)) * NEWTON_METRES_PER_INCH_LBF
    grids = np.meshgrid(*([values] * joints), indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)


def out_of_bounds(f, f_min, f_max, tol) -> np.ndarray:
    """Rows with a tension beyond [f_min − tol, f_max + tol] (NaN counts as out)."""
    inside = (f >= f_min - tol) & (f <= f_max + tol)
    return ~np.all(inside, axis=1)


def _self_check(seed: int = 0, points: int = 2000, lp: int = 50) -> None:
    """Checks the reference against itself: eq. 12's model inverts P; exact solutions are in
    bounds, reproduce α τ and put the lowest tension at f_min; paper solutions produce α τ and
    equal the exact ones where they should (α = 1, or balanced / f_min = 0); and, if scipy is
    installed, exact (α, t) equal the two-stage LP."""
    rng = np.random.default_rng(seed)
    r2 = r2_index_model()
    m = r2.n + 1
    assert np.allclose(np.linalg.inv(r2.P), np.column_stack([r2.A, r2.a]), rtol=0, atol=1e-12 * 300)
    assert abs(r2.ratio - 1.875) < 1e-12, r2.ratio
    f_min, f_max = 2 * NEWTONS_PER_LBF, 40 * NEWTONS_PER_LBF
    taus = rng.uniform(-1, 1, (points, r2.n)) * np.exp(rng.uniform(-4, 3, (points, 1)))
    for name, (f, al, t) in {
        "exact": exact(r2.A, r2.a, f_min, f_max, taus),
        "paper1": paper(r2.A, r2.a, f_min, f_max, taus, 1),
        "paper0": paper(r2.A, r2.a, f_min, f_max, taus, 0),
    }.items():
        assert np.allclose(f @ r2.R.T, al[:, None] * taus, rtol=0, atol=1e-9 * f_max * 0.01), name
        assert np.allclose(f @ r2.W, t, rtol=0, atol=1e-9 * f_max), name
        assert np.all((al > 0) & (al <= 1)), name
        if name == "exact":
            assert np.all((f >= f_min) & (f <= f_max))
            assert np.allclose(f.min(axis=1), f_min, rtol=0, atol=1e-9 * f_max)
            fe, ae, te = f, al, t
        else:
            unscaled = ae == 1.0
            assert np.allclose(f[unscaled], fe[unscaled], rtol=0, atol=1e-9 * f_max), name
    print(f"exact: {np.mean(ae < 1):.1%} of {points} random points scaled")
    # Balanced (R2 with an antagonistic copy) and f_min = 0: paper == exact.
    bal = tendon_model([[0.008, -0.008, 0.008, -0.008], [0.006, 0.006, -0.006, -0.006],
                        [0.005, -0.005, -0.005, 0.005]])
    assert bal.ratio - 1 < 1e-9
    for model, lo_ in ((bal, 2.0), (r2, 0.0)):
        fe, ae, te = exact(model.A, model.a, lo_, 60.0, taus)
        fp, ap, tp, info = paper(model.A, model.a, lo_, 60.0, taus, 0, return_info=True)
        assert not info["fallback"].any()
        assert np.allclose(fp, fe, rtol=0, atol=1e-9 * 60), np.abs(fp - fe).max()
        assert np.allclose(ap, ae, rtol=0, atol=1e-12)
    # LP.
    try:
        import scipy  # noqa: F401
    except ImportError:
        print("scipy not installed: LP check skipped")
        return
    f, al, t = exact(r2.A, r2.a, f_min, f_max, taus[:lp])
    worst = 0.0
    for i in range(lp):
        la, lt = lp_exact(r2.A, r2.a, f_min, f_max, taus[i])
        worst = max(worst, abs(la - al[i]), abs(lt - t[i]) / (f_max / r2.a.min()))
    assert worst < 1e-7, worst
    print(f"LP check: worst difference {worst:.2e} over {lp} points")


if __name__ == "__main__":
    _self_check()
    print("reference self-check passed")
