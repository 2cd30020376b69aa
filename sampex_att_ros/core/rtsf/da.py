r"""TAM-only deterministic attitude-and-rate algorithm (seed 002 section 7, eqs 23-26).

Derivation (notation of section 7; every vector resolved in body axes unless it
carries the subscript R).  Let ``r(t)`` be the reference (GEI) field and
``b(t) = A(t) r(t)`` the measured body field, ``dA/dt = -[w x] A``.

1. Eq 23.  ``db/dt = -w x b + A dr/dt``, so ``c := A dr/dt = db/dt + w x b``:
   the reference-frame derivative, resolved in body, is the body derivative
   plus ``w x B``.  Only ``w_perp``, the part of ``w`` normal to ``b``, enters
   ``w x b``.

2. The circle.  ``A`` is orthogonal, so ``|c| = |dr/dt|``.  Write
   ``u = w_perp x b`` (normal to ``b``) and split ``db/dt`` along ``e1 = b/|b|``
   and normal to it: ``|db/dt . e1|^2 + |(db/dt)_perp + u|^2 = |dr/dt|^2``.  With
   two unit axes ``e2, e3`` normal to ``b``, ``u`` lies on the circle of centre
   ``-(db/dt)_perp`` and radius ``rho = sqrt(|dr/dt|^2 - (db/dt . e1)^2)``:
   ``u(Phi) = -(db/dt)_perp + rho (cos Phi e2 + sin Phi e3)``, and
   ``w_perp(Phi) = b x u / |b|^2``.  So ``w = w1 e1 + w_perp(Phi)``: two unknowns,
   ``w1`` (the projection of w on B) and ``Phi``.

3. The attitude for a given Phi.  ``A`` maps ``r -> b`` and ``dr/dt -> c(Phi) =
   db/dt + u(Phi)``; with ``|c| = |dr/dt|`` and ``c . b = dr/dt . r`` (both hold by
   construction) ``A(Phi)`` is the TRIAD of these two pairs
   (:func:`sampex_att_ros.core.kit.triad.triad_matrix`).

4. Eq 24.  Differentiating ``c = A dr/dt`` once more,
   ``A d2r/dt2 = d2b/dt2 + dw/dt x b + 2 w x db/dt + w x (w x b)``, and Euler's
   equation (eq 4, L = I w + h) gives ``dw/dt = I^-1 (N - w x (I w + h) - dh/dt)``
   with ``N = mu x b`` (the torquer; the gravity gradient, ~1e-6 N m, is
   neglected here).  The residual
   ``E(Phi, w1) = A(Phi) d2r/dt2 - d2b/dt2 - dw/dt x b - 2 w x db/dt - w x (w x b)``
   is a quadratic polynomial in ``w1`` (the ``w1^2`` terms of ``w x (w x b)``
   cancel; ``w x I w`` keeps one): ``Lambda_0(Phi) + w1 Lambda_1(Phi) + w1^2
   Lambda_2(Phi) = 0``, eq 24.  Its component along ``b`` vanishes identically
   (it is the derivative of the constraint of step 2), so projecting it on
   ``e2, e3`` gives the two transcendental equations of the section.

5. Solving.  For ``L ~ h`` (eq 25) ``Lambda_2 ~ 0`` and eq 26 is linear in
   ``w1``; eliminating ``w1`` leaves one equation in ``Phi``.  Here the full eq 24
   is solved: the two projected quadratics ``p2(w1)``, ``p3(w1)`` have a common
   root exactly when their resultant ``Res(Phi) = (a2 b0 - a0 b2)^2 - (a2 b1 -
   a1 b2)(a1 b0 - a0 b1)`` vanishes (``a_k``, ``b_k``: the coefficients; in the
   eq 26 limit it reduces to the linear elimination).  ``Res`` is scanned on a
   grid of Phi, every sign change is refined (Brent), ``w1`` follows from
   ``a2 p3 - b2 p2 = 0`` (or the linear equations), and roots with an implausible
   rate or a large residual are discarded.  Usually two solutions remain, up to
   four when B is nearly antiparallel to the roll axis (section 7).

6. The choice (section 7).  Without external torques L is constant in the
   reference frame.  Solutions of successive batches are chained so that
   ``L_R = A^T (I w + h)`` changes least (its change by the torquer impulse
   ``A^T (mu x b) dt`` removed): :func:`chain_solutions`.  The other solutions
   are spurious: reported (counted), never used.

The derivatives at a batch centre come from least-squares polynomials fitted
to each component over a batch of TAM samples (100 s in the paper).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from sampex_att_ros.core.arrays import FloatArray
from sampex_att_ros.core.astro.frames import q_from_attitude_matrix
from sampex_att_ros.core.kit.triad import triad_matrix

__all__ = ["DaSolution", "chain_solutions", "da_solutions", "fit_derivatives"]


@dataclass(frozen=True)
class DaSolution:
    """One DA solution at time ``t_s``: ``q_gei_body`` (4,), ``omega_body_rps`` (3,),
    ``l_gei_Nms`` (3,) the angular momentum in GEI, ``phi_rad`` and ``residual`` (the
    norm of the projected eq 24 residual relative to ``|d2b/dt2|``)."""

    t_s: float
    q_gei_body: FloatArray
    omega_body_rps: FloatArray
    l_gei_Nms: FloatArray
    torque_gei_Nm: FloatArray
    phi_rad: float
    residual: float


def fit_derivatives(t_s: FloatArray, v: FloatArray, t_c: float, degree: int) -> FloatArray:
    """Value, first and second derivative (3, 3) of ``v`` (N, 3) at ``t_c`` by polynomial fit."""
    x = (t_s - t_c) / 50.0
    deg = min(degree, t_s.shape[0] - 1)
    coef = np.polynomial.polynomial.polyfit(x, v, deg)  # (deg+1, 3)
    out = np.zeros((3, 3))
    out[0] = coef[0]
    if deg >= 1:
        out[1] = coef[1] / 50.0
    if deg >= 2:
        out[2] = 2.0 * coef[2] / 2500.0
    return out


@dataclass(frozen=True)
class _Batch:
    """Derivatives at the batch centre (body field b, reference r, wheel momentum h) and constants."""

    b: FloatArray
    db: FloatArray
    d2b: FloatArray
    r: FloatArray
    dr: FloatArray
    d2r: FloatArray
    h: FloatArray
    dh: FloatArray
    mu: FloatArray
    inertia: FloatArray
    inertia_inv: FloatArray
    scale: float


def _residual_terms(
    phi: FloatArray, bt: _Batch
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Coefficients (3, M, 2) of the projected quadratics in w1, A(Phi) (M, 3, 3), w_perp (M, 3), e1."""
    b, db, d2b, r, dr, d2r = bt.b, bt.db, bt.d2b, bt.r, bt.dr, bt.d2r
    h, dh, mu, inertia, inertia_inv, scale = bt.h, bt.dh, bt.mu, bt.inertia, bt.inertia_inv, bt.scale
    bn = math.sqrt(float(b @ b))
    e1 = b / bn
    ref = np.array([1.0, 0.0, 0.0]) if abs(e1[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e2 = np.cross(e1, ref)
    e2 /= np.linalg.norm(e2)
    e3 = np.cross(e1, e2)
    db_par = float(db @ e1)
    db_perp = db - db_par * e1
    rho2 = float(dr @ dr) - db_par * db_par
    rho = math.sqrt(max(rho2, 0.0))
    u = -db_perp[None, :] + rho * (np.cos(phi)[:, None] * e2 + np.sin(phi)[:, None] * e3)
    w_perp = np.cross(b[None, :], u) / (bn * bn)
    c = db[None, :] + u
    a = triad_matrix(sun_body=np.broadcast_to(b, c.shape), b_body=c,
                     sun_ref=np.broadcast_to(r, c.shape), b_ref=np.broadcast_to(dr, c.shape))
    a_d2r = np.einsum("mij,j->mi", a, d2r)
    torque = np.cross(mu, b)

    def resid(w1: float) -> FloatArray:
        w = w_perp + w1 * e1[None, :]
        lw = w @ inertia.T + h[None, :]
        dw = (torque[None, :] - np.cross(w, lw) - dh[None, :]) @ inertia_inv.T
        e = (a_d2r - d2b[None, :] - np.cross(dw, np.broadcast_to(b, dw.shape))
             - 2.0 * np.cross(w, np.broadcast_to(db, w.shape))
             - np.cross(w, np.cross(w, np.broadcast_to(b, w.shape))))
        return np.stack([e @ e2, e @ e3], axis=1)

    e0, ep, em = resid(0.0), resid(scale), resid(-scale)
    c1 = (ep - em) / (2.0 * scale)
    c2 = (ep + em - 2.0 * e0) / (2.0 * scale * scale)
    return np.stack([e0, c1, c2], axis=0), a, w_perp, e1


def _resultant(coef: FloatArray) -> FloatArray:
    a0, a1, a2 = coef[0][:, 0], coef[1][:, 0], coef[2][:, 0]
    b0, b1, b2 = coef[0][:, 1], coef[1][:, 1], coef[2][:, 1]
    return np.asarray((a2 * b0 - a0 * b2) ** 2 - (a2 * b1 - a1 * b2) * (a1 * b0 - a0 * b1))


def _common_root(coef: FloatArray) -> float:
    """The common root w1 of the two quadratics (coefficients (3, 1, 2))."""
    a0, a1, a2 = (float(coef[k][0, 0]) for k in range(3))
    b0, b1, b2 = (float(coef[k][0, 1]) for k in range(3))
    den = a2 * b1 - b2 * a1
    num = a2 * b0 - b2 * a0
    lin_scale = math.hypot(a1, b1)
    if abs(den) > 1e-9 * (abs(a2) + abs(b2)) * (lin_scale + 1e-300) and abs(a2) + abs(b2) > 1e-12 * lin_scale:
        return -num / den
    # (near) linear case, eq 26: least squares of a0 + a1 x = 0, b0 + b1 x = 0
    return -(a0 * a1 + b0 * b1) / (a1 * a1 + b1 * b1)


def da_solutions(
    t_s: FloatArray,
    b_body_T: FloatArray,
    b_ref_gei_T: FloatArray,
    h_body_Nms: FloatArray,
    dipole_body_Am2: FloatArray,
    inertia_kgm2: FloatArray,
    *,
    degree: int = 3,
    phi_grid: int = 720,
    max_rate_rps: float = 0.05,
    max_residual: float = 0.05,
    min_field_rate_rps: float = 1e-5,
) -> list[DaSolution]:
    """Every DA solution (module doc, steps 1-5) for one batch, at its centre time.

    ``t_s`` (N,) s; ``b_body_T`` (N, 3) measured field, T, body (torque-rod field
    removed); ``b_ref_gei_T`` (N, 3) model field, T, GEI; ``h_body_Nms`` (N, 3)
    wheel momentum, body; ``dipole_body_Am2`` (3,) the torquer dipole (batch mean);
    ``inertia_kgm2`` (3, 3).  Returns the solutions whose rate is below
    ``max_rate_rps`` and whose relative residual is below ``max_residual``; none if
    the reference field turns slower than ``min_field_rate_rps`` (|dr/dt| / |r|: the
    pair (r, dr/dt) then fixes no attitude, step 3).
    """
    t_c = 0.5 * (float(t_s[0]) + float(t_s[-1]))
    fb = fit_derivatives(t_s, b_body_T, t_c, degree)
    fr = fit_derivatives(t_s, b_ref_gei_T, t_c, degree)
    fh = fit_derivatives(t_s, h_body_Nms, t_c, 1)
    b, db, d2b = fb
    r, dr, d2r = fr
    h, dh = fh[0], fh[1]
    r_norm = float(np.linalg.norm(r))
    if not (r_norm > 0.0 and float(np.linalg.norm(dr)) / r_norm >= min_field_rate_rps
            and float(np.linalg.norm(b)) > 0.0):
        return []
    bt = _Batch(b=b, db=db, d2b=d2b, r=r, dr=dr, d2r=d2r, h=h, dh=dh,
                mu=np.asarray(dipole_body_Am2, dtype=np.float64),
                inertia=np.asarray(inertia_kgm2, dtype=np.float64),
                inertia_inv=np.asarray(np.linalg.inv(inertia_kgm2), dtype=np.float64),
                scale=max(1e-3, math.sqrt(float(db @ db) / float(b @ b))))
    grid = np.linspace(-math.pi, math.pi, phi_grid + 1)
    coef, _, _, _ = _residual_terms(grid, bt)
    res = _resultant(coef)

    def f(phi: float) -> float:
        c, *_ = _residual_terms(np.array([phi]), bt)
        return float(_resultant(c)[0])

    norm_ref = max(float(np.linalg.norm(d2b)), float(np.linalg.norm(d2r)), 1e-30)
    out: list[DaSolution] = []
    for i in np.flatnonzero(np.sign(res[:-1]) * np.sign(res[1:]) < 0):
        try:
            phi = float(brentq(f, grid[i], grid[i + 1], xtol=1e-12, maxiter=100))
        except (ValueError, RuntimeError):
            continue
        c, a, w_perp, e1 = _residual_terms(np.array([phi]), bt)
        w1 = _common_root(c)
        w = w_perp[0] + w1 * e1
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(a))):
            continue
        p = c[0][0] + w1 * c[1][0] + w1 * w1 * c[2][0]
        rel = float(np.linalg.norm(p)) / norm_ref
        if float(np.linalg.norm(w)) > max_rate_rps or rel > max_residual:
            continue
        a0 = a[0]
        l_gei = a0.T @ (inertia_kgm2 @ w + h)
        n_gei = a0.T @ np.cross(dipole_body_Am2, b)
        out.append(DaSolution(t_s=t_c, q_gei_body=q_from_attitude_matrix(a0)[0], omega_body_rps=w,
                              l_gei_Nms=l_gei, torque_gei_Nm=n_gei, phi_rad=phi, residual=rel))
    return out


