"""Plane-stress JC-p return mapping at integration points (paper Eqs. 31-33; solver B).

Yield function (Eq. 31) ``phi = 1/2 s:s - sigma_y(ebar)^2 / 3``, i.e. von Mises with the radius
``sigma_y = A + B ebar**n`` of the branch selected by the sign of the first invariant
(Eq. 32; the driver freezes the branch per point from the last converged stress). Voigt order
``[sxx, syy, sxy]`` with engineering shear strain.

Algorithm: the plane-stress projected return of Simo & Taylor (Simo & Hughes, Computational
Inelasticity, Sec. 3.4): ``sigma(dg) = [C^-1 + dg P]^-1 C^-1 sigma_trial`` is diagonal in the
common eigenbasis of C and P, so ``q(dg)`` (von Mises stress) is explicit; the one scalar
equation is written in the inverse-hardening form

    G(dg) = ebar_n + (2/3) dg q(dg) - ((q(dg) - A) / B)**(1/n) = 0

which stays smooth at ebar = 0 although ``d sigma_y / d ebar`` is infinite there (n < 1). G is
increasing; it is solved by Newton safeguarded by bisection on the bracket
``[0, (q_tr / sigma_y(ebar_n) - 1) / c_min]``. The consistent tangent is
``Xi - v v^T / (sigma^T P Xi P sigma + beta)``, ``v = Xi P sigma``,
``beta = (2/3) H (sigma^T P sigma) / (1 - (2/3) H dg)``, ``Xi = [C^-1 + dg P]^-1``.
"""
from __future__ import annotations

import numpy as np

_P = np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, 0.0], [0.0, 0.0, 6.0]]) / 3.0
_R2 = np.sqrt(2.0)
_E = np.array([[1.0, 1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, _R2]]) / _R2  # eigenvectors of C, P
_EIG = np.einsum("ki,kj->kij", _E, _E)


def elastic_matrix(E: float, nu: float) -> np.ndarray:
    """Plane-stress elasticity [MPa] in Voigt form (engineering shear)."""
    return E / (1 - nu**2) * np.array([[1.0, nu, 0.0], [nu, 1.0, 0.0], [0.0, 0.0, 0.5 * (1 - nu)]])


def von_mises(stress: np.ndarray) -> np.ndarray:
    """Plane-stress von Mises stress sqrt(3/2 s:s) [MPa] of ``(..., 3)`` Voigt stresses."""
    sx, sy, txy = stress[..., 0], stress[..., 1], stress[..., 2]
    return np.sqrt(np.maximum(sx * sx - sx * sy + sy * sy + 3.0 * txy * txy, 0.0))


def return_map(strain, eps_p, ebar, A, B, n, E: float, nu: float, *,
               tol: float = 1e-13, max_iter: int = 80):
    """Stress, plastic state and consistent tangent for ``(m, 3)`` total strains.

    ``A, B, n`` (m,) are the radius constants of each point's (frozen) branch. Returns
    ``stress (m,3), eps_p (m,3), ebar (m,), tangent (m,3,3), plastic (m,) bool``.
    """
    C = elastic_matrix(E, nu)
    trial = (strain - eps_p) @ C.T
    q_tr = von_mises(trial)
    sy_n = A + B * ebar**n
    plastic = q_tr > sy_n * (1.0 + 1e-14)
    stress = trial.copy()
    ep = eps_p.copy()
    eb = ebar.copy()
    tangent = np.broadcast_to(C, (strain.shape[0], 3, 3)).copy()
    if not np.any(plastic):
        return stress, ep, eb, tangent, plastic
    i = np.flatnonzero(plastic)
    t = trial[i]
    a1 = (t[:, 0] + t[:, 1]) / _R2
    a2 = (t[:, 1] - t[:, 0]) / _R2
    a3 = t[:, 2]
    w1 = a1 * a1 / 3.0
    w2 = a2 * a2 + 2.0 * a3 * a3
    c1 = E / (3.0 * (1.0 - nu))
    c2 = E / (1.0 + nu)  # = 2 G
    Ai, Bi, ni, ebn = A[i], B[i], n[i], ebar[i]
    inv_n = 1.0 / ni

    def G_and_dG(dg, k):
        f1, f2 = 1.0 / (1.0 + c1 * dg), 1.0 / (1.0 + c2 * dg)
        fbar = 0.5 * (w1[k] * f1 * f1 + w2[k] * f2 * f2)
        q = np.sqrt(3.0 * fbar)
        dfbar = -(w1[k] * c1 * f1**3 + w2[k] * c2 * f2**3)
        dq = 1.5 * dfbar / q
        r = np.maximum(q - Ai[k], 0.0) / Bi[k]
        G = ebn[k] + (2.0 / 3.0) * dg * q - r ** inv_n[k]
        dG = (2.0 / 3.0) * (q + dg * dq) - inv_n[k] * r ** (inv_n[k] - 1.0) * dq / Bi[k]
        return G, dG

    lo = np.zeros(i.size)
    hi = (q_tr[i] / sy_n[i] - 1.0) / min(c1, c2)
    dg = np.zeros(i.size)
    active = np.arange(i.size)
    for _ in range(max_iter):
        G, dG = G_and_dG(dg[active], active)
        neg = G < 0
        lo[active] = np.where(neg, dg[active], lo[active])
        hi[active] = np.where(neg, hi[active], dg[active])
        new = dg[active] - G / dG
        bad = ~((new >= lo[active]) & (new <= hi[active]))
        new = np.where(bad, 0.5 * (lo[active] + hi[active]), new)
        conv = (G == 0.0) | (np.abs(new - dg[active]) <= tol * (new + 1e-300)) | (
            hi[active] - lo[active] <= tol * hi[active])
        new = np.where(G == 0.0, dg[active], new)
        dg[active] = new
        active = active[~conv]
        if active.size == 0:
            break
    f1, f2 = 1.0 / (1.0 + c1 * dg), 1.0 / (1.0 + c2 * dg)
    b1, b2, b3 = a1 * f1, a2 * f2, a3 * f2
    sig = np.stack([(b1 - b2) / _R2, (b1 + b2) / _R2, b3], axis=1)
    q = von_mises(sig)
    stress[i] = sig
    Psig = sig @ _P.T
    ep[i] = eps_p[i] + dg[:, None] * Psig
    eb[i] = ebn + (2.0 / 3.0) * dg * q
    # consistent tangent
    # Xi = [C^-1 + dg P]^-1 = sum_k e_k e_k^T / (cinv_k + dg p_k) in the common eigenbasis
    cinv = np.array([(1 - nu) / E, (1 + nu) / E, 2 * (1 + nu) / E])
    pk = np.array([1.0 / 3.0, 1.0, 2.0])
    lam = 1.0 / (cinv[None] + dg[:, None] * pk[None])  # (m, 3)
    Xi = np.einsum("mk,kij->mij", lam, _EIG)
    v = np.einsum("mij,mj->mi", Xi, Psig)
    H = Bi * ni * eb[i] ** (ni - 1.0)
    sPs = np.einsum("mi,mi->m", sig, Psig)
    theta = 1.0 - (2.0 / 3.0) * H * dg
    beta = (2.0 / 3.0) * H * sPs / theta
    denom = np.einsum("mi,mi->m", Psig, v) + beta
    tangent[i] = Xi - v[:, :, None] * v[:, None, :] / denom[:, None, None]
    return stress, ep, eb, tangent, plastic
