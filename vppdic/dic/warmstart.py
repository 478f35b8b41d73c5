"""Initial warps of a warm-started frame's finer passes from their solved grid neighbours.

A warm-started frame is solved coarse to fine (:meth:`vppdic.dic.engine.Correlator._warm`):
the points of every fourth grid row and column from the extrapolation in time, then those of
every second row and column, then all others. A point of a finer pass takes its initial warp
from the points already solved ``stride`` lattice steps away:

* **Hermite midpoint.** Where two opposite solved neighbours ``a = q - d`` and ``b = q + d``
  (``d`` one lattice step of ``stride`` horizontally, vertically or along either diagonal)
  bracket the point, it starts from their cubic Hermite midpoint, for each displacement
  component ``u``: value ``(u_a + u_b)/2 + (grad u_a - grad u_b).d/4`` and every other
  parameter the mean of the two. For any quadratic displacement field (a beam in bending) the
  value and the gradient are exact. A pair whose two linear predictions of the point,
  ``u_a + grad u_a.d`` and ``u_b - grad u_b.d``, differ by more than ``agree_px`` in u or v is
  not used (one of the two may sit on a wrong correlation peak). Among the usable pairs the
  one whose worse ZNCC is highest wins (ties: the first of horizontal, vertical, diagonal,
  anti-diagonal).
* **Best neighbour.** Otherwise the solved neighbour with the highest ZNCC among the (up to)
  eight at offsets of ``-stride, 0, +stride`` proposes its own warp re-centred on the point:
  the affine field of :func:`vppdic.dic.shape.shifted` (``u' = u + ux dx + uy dy``, the same
  for ``v``), higher-order terms carried as they are.
* A point with neither keeps its own prior.

"Solved" means marked in ``solved`` and with status OK. All points run in parallel (each
reads only points of earlier passes); the arithmetic is the same, in the same order, as the
array expressions it replaced, so the predictions are bitwise those of the former code.
"""
from __future__ import annotations

import numba as nb
import numpy as np

from vppdic.status import Status

OK = int(Status.OK)
#: lattice directions of the Hermite pairs (dy, dx), in order of preference on ties
PAIRS = ((0, 1), (1, 0), (1, 1), (1, -1))


@nb.njit(cache=True, inline="always")
def _usable(s, solved, st):
    return solved[s] and st[s] == OK


@nb.njit(cache=True, inline="always")
def _pairs_agree(p, a, b, ddx, ddy, nbo, agree_px):
    """True if the linear predictions of the point from ``a`` and from ``b`` agree in u and v
    to ``agree_px`` [px] (False if either is not finite)."""
    for c in range(2):
        o = c * nbo
        from_a = p[a, o] + p[a, o + 1] * ddx + p[a, o + 2] * ddy
        from_b = p[b, o] - p[b, o + 1] * ddx - p[b, o + 2] * ddy
        if not abs(from_a - from_b) <= agree_px:
            return False
    return True


@nb.njit(cache=True, inline="always")
def _hermite_pair(q, nx, ny, stride, step, p, zn, solved, st, nbo, agree_px):
    """(a, b, ddx, ddy) of the best usable Hermite pair around point ``q``; a = -1 if none."""
    ry, rx = q // nx, q % nx
    best_a, best_b, best_dx, best_dy = -1, -1, 0.0, 0.0
    score = -np.inf
    for k in range(4):
        dy, dx = PAIRS[k]
        ay, ax = ry - dy * stride, rx - dx * stride
        by, bx = ry + dy * stride, rx + dx * stride
        if not (0 <= ay < ny and 0 <= ax < nx and 0 <= by < ny and 0 <= bx < nx):
            continue
        a = ay * nx + ax
        b = by * nx + bx
        if not (_usable(a, solved, st) and _usable(b, solved, st)):
            continue
        ddx = float(dx * stride * step)
        ddy = float(dy * stride * step)
        if not _pairs_agree(p, a, b, ddx, ddy, nbo, agree_px):
            continue
        za, zb = zn[a], zn[b]
        sc = za if za < zb else zb
        if np.isnan(za) or np.isnan(zb) or not sc > score:
            continue
        score = sc
        best_a, best_b, best_dx, best_dy = a, b, ddx, ddy
    return best_a, best_b, best_dx, best_dy


@nb.njit(cache=True, inline="always")
def _best_neighbour(q, nx, ny, stride, zn, solved, st):
    """The usable point with the highest ZNCC at offsets -stride, 0, +stride; -1 if none."""
    ry, rx = q // nx, q % nx
    best = -1
    score = -np.inf
    for dy in (-stride, 0, stride):
        for dx in (-stride, 0, stride):
            sy, sx = ry + dy, rx + dx
            if not (0 <= sy < ny and 0 <= sx < nx):
                continue
            s = sy * nx + sx
            if _usable(s, solved, st) and zn[s] > score:
                best = s
                score = zn[s]
    return best


@nb.njit(cache=True, parallel=True)
def neighbour_guesses(pts, solved, stride, nx, ny, xs, ys, step, p, zn, st, agree_px, p0):
    """Overwrite the rows of ``p0`` (initial warps of the points ``pts``, kernel layout:
    u block then v block, ``p.shape[1]`` = 6 or 12 columns) with the prediction from their
    solved neighbours (module docstring). ``solved`` (bool), ``zn`` (ZNCC), ``st`` (status)
    and ``p`` (warps) are per grid point, flat index ``iy * nx + ix``; ``xs, ys`` the points'
    positions [px], ``step`` the grid step [px]."""
    width = p.shape[1]
    nbo = width // 2
    for j in nb.prange(pts.size):
        q = pts[j]
        a, b, ddx, ddy = _hermite_pair(q, nx, ny, stride, step, p, zn, solved, st, nbo,
                                       agree_px)
        if a >= 0:
            for k in range(width):
                p0[j, k] = 0.5 * (p[a, k] + p[b, k])
            for c in range(2):
                o = c * nbo
                p0[j, o] += 0.25 * ((p[a, o + 1] - p[b, o + 1]) * ddx
                                    + (p[a, o + 2] - p[b, o + 2]) * ddy)
            continue
        s = _best_neighbour(q, nx, ny, stride, zn, solved, st)
        if s < 0:
            continue
        dx = float(xs[q] - xs[s])
        dy = float(ys[q] - ys[s])
        for k in range(width):
            p0[j, k] = p[s, k]
        p0[j, 0] = p[s, 0] + (1.0 + p[s, 1]) * dx + p[s, 2] * dy - dx
        p0[j, nbo] = p[s, nbo] + p[s, nbo + 1] * dx + (1.0 + p[s, nbo + 2]) * dy - dy