def chain_solutions(
    batches: Sequence[Sequence[DaSolution]], tolerance: float
) -> tuple[list[int] | None, float]:
    """Pick one solution per batch so that L in GEI stays most constant (section 7).

    Dynamic programming over the batches: the cost of a step is
    ``|L_k - L_k-1 - (N_k + N_k-1)/2 dt| / |L_k-1|``; the chain of least total cost
    is returned as indices (one per batch) with its largest step, or ``None`` if
    a batch is empty or the largest step exceeds ``tolerance``.
    """
    if not batches or any(len(b) == 0 for b in batches):
        return None, math.inf
    cost = [np.zeros(len(batches[0]))]
    worst = [np.zeros(len(batches[0]))]
    back: list[FloatArray] = []
    for k in range(1, len(batches)):
        prev, cur = batches[k - 1], batches[k]
        c = np.full(len(cur), np.inf)
        w = np.full(len(cur), np.inf)
        bk = np.zeros(len(cur))
        for j, sj in enumerate(cur):
            for i, si in enumerate(prev):
                dt = sj.t_s - si.t_s
                dl = sj.l_gei_Nms - si.l_gei_Nms - 0.5 * (sj.torque_gei_Nm + si.torque_gei_Nm) * dt
                step = float(np.linalg.norm(dl)) / max(float(np.linalg.norm(si.l_gei_Nms)), 1e-12)
                tot = cost[-1][i] + step
                if tot < c[j]:
                    c[j], w[j], bk[j] = tot, max(worst[-1][i], step), i
        cost.append(c)
        worst.append(w)
        back.append(bk)
    j = int(np.argmin(cost[-1]))
    largest = float(worst[-1][j])
    idx = [j]
    for bk in reversed(back):
        j = int(bk[j])
        idx.append(j)
    idx.reverse()
    if largest > tolerance:
        return None, largest
    return idx, largest
