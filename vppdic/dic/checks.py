"""Post-solve checks of a DIC frame that compare each point with its grid neighbours.

:func:`far_from_neighbours` -- a solution farther than a fixed limit from the median of its OK
4-neighbours matched a wrong peak (DIVERGED); points without OK neighbours are listed apart.

:func:`inconsistent` -- the INCONSISTENT rule of ``docs/dic.md``: an OK point whose u or v
differs from the median of its OK 4-neighbours' predictions (each neighbour's affine part
evaluated at the point) by more than ``n_sigmas`` combined predicted sigmas plus the field's
own curvature allowance ``step x (range of the neighbours' gradients) / 2``.
"""
from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True, inline="always")
def _median_small(v, n):
    """Median of the first n (<= 4) entries of v, sorted in place (n >= 1)."""
    for i in range(1, n):  # insertion sort
        x = v[i]
        k = i - 1
        while k >= 0 and v[k] > x:
            v[k + 1] = v[k]
            k -= 1
        v[k + 1] = x
    return 0.5 * (v[(n - 1) // 2] + v[n // 2])


@nb.njit(cache=True, parallel=True)
def _inconsistent_flags(params, ok, sigma, nbr, xs, ys, step, n_sigmas, iv, bad):
    n = ok.size
    for s in nb.prange(n):
        bad[s] = False
        if not ok[s]:
            continue
        use = np.empty(4, np.int64)
        m = 0
        for k in range(4):
            q = nbr[s, k]
            if q >= 0 and ok[q]:
                use[m] = q
                m += 1
        if m < 2:
            continue
        pred = np.empty(4)
        sig = np.empty(4)
        for c in range(2):
            comp = 0 if c == 0 else iv
            lo1 = lo2 = np.inf
            hi1 = hi2 = -np.inf
            for k in range(m):
                q = use[k]
                ddx = float(xs[s] - xs[q])
                ddy = float(ys[s] - ys[q])
                gxq = params[q, comp + 1]
                gyq = params[q, comp + 2]
                pred[k] = params[q, comp] + gxq * ddx + gyq * ddy
                sig[k] = sigma[q, c]
                lo1 = min(lo1, gxq)
                hi1 = max(hi1, gxq)
                lo2 = min(lo2, gyq)
                hi2 = max(hi2, gyq)
            med = _median_small(pred, m)
            s_nb = _median_small(sig, m)
            lim = n_sigmas * np.hypot(sigma[s, c], s_nb) + 0.5 * step * ((hi1 - lo1) + (hi2 - lo2))
            if abs(params[s, comp] - med) > lim:
                bad[s] = True


def inconsistent(params: np.ndarray, ok: np.ndarray, sigma: np.ndarray, nbr: np.ndarray,
                 xs: np.ndarray, ys: np.ndarray, *, step: float, n_sigmas: float,
                 iv: int) -> np.ndarray:
    """Flat indices of the OK points that disagree with their neighbours.

    Parameters
    ----------
    params : (n, m) warps; u block at columns 0-2 (u, ux, uy), v block at ``iv``..``iv+2``
    ok : (n,) bool, the points that may be checked and may serve as neighbours (their
        params and sigmas finite)
    sigma : (n, 2) predicted random error of u and v [px]
    nbr : (n, 4) flat indices of the 4-neighbours (-1 = none)
    xs, ys : (n,) point positions [px]
    step : grid step [px]; n_sigmas : the threshold in combined sigmas
    iv : column of v in ``params``

    Only points with at least two OK neighbours are judged (compiled, all points in
    parallel; medians of an even count are the mean of the two middle values).
    """
    bad = np.zeros(ok.size, np.bool_)
    _inconsistent_flags(np.ascontiguousarray(params, dtype=np.float64),
                        np.ascontiguousarray(ok, dtype=np.bool_),
                        np.ascontiguousarray(sigma, dtype=np.float64),
                        np.ascontiguousarray(nbr, dtype=np.int64),
                        np.ascontiguousarray(xs, dtype=np.int64),
                        np.ascontiguousarray(ys, dtype=np.int64),
                        float(step), float(n_sigmas), int(iv), bad)
    return np.flatnonzero(bad)


@nb.njit(cache=True, parallel=True)
def _far_flags(params, ok, nbr, limit, iv, alone, bad):
    n = ok.size
    for s in nb.prange(n):
        alone[s] = False
        bad[s] = False
        if not ok[s]:
            continue
        vals = np.empty(4)
        m = 0
        for k in range(4):
            q = nbr[s, k]
            if q >= 0 and ok[q]:
                m += 1
        if m == 0:
            alone[s] = True
            continue
        for c in range(2):
            comp = 0 if c == 0 else iv
            f = 0
            for k in range(4):
                q = nbr[s, k]
                if q >= 0 and ok[q] and np.isfinite(params[q, comp]):
                    vals[f] = params[q, comp]
                    f += 1
            if f > 0 and abs(params[s, comp] - _median_small(vals, f)) > limit:
                bad[s] = True


def far_from_neighbours(params: np.ndarray, ok: np.ndarray, nbr: np.ndarray, limit: float,
                        iv: int) -> tuple[np.ndarray, np.ndarray]:
    """``(alone, bad)``: flat indices of the OK points with no OK 4-neighbour, and of the OK
    points whose u or v (columns 0 and ``iv``) is farther than ``limit`` [px] from the median
    of their OK neighbours' finite values (compiled, all points in parallel)."""
    alone = np.zeros(ok.size, np.bool_)
    bad = np.zeros(ok.size, np.bool_)
    _far_flags(np.ascontiguousarray(params, dtype=np.float64),
               np.ascontiguousarray(ok, dtype=np.bool_),
               np.ascontiguousarray(nbr, dtype=np.int64), float(limit), int(iv), alone, bad)
    return np.flatnonzero(alone), np.flatnonzero(bad)
