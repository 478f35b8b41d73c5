"""Plane-stress JC-p return mapping at integration points (paper Eqs. 31-33; solver B).

Yield function (Eq. 31) ``phi = 1/2 s:s - R^2 / 3``, i.e. von Mises with the radius
``R(ebar, I1)`` of :class:`vppdic.models.jcp_law.UniaxialLaw`: the branch of Eq. 32 (or the
optional transition band) is evaluated at the first invariant of the **converged** stress,
the same rule as the fibre beam (see :mod:`vppdic.models.jcp_law`). Voigt order
``[sxx, syy, sxy]`` with engineering shear strain; I1 = sxx + syy + ``i1_offset`` (the
out-of-plane load-induced stress is 0; the offset is -3p with the prestress option).

Algorithm: the plane-stress projected return of Simo & Taylor (Simo & Hughes, Computational
Inelasticity, Sec. 3.4): ``sigma(dg) = [C^-1 + dg P]^-1 C^-1 sigma_trial`` is diagonal in the
common eigenbasis of C and P, so ``q(dg)`` (von Mises stress) and ``I1(dg)`` are explicit and
I1 moves monotonically from its trial value towards the offset. On one branch the scalar
equation is written in the inverse-hardening form

    G(dg) = ebar_n + (2/3) dg q(dg) - ((q(dg) - A) / B)**(1/n) = 0

which stays smooth at ebar = 0 although ``d sigma_y / d ebar`` is infinite there (n < 1); it is
solved by Newton safeguarded by bisection. With the sharp switch the return path may cross
I1 = 0 at a known ``dg0``: the root lies before it (first branch), at it (the point is held on
the branch boundary, q between the two radii) or after it (second branch). With the band the
residual ``q - R(ebar, I1)`` is solved by Illinois regula falsi on its bracket. Both scalar
solves run compiled, point by point (:mod:`vppdic.models.fe_return`).

Consistent tangent, with ``Xi = [C^-1 + dg P]^-1``, ``v = Xi P sigma``,
``n = (1 - 2/3 H dg) (3/2) P sigma / q - R_I m`` (``m = [1, 1, 0]``, ``R_I = dR/dI1``):
``Xi - v (Xi n)^T / (n.v + 2/3 H q)``; on the boundary (I1 held at 0)
``Xi - v (Xi m)^T / (m.v)``. Without band and boundary it is the symmetric
``Xi - v v^T / (sigma^T P Xi P sigma + beta)`` of the one-branch return.
"""
from __future__ import annotations

import numpy as np

from vppdic.models import fe_return
from vppdic.models.jcp_law import band_stability_limit_kPa

_P = np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, 0.0], [0.0, 0.0, 6.0]]) / 3.0
_R2 = np.sqrt(2.0)
_E = np.array([[1.0, 1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, _R2]]) / _R2  # eigenvectors of C, P
_EIG = np.einsum("ki,kj->kij", _E, _E)
_M = np.array([1.0, 1.0, 0.0])
#: Tangent of points held on I1 = 0: "cylinder" (that of the branch cylinder through the point,
#: stiffer than the consistent one: a quasi-Newton step that does not overshoot out of the
#: held set) or "consistent" (exact, zero stiffness normal to I1 = 0).
HELD_TANGENT = "consistent"


def elastic_matrix(E: float, nu: float) -> np.ndarray:
    """Plane-stress elasticity [MPa] in Voigt form (engineering shear)."""
    return E / (1 - nu**2) * np.array([[1.0, nu, 0.0], [nu, 1.0, 0.0], [0.0, 0.0, 0.5 * (1 - nu)]])


def von_mises(stress: np.ndarray) -> np.ndarray:
    """Plane-stress von Mises stress sqrt(3/2 s:s) [MPa] of ``(..., 3)`` Voigt stresses."""
    sx, sy, txy = stress[..., 0], stress[..., 1], stress[..., 2]
    return np.sqrt(np.maximum(sx * sx - sx * sy + sy * sy + 3.0 * txy * txy, 0.0))


