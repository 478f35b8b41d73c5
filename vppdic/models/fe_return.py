"""Scalar root solves of the plane-stress JC-p return mapping, compiled (numba).

:func:`vppdic.models.fe_material.return_map` reduces the return of each plastic integration
point to one scalar equation in the plastic multiplier ``dg`` (paper Eqs. 31-33, the projected
return of Simo & Taylor). In the eigenbasis of the elastic and projection matrices the von
Mises stress along the return path is explicit,

    q(dg) = sqrt(3/2 (w1 f1^2 + w2 f2^2)),   f1 = 1 / (1 + c1 dg),   f2 = 1 / (1 + c2 dg),

with ``w1 = a1^2 / 3``, ``w2 = a2^2 + 2 a3^2`` from the trial stress and ``c1 = E / (3 (1 -
nu))``, ``c2 = E / (1 + nu)``; the first invariant is ``I1(dg) = sqrt(2) a1 f1 + offset``.
The equations are solved point by point here, each point with its own iteration, which is
what the array versions did with an active set: the same iterates, without the per-iteration
array bookkeeping that dominated the FE solver's time (many small arrays of plastic points).

* :func:`band_roots` - the transition band (``pc + pt > 0``): ``phi(dg) = q - R(ebar(dg),
  I1(dg)) = 0``, ``ebar(dg) = ebar_n + 2/3 dg q``, with the radius blended by the tension
  weight of ``I1(dg)`` or by a frozen weight, by Illinois regula falsi on ``[0, hi]``.
* :func:`branch_roots` - one branch of Eq. 32 in the inverse-hardening form ``G(dg) = ebar_n +
  2/3 dg q - ((q - A) / B)^(1/n) = 0`` on ``[lo, hi]``, by Newton safeguarded by bisection;
  :func:`branch_G` evaluates G (which branch holds the root) and :func:`q_values` q, so that
  the return map writes neither formula out again.
"""
from __future__ import annotations

import numba
import numpy as np

_R2 = np.sqrt(2.0)


@numba.njit(cache=True, error_model="numpy")
def q_path(dg, w1, w2, c1, c2):
    """(q, dq/d dg) [MPa] at multiplier ``dg`` along the return path of one point."""
    f1 = 1.0 / (1.0 + c1 * dg)
    f2 = 1.0 / (1.0 + c2 * dg)
    q = np.sqrt(3.0 * (0.5 * (w1 * f1 * f1 + w2 * f2 * f2)))
    dq = 1.5 * -(w1 * c1 * f1**3.0 + w2 * c2 * f2**3.0) / q
    return q, dq


@numba.njit(cache=True, error_model="numpy")
def _phi_band(d, w1, w2, c1, c2, ebn, a1, off, w_frozen, frozen,
              At, Bt, nt, Ac, Bc, nc, pc, pt):
    """q - R at multiplier d: the band radius at I1(d), or blended by a frozen weight."""
    q = q_path(d, w1, w2, c1, c2)[0]
    e = ebn + (2.0 / 3.0) * d * q
    if frozen:
        w = w_frozen
    else:
        i1 = _R2 * a1 / (1.0 + c1 * d) + off
        w = min(max((i1 / 3.0 + pc) / (pc + pt), 0.0), 1.0)
    return q - (w * (At + Bt * e**nt) + (1.0 - w) * (Ac + Bc * e**nc))


@numba.njit(cache=True, error_model="numpy")
def _band_root(w1, w2, c1, c2, ebn, a1, off, hi, w_frozen, frozen,
               At, Bt, nt, Ac, Bc, nc, pc, pt, tol, max_iter):
    """Illinois regula falsi on [0, hi] (phi(0) > 0 >= phi(hi)); every 8th step bisects."""
    a, b = 0.0, hi
    fa = _phi_band(a, w1, w2, c1, c2, ebn, a1, off, w_frozen, frozen,
                   At, Bt, nt, Ac, Bc, nc, pc, pt)
    fb = _phi_band(b, w1, w2, c1, c2, ebn, a1, off, w_frozen, frozen,
                   At, Bt, nt, Ac, Bc, nc, pc, pt)
    if fb >= 0.0:
        return b
    side = 0
    for it in range(max_iter):
        c = b - fb * (b - a) / (fb - fa)
        if not ((c > a) and (c < b) and (it % 8 != 7)):
            c = 0.5 * (a + b)
        fc = _phi_band(c, w1, w2, c1, c2, ebn, a1, off, w_frozen, frozen,
                       At, Bt, nt, Ac, Bc, nc, pc, pt)
        if fc > 0.0:
            a, fa = c, fc
            if side == 1:
                fb = 0.5 * fb
            side = 1
        else:
            if side == -1:
                fa = 0.5 * fa
            b, fb = c, fc
            side = -1
        if (b - a <= tol * b) or (abs(fc) <= 1e-15):
            return c
    return b


@numba.njit(cache=True, error_model="numpy")
def band_roots(w1, w2, c1, c2, ebn, a1, off, hi, w_frozen, frozen, consts, tol, max_iter):
    """dg of every point on the transition band (arrays ``(m,)``; ``consts`` is
    :attr:`UniaxialLaw.constants`). ``frozen``: use ``w_frozen`` as the tension weight
    instead of the weight of I1(dg)."""
    At, Bt, nt, Ac, Bc, nc, _off, pc, pt = consts
    out = np.empty(hi.size)
    for k in range(hi.size):
        out[k] = _band_root(w1[k], w2[k], c1, c2, ebn[k], a1[k], off, hi[k], w_frozen[k], frozen,
                            At, Bt, nt, Ac, Bc, nc, pc, pt, tol, max_iter)
    return out


@numba.njit(cache=True, error_model="numpy")
def _branch_G(d, w1, w2, c1, c2, ebn, A, B, inv_n):
    """(G, dG/d dg) of Eq. 32's inverse form at multiplier ``d``, ``inv_n = 1 / n``."""
    q, dq = q_path(d, w1, w2, c1, c2)
    r = max(q - A, 0.0) / B
    G = ebn + (2.0 / 3.0) * d * q - r**inv_n
    dG = (2.0 / 3.0) * (q + d * dq) - inv_n * r ** (inv_n - 1.0) * dq / B
    return G, dG


@numba.njit(cache=True, error_model="numpy")
def _branch_root(w1, w2, c1, c2, ebn, A, B, n, lo, hi, tol, max_iter):
    """Root of G on [lo, hi] (G(lo) < 0 <= G(hi)): Newton, bisection when it leaves the
    bracket; the bracket shrinks with every iterate."""
    d = lo
    inv_n = 1.0 / n
    for _ in range(max_iter):
        G, dG = _branch_G(d, w1, w2, c1, c2, ebn, A, B, inv_n)
        if G < 0.0:
            lo = d
        else:
            hi = d
        new = d - G / dG
        if not ((new >= lo) and (new <= hi)):
            new = 0.5 * (lo + hi)
        if G == 0.0:
            return d
        if (abs(new - d) <= tol * (new + 1e-300)) or (hi - lo <= tol * hi):
            return new
        d = new
    return d


@numba.njit(cache=True, error_model="numpy")
def branch_roots(k, w1, w2, c1, c2, ebn, A, B, n, lo, hi, tol, max_iter):
    """dg of the points ``k`` (indices into the per-point arrays ``w1, w2, ebn`` and the
    branch constants ``A, B, n``), each on the bracket ``[lo[j], hi[j]]`` of ``k[j]``."""
    out = np.empty(k.size)
    for j in range(k.size):
        i = k[j]
        out[j] = _branch_root(w1[i], w2[i], c1, c2, ebn[i], A[i], B[i], n[i], lo[j], hi[j],
                              tol, max_iter)
    return out


@numba.njit(cache=True, error_model="numpy")
def branch_G(dg, w1, w2, c1, c2, ebn, A, B, n):
    """G of Eq. 32's inverse form at ``dg`` for every point (arrays ``(m,)``): the sign tells
    whether a branch's root lies below ``dg``."""
    out = np.empty(dg.size)
    for i in range(dg.size):
        out[i] = _branch_G(dg[i], w1[i], w2[i], c1, c2, ebn[i], A[i], B[i], 1.0 / n[i])[0]
    return out


@numba.njit(cache=True, error_model="numpy")
def q_values(dg, w1, w2, c1, c2):
    """q [MPa] at ``dg`` along every point's return path (arrays ``(m,)``)."""
    out = np.empty(dg.size)
    for i in range(dg.size):
        out[i] = q_path(dg[i], w1[i], w2[i], c1, c2)[0]
    return out