def return_map(strain, eps_p, ebar, law, nu: float, *, weight=None, tol: float = 1e-13,
               max_iter: int = 80):
    """Stress, plastic state and consistent tangent for ``(m, 3)`` total strains.

    ``law`` is a :class:`vppdic.models.jcp_law.UniaxialLaw` (both branches, E, offset, band).
    ``weight`` (m,), optional: the tension weight of each point **frozen** (the global Newton
    iteration of the FE driver, which then checks it against the converged stress and
    re-solves): the radius is ``w R+ + (1 - w) R-`` whatever I1; with the sharp switch a
    point frozen on the tension branch whose return path crosses I1 = 0 is still held on the
    boundary or passed to the compression branch as without ``weight``.
    Returns ``stress (m,3), eps_p (m,3), ebar (m,), tangent (m,3,3), plastic (m,) bool,
    held (m,) bool`` (``held``: stress held on the branch boundary I1 = 0).
    """
    E = law.E_MPa
    At, Bt, nt, Ac, Bc, nc, off, pc, pt = law.constants
    C = elastic_matrix(E, nu)
    trial = (strain - eps_p) @ C.T
    q_tr = von_mises(trial)
    i1_tr = trial[:, 0] + trial[:, 1] + off
    sharp = pc + pt == 0.0
    if weight is None:
        R_n = law.radius(ebar, i1_tr)
    else:
        weight = np.asarray(weight, float)
        R_n = weight * (At + Bt * ebar**nt) + (1.0 - weight) * (Ac + Bc * ebar**nc)
    plastic = q_tr > R_n * (1.0 + 1e-14)
    stress = trial.copy()
    ep = eps_p.copy()
    eb = ebar.copy()
    held = np.zeros(strain.shape[0], bool)
    tangent = np.broadcast_to(C, (strain.shape[0], 3, 3)).copy()
    if not np.any(plastic):
        return stress, ep, eb, tangent, plastic, held
    i = np.flatnonzero(plastic)
    t = trial[i]
    a1 = (t[:, 0] + t[:, 1]) / _R2
    a2 = (t[:, 1] - t[:, 0]) / _R2
    a3 = t[:, 2]
    w1 = a1 * a1 / 3.0
    w2 = a2 * a2 + 2.0 * a3 * a3
    c1 = E / (3.0 * (1.0 - nu))
    c2 = E / (1.0 + nu)  # = 2 G
    ebn = ebar[i]

    r_min = np.minimum(At + Bt * ebn**nt, Ac + Bc * ebn**nc)
    hi = (q_tr[i] / r_min - 1.0) / min(c1, c2)  # q(hi) <= R_min(ebar_n) <= R: bracket end
    dg = np.zeros(i.size)
    hold = np.zeros(i.size, bool)
    if not sharp:  # the band: by the frozen weight, or by the weight of I1(dg)
        frozen = weight is not None
        wi = weight[i] if frozen else np.zeros(i.size)
        dg = fe_return.band_roots(w1, w2, c1, c2, ebn, a1, float(off), hi, wi, frozen,
                                  law.constants, tol, 4 * max_iter)
    else:
        i1 = i1_tr[i]
        tens = i1 > 0.0 if weight is None else weight[i] > 0.5
        # a point frozen on the tension branch at I1 = 0 (held there in the last step) is on
        # the boundary already: dg0 = 0 (rounding of I1 at the 1e-12 level is the boundary)
        tiny = 1e-12 * (abs(off) + q_tr[i])
        if weight is None:
            cross = (tens & (off < 0.0)) | ((i1 < 0.0) & (off > 0.0))
        else:
            cross = (tens & (i1 >= -tiny) & (off < 0.0)) | (~tens & (i1 <= tiny) & (off > 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            dg0 = np.where(cross, np.maximum((_R2 * a1 / -off - 1.0) / c1, 0.0), np.inf)
        first = (np.where(tens, At, Ac), np.where(tens, Bt, Bc), np.where(tens, nt, nc))
        second = (np.where(tens, Ac, At), np.where(tens, Bc, Bt), np.where(tens, nc, nt))
        end1 = np.minimum(hi, dg0)
        G1_end = fe_return.branch_G(end1, w1, w2, c1, c2, ebn, *first)
        in_first = (dg0 >= hi) | (G1_end >= 0.0)
        k1 = np.flatnonzero(in_first)
        dg[k1] = fe_return.branch_roots(k1, w1, w2, c1, c2, ebn, *first, np.zeros(k1.size),
                                        end1[k1], tol, max_iter)
        rest = np.flatnonzero(~in_first)
        if rest.size:
            d0 = dg0[rest]
            q0 = fe_return.q_values(d0, w1[rest], w2[rest], c1, c2)
            e0 = ebn[rest] + (2.0 / 3.0) * d0 * q0
            r_big = np.maximum(first[0][rest] + first[1][rest] * e0 ** first[2][rest],
                               second[0][rest] + second[1][rest] * e0 ** second[2][rest])
            on_boundary = q0 <= r_big
            hold[rest[on_boundary]] = True
            dg[rest[on_boundary]] = d0[on_boundary]
            k2 = rest[~on_boundary]
            dg[k2] = fe_return.branch_roots(k2, w1, w2, c1, c2, ebn, *second, dg0[k2], hi[k2],
                                            tol, max_iter)
    f1, f2 = 1.0 / (1.0 + c1 * dg), 1.0 / (1.0 + c2 * dg)
    b1, b2, b3 = a1 * f1, a2 * f2, a3 * f2
    b1 = np.where(hold, -off / _R2, b1)  # exactly on I1 = 0
    sig = np.stack([(b1 - b2) / _R2, (b1 + b2) / _R2, b3], axis=1)
    q = von_mises(sig)
    stress[i] = sig
    Psig = sig @ _P.T
    ep[i] = eps_p[i] + dg[:, None] * Psig
    eb[i] = ebn + (2.0 / 3.0) * dg * q
    held[i] = hold
    # consistent tangent; Xi = sum_k e_k e_k^T / (cinv_k + dg p_k) in the common eigenbasis
    cinv = np.array([(1 - nu) / E, (1 + nu) / E, 2 * (1 + nu) / E])
    pk = np.array([1.0 / 3.0, 1.0, 2.0])
    lam = 1.0 / (cinv[None] + dg[:, None] * pk[None])  # (m, 3)
    Xi = np.einsum("mk,kij->mij", lam, _EIG)
    v = np.einsum("mij,mj->mi", Xi, Psig)
    H, R_I = _slopes(law, eb[i], sig[:, 0] + sig[:, 1] + off,
                     None if weight is None else np.where(hold, 1.0, weight[i]))
    theta = 1.0 - (2.0 / 3.0) * H * dg
    nvec = (theta * 1.5 / q)[:, None] * Psig - R_I[:, None] * _M[None]
    if HELD_TANGENT == "consistent":
        nvec[hold] = _M
    Xn = np.einsum("mij,mj->mi", Xi, nvec)
    denom = np.einsum("mi,mi->m", nvec, v) + np.where(
        hold & (HELD_TANGENT == "consistent"), 0.0, (2.0 / 3.0) * H * q)
    # denom <= 0 only inside a transition band on the compression side, where the radius grows
    # faster than the stress: a further load step re-enters the elastic domain (tangent Xi)
    ok = denom > 1e-12 * np.linalg.norm(nvec, axis=1) * np.linalg.norm(v, axis=1)
    tangent[i] = Xi - np.where(ok, 1.0, 0.0)[:, None, None] * (
        v[:, :, None] * Xn[:, None, :] / np.where(ok, denom, 1.0)[:, None, None])
    return stress, ep, eb, tangent, plastic, held


def viscous_return_map(strain, eps_p, ebar, law, nu: float, relaxation, *, weight=None):
    """Duvaut-Lions viscoplastic update: relax towards the inviscid return (backward Euler).

    The rate equations (Duvaut & Lions; Simo & Hughes, Computational Inelasticity, Sec. 2.7)
    ``d sigma/dt = C : d eps/dt - (sigma - sigma_inv) / eta`` and
    ``d q/dt = -(q - q_inv) / eta`` for every internal variable q (``eps_p``, ``ebar``), with
    ``sigma_inv, q_inv`` the inviscid (rate-independent) return of the current trial state,
    integrated by backward Euler over a step of length dt give, with ``r = dt / eta``
    (``relaxation``) and ``sigma_trial = sigma_n + C : d eps = C : (eps_{n+1} - eps_p_n)``::

        sigma_{n+1} = (sigma_trial + r sigma_inv) / (1 + r)
        q_{n+1}     = (q_n + r q_inv) / (1 + r)
        C_vp        = (C + r C_ep) / (1 + r)

    (``eps_{n+1} - C^-1 sigma_{n+1}`` equals the relaxed ``eps_p``, so the update is
    consistent). ``r = inf`` is the inviscid :func:`return_map`, ``r = 0`` is elastic. ``r`` is a
    scalar or ``(m,)``. Returns ``stress, eps_p, ebar, tangent, plastic, held`` as
    :func:`return_map` plus ``(stress_inv, tangent_inv)``, the inviscid stress (whose first
    invariant selects the branch) and its consistent tangent.
    """
    s_inv, ep_inv, eb_inv, D_inv, plastic, held = return_map(strain, eps_p, ebar, law, nu,
                                                             weight=weight)
    r = np.asarray(relaxation, float)
    if np.any(~(r >= 0)):
        raise ValueError(f"relaxation dt/eta must be >= 0 (inf: inviscid), got {relaxation!r}")
    if np.all(np.isinf(r)):
        return s_inv, ep_inv, eb_inv, D_inv, plastic, held, (s_inv, D_inv)
    r = np.broadcast_to(r, ebar.shape)
    a = np.where(np.isinf(r), 1.0, r / (1.0 + np.where(np.isinf(r), 0.0, r)))  # r / (1 + r)
    b = 1.0 - a  # 1 / (1 + r)
    C = elastic_matrix(law.E_MPa, nu)
    trial = (strain - eps_p) @ C.T
    stress = b[:, None] * trial + a[:, None] * s_inv
    ep = b[:, None] * eps_p + a[:, None] * ep_inv
    eb = b * ebar + a * eb_inv
    D = b[:, None, None] * C[None] + a[:, None, None] * D_inv
    return stress, ep, eb, D, plastic, held, (s_inv, D_inv)


def indefinite(tangent: np.ndarray, E: float) -> np.ndarray:
    """Points whose material tangent admits negative second-order work (``(m,)`` bool).

    True where the symmetric part of the ``(m, 3, 3)`` tangent has an eigenvalue below
    ``-1e-9 E``: a strain increment exists for which ``d sigma : d eps < 0`` (Hill's
    stability condition fails). Measured for JC-p in plane stress: points held on I1 = 0
    (prestress) and points inside a narrow transition band (see ``docs/jcp.md``).
    """
    t = np.asarray(tangent, float)
    sym = 0.5 * (t + np.swapaxes(t, -1, -2))
    return np.linalg.eigvalsh(sym)[..., 0] < -1e-9 * E


def instability_report(law, stress, ebar, held, tangent) -> str:
    """Which converged points have an indefinite tangent (:func:`indefinite`), and why.

    Plane stress, J2 flow: a point held on I1 = 0 absorbs an in-plane volumetric stretch by a
    deviatoric flow that relaxes its deviatoric stress, and a point inside a transition band
    narrower than its stability limit (:func:`jcp_law.band_stability_limit_kPa`,
    2 (R- - R+)/3) can lose radius faster than its stress falls; both give a
    tangent with a negative eigenvalue, the structure's tangent becomes indefinite and the
    equilibrium path can end under displacement control (``docs/jcp.md``).
    """
    bad = indefinite(tangent, law.E_MPa)
    if not bad.any():
        return "The last converged state has no point with an indefinite material tangent."
    At, Bt, nt, Ac, Bc, nc, off, pc, pt = law.constants
    w = law.tension_weight(stress[:, 0] + stress[:, 1] + off)
    in_band = bad & (w > 0.0) & (w < 1.0) & (pc + pt > 0.0)
    msg = (f"At the last converged state the plane-stress material tangent is indefinite at "
           f"{int(bad.sum())} integration points ({int(np.count_nonzero(bad & held))} held on "
           f"I1 = 0, {int(in_band.sum())} inside the transition band): the equilibrium path is "
           "unstable there (docs/jcp.md).")
    if in_band.any():
        limit = band_stability_limit_kPa(law, float(np.max(ebar[in_band])))
        msg += (f" The band PC + PT = {1e3 * (pc + pt):.3g} kPa is narrower than its stability "
                f"limit 2 (R- - R+)/3 = {limit:.3g} kPa at the plastic strain of those points.")
    return msg


def _slopes(law, ebar, i1, weight=None):
    """dR/d ebar and dR/d I1 at the converged state (band-weighted; frozen: R_I = 0)."""
    At, Bt, nt, Ac, Bc, nc, _off, pc, pt = law.constants
    w = law.tension_weight(i1) if weight is None else weight
    Ht = Bt * nt * ebar ** (nt - 1.0)
    Hc = Bc * nc * ebar ** (nc - 1.0)
    H = w * Ht + (1.0 - w) * Hc
    if pc + pt > 0.0 and weight is None:
        inside = (w > 0.0) & (w < 1.0)
        R_I = np.where(inside, ((At + Bt * ebar**nt) - (Ac + Bc * ebar**nc)) / (3.0 * (pc + pt)),
                       0.0)
    else:
        R_I = np.zeros_like(ebar)
    return H, R_I
