"""Compiled IC-GN kernel with the ZNSSD criterion (Pan et al. 2013, Exp. Mech. 53:1277).

The work is split in two, because in inverse-compositional Gauss-Newton everything that
depends on the reference alone is fixed for the whole sequence:

* :func:`prepare_reference` (once per reference frame, all points in parallel): per subset the
  intensity mean ``fm``, the root sum of squared deviations ``df``, the Gauss-Newton Hessian
  ``H = sum sd sd^T`` and its Cholesky factor, and a status (OUT_OF_IMAGE / LOW_CONTRAST).
  Only these small per-point arrays are stored: the reference values and gradients are read
  in place from the image-sized node arrays (contiguous rows of the subset block), and the
  steepest-descent images ``sd = grad f dW/dp`` are never materialised, because for a
  polynomial shape function ``sd = (f_x b_a, f_y b_a)`` with the monomial basis
  ``b_a(dx, dy) = dx^i dy^j`` (:data:`BASIS_EXP`). Sums over the subset are then row sums in
  powers of ``dx`` times powers of ``dy``: the Hessian needs sum f_c f_d dx^e (e <= 2 deg) per
  row, the gradient sum (f_c r) dx^e (e <= deg).
* :func:`solve_many` / :func:`propagate` (every frame): Gauss-Newton iterations per subset,
  reusing the prepared reference. Each iteration interpolates the warped subset row by row
  (:func:`vppdic.dic.interp.interp_block`), takes the moments of g, accumulates the ZNSSD
  gradient and the cross term in one pass, solves with the stored Cholesky factor and
  composes ``W(p) <- W(p) W(dp)^-1``.

Parameters per component c in (u, v) follow the basis order ``1, dx, dy[, dx^2/2, dx dy,
dy^2/2]``: ``p = (u, ux, uy, v, vx, vy)`` for the affine shape function (``deg = 1``, the
project order), ``(u, v)`` for the zero-order one (``deg = 0``) and ``(u, ux, uy, uxx, uxy, uyy,
v, vx, vy, vxx, vxy, vyy)`` for the quadratic one (``deg = 2``, Lu and Cary 2000), whose
inverse-compositional update uses the 6x6 matrix form of Gao et al. (2015)
(:func:`_compose_quadratic`). Every subset has its own half size ``hs[s]`` (subsets shrink at
mask edges and image borders) and its own stopping tolerance ``tols[s]``.

ZNSSD between reference f and current g over a subset of N pixels (f_m, g_m means,
df, dg the root sums of squared deviations):
    C = sum[(f - f_m)/df - (g - g_m)/dg]^2 = 2 (1 - ZNCC).
Linearising f(W(xi; dp)) gives H dp = -b with H = sum sd^T sd and
    b = sum sd [(f - f_m) - (df/dg)(g - g_m)]
(residuals formed per pixel, so an unchanged image gives exactly b = 0 and zero motion).
Convergence: the update norm sqrt(sum_c sum_a (dp_ca s_a h^(i+j))^2) < tols[s] [px] (s_a the
basis scale, h the half subset size), i.e. sqrt(du^2 + dv^2 + h^2 (dux^2 + duy^2 + dvx^2 +
dvy^2)) for the affine warp.

Why longer than 400 lines: the compiled kernels share private numba helpers (Cholesky,
moments, row sums, warp composition) that must be visible to one another at compile time,
and splitting them over modules would only add cross-module jit dependencies.
"""
from __future__ import annotations

import heapq

import numba as nb
import numpy as np

from vppdic.dic.interp import interp_block
from vppdic.status import Status

OK = int(Status.OK)
OUT_OF_IMAGE = int(Status.OUT_OF_IMAGE)
LOW_CONTRAST = int(Status.LOW_CONTRAST)
NOT_CONVERGED = int(Status.NOT_CONVERGED)
DIVERGED = int(Status.DIVERGED)
LOW_ZNCC = int(Status.LOW_ZNCC)

#: monomial basis of the shape function per component: exponents (i, j) of dx^i dy^j, scale
BASIS_EXP = np.array([[0, 0], [1, 0], [0, 1], [2, 0], [1, 1], [0, 2]], dtype=np.int64)
BASIS_SCALE = np.array([1.0, 1.0, 1.0, 0.5, 1.0, 0.5])
MAX_DEG = 2
MAX_PAR = 12
#: shape-function name -> polynomial degree
DEGREE = {"zero": 0, "affine": 1, "quadratic": 2}


@nb.njit(cache=True, inline="always")
def n_basis(deg):
    """Basis functions per component: 1, 3, 6 for degree 0, 1, 2."""
    return (deg + 1) * (deg + 2) // 2


# ---------------------------------------------------------------- small linear algebra
@nb.njit(cache=True)
def _cholesky(a, n):
    """In-place lower Cholesky of the leading n x n block; False if not positive definite."""
    scale = 0.0
    for i in range(n):
        scale = max(scale, a[i, i])
    if not scale > 0.0:
        return False
    for j in range(n):
        s = a[j, j]
        for k in range(j):
            s -= a[j, k] * a[j, k]
        if s <= 1e-10 * scale:
            return False
        d = np.sqrt(s)
        a[j, j] = d
        for i in range(j + 1, n):
            t = a[i, j]
            for k in range(j):
                t -= a[i, k] * a[j, k]
            a[i, j] = t / d
    return True


@nb.njit(cache=True)
def _chol_solve(L, b, n, x):
    """Solve L L^T x = b (leading n x n block of L)."""
    for i in range(n):
        t = b[i]
        for k in range(i):
            t -= L[i, k] * x[k]
        x[i] = t / L[i, i]
    for i in range(n - 1, -1, -1):
        t = x[i]
        for k in range(i + 1, n):
            t -= L[k, i] * x[k]
        x[i] = t / L[i, i]


# ---------------------------------------------------------------- reductions
@nb.njit(cache=True)
def _moments(buf, n):
    """Mean and sum of squared deviations with eight fixed partial sums (no ``fastmath``):
    the summation order is fixed by the code, not by the compiler, so equal buffers give
    bitwise equal moments wherever this is called (ratio df/dg exactly 1 for an unchanged
    image) while the eight lanes still vectorise."""
    n8 = n - n % 8
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = 0.0
    for i in range(0, n8, 8):
        a0 += buf[i]
        a1 += buf[i + 1]
        a2 += buf[i + 2]
        a3 += buf[i + 3]
        a4 += buf[i + 4]
        a5 += buf[i + 5]
        a6 += buf[i + 6]
        a7 += buf[i + 7]
    s = ((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7))
    for i in range(n8, n):
        s += buf[i]
    m = s / n
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = 0.0
    for i in range(0, n8, 8):
        d0 = buf[i] - m
        d1 = buf[i + 1] - m
        d2 = buf[i + 2] - m
        d3 = buf[i + 3] - m
        d4 = buf[i + 4] - m
        d5 = buf[i + 5] - m
        d6 = buf[i + 6] - m
        d7 = buf[i + 7] - m
        a0 += d0 * d0
        a1 += d1 * d1
        a2 += d2 * d2
        a3 += d3 * d3
        a4 += d4 * d4
        a5 += d5 * d5
        a6 += d6 * d6
        a7 += d7 * d7
    q = ((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7))
    for i in range(n8, n):
        d = buf[i] - m
        q += d * d
    return m, q


@nb.njit(cache=True, fastmath=True)
def _row_sums(fx_row, fy_row, x0, side, emax, dxp, prod, out):
    """out[c, i] = sum_k g_c(x0 + k) dx_k^i over one subset row, c in (fx fx, fx fy, fy fy)."""
    for k in range(side):
        gx = fx_row[x0 + k]
        gy = fy_row[x0 + k]
        prod[0, k] = gx * gx
        prod[1, k] = gx * gy
        prod[2, k] = gy * gy
    for c in range(3):
        for i in range(emax + 1):
            rs = 0.0
            for k in range(side):
                rs += prod[c, k] * dxp[i, k]
            out[c, i] = rs


@nb.njit(cache=True, parallel=True)
def row_moments(fx, fy, y0, y1, gxs, h, deg):
    """Row sums shared by every full-size subset of a regular grid:
    ``R[y - y0, m, c, i] = sum_k g_c(y, gxs[m] - h + k) dx_k^i`` for image rows y0..y1-1 and
    grid columns ``gxs`` (c in fx fx, fx fy, fy fy; i <= 2 deg). Subsets of a grid with a
    step smaller than the subset overlap by ``side / step`` rows, so computing each row's sums
    once and summing them per subset (:func:`prepare_reference`) does a third of the work of
    per-subset sums for Table III (25 px, step 8). Columns whose subset leaves the image are
    left at zero (those subsets are OUT_OF_IMAGE anyway)."""
    rows, cols = fx.shape
    side = 2 * h + 1
    emax = 2 * deg
    dxp = _dx_powers(h, emax)
    R = np.zeros((max(y1 - y0, 0), gxs.size, 3, emax + 1))
    for y in nb.prange(y0, y1):
        prod = np.empty((3, side))
        for m in range(gxs.size):
            x0 = gxs[m] - h
            if x0 < 0 or x0 + side > cols:
                continue
            _row_sums(fx[y], fy[y], x0, side, emax, dxp, prod, R[y - y0, m])
    return R


@nb.njit(cache=True, fastmath=True)
def _hessian_rows(fx, fy, xc, yc, h, deg, dxp, prod, M):
    """Moments M[c, i, j] = sum gc dx^i dy^j over the subset, c in (fx fx, fx fy, fy fy),
    i + j <= 2 deg, from row sums in powers of dx."""
    side = 2 * h + 1
    emax = 2 * deg
    M[:] = 0.0
    rs = np.empty((3, emax + 1))
    for j in range(side):
        _row_sums(fx[yc - h + j], fy[yc - h + j], xc - h, side, emax, dxp, prod, rs)
        _accumulate_row(rs, float(j - h), emax, M)


@nb.njit(cache=True, inline="always")
def _accumulate_row(rs, dy, emax, M):
    """M[c, i, j] += rs[c, i] dy^j for i + j <= emax."""
    for c in range(3):
        for i in range(emax + 1):
            dyj = 1.0
            for jj in range(emax + 1 - i):
                M[c, i, jj] += rs[c, i] * dyj
                dyj *= dy


@nb.njit(cache=True)
def _hessian_shared(R, y0, m, yc, h, deg, M):
    """:func:`_hessian_rows` from the shared row sums of :func:`row_moments` (column m)."""
    emax = 2 * deg
    M[:] = 0.0
    for j in range(2 * h + 1):
        _accumulate_row(R[yc - h + j - y0, m], float(j - h), emax, M)


@nb.njit(cache=True)
def _assemble_hessian(M, deg, H):
    """H[(c, a), (d, b)] = s_a s_b sum f_c f_d dx^(ia+ib) dy^(ja+jb) from the moments."""
    nbas = n_basis(deg)
    for c in range(2):
        for a in range(nbas):
            ra = c * nbas + a
            for d in range(2):
                pc = c + d  # 0: fx fx, 1: fx fy, 2: fy fy
                for b in range(nbas):
                    rb = d * nbas + b
                    H[ra, rb] = (BASIS_SCALE[a] * BASIS_SCALE[b]
                                 * M[pc, BASIS_EXP[a, 0] + BASIS_EXP[b, 0],
                                     BASIS_EXP[a, 1] + BASIS_EXP[b, 1]])


@nb.njit(cache=True)
def _dx_powers(h, emax):
    side = 2 * h + 1
    dxp = np.empty((emax + 1, side))
    for k in range(side):
        dx = float(k - h)
        v = 1.0
        for i in range(emax + 1):
            dxp[i, k] = v
            v *= dx
    return dxp


@nb.njit(cache=True, parallel=True)
def prepare_reference(idx, xs, ys, hs, nodes, fx, fy, deg, min_std, fm, df, chol, status,
                      col, R, y0, hfull, nblk=8):
    """Per-subset reference data for the points ``idx`` (2-D node arrays ``nodes, fx, fy``:
    interpolant and its derivatives at the pixels; ``hs[s]`` the subset's own half size,
    smaller at mask edges and image borders): mean ``fm[s]``, root sum of squared deviations
    ``df[s]``, the Cholesky factor ``chol[s]`` of the Gauss-Newton Hessian (leading
    2 n_basis(deg) block) and ``status[s]`` (OK, OUT_OF_IMAGE for a subset that crosses the
    valid border, LOW_CONTRAST for an intensity std below ``min_std`` or a singular Hessian).

    A subset of half size ``hfull`` with ``col[s] >= 0`` takes its Hessian from the shared row
    sums ``R`` of :func:`row_moments` (rows from ``y0``, grid column ``col[s]``); any other
    subset (``col[s] = -1``, or shrunk) sums its own rows. ``nblk``: blocks of points (one
    scratch set each) shared out among the threads."""
    rows, cols = nodes.shape
    npar = 2 * n_basis(deg)
    hmax = 0
    for jj in range(idx.size):
        hmax = max(hmax, hs[idx[jj]])
    dxp_max = _dx_powers(hmax, 2 * deg)
    nblk = max(1, min(idx.size, nblk))
    for blk in nb.prange(nblk):  # one scratch set per block of points
        buf = np.empty((2 * hmax + 1) ** 2)
        prod = np.empty((3, 2 * hmax + 1))
        M = np.empty((3, 2 * MAX_DEG + 1, 2 * MAX_DEG + 1))
        for jj in range(blk * idx.size // nblk, (blk + 1) * idx.size // nblk):
            s = idx[jj]
            _prepare_one(s, xs[s], ys[s], hs[s], rows, cols, nodes, fx, fy, deg, npar, min_std,
                         hmax, dxp_max, buf, prod, M, fm, df, chol, status, col, R, y0, hfull)


@nb.njit(cache=True, inline="always")
def _prepare_one(s, xc, yc, h, rows, cols, nodes, fx, fy, deg, npar, min_std, hmax, dxp_max,
                 buf, prod, M, fm, df, chol, status, col, R, y0, hfull):
    """:func:`prepare_reference` for subset ``s`` (scratch ``buf, prod, M``)."""
    fm[s] = np.nan
    df[s] = np.nan
    if h < 1 or xc - h < 1 or yc - h < 1 or xc + h >= cols - 2 or yc + h >= rows - 2:
        status[s] = OUT_OF_IMAGE
        return
    side = 2 * h + 1
    n = side * side
    for j in range(side):  # views, so that the copy vectorises (as in _interp_subset)
        row = nodes[yc - h + j, xc - h:xc + h + 1]
        dst = buf[j * side:(j + 1) * side]
        for k in range(side):
            dst[k] = row[k]
    m, q = _moments(buf, n)
    if h == hfull and col[s] >= 0 and yc - h >= y0 and yc + h - y0 < R.shape[0]:
        _hessian_shared(R, y0, col[s], yc, h, deg, M)
    else:
        dxp = dxp_max if h == hmax else _dx_powers(h, 2 * deg)
        _hessian_rows(fx, fy, xc, yc, h, deg, dxp, prod, M)
    H = chol[s]
    _assemble_hessian(M, deg, H)
    if not np.sqrt(q / n) >= min_std or not _cholesky(H, npar):
        status[s] = LOW_CONTRAST
        return
    fm[s] = m
    df[s] = np.sqrt(q)
    status[s] = OK


def no_shared_rows(n: int, deg: int):
    """``col, R, y0, hfull`` arguments of :func:`prepare_reference` that make every subset sum
    its own rows (no shared row sums)."""
    return (np.full(n, -1, np.int64), np.zeros((0, 0, 3, 2 * deg + 1)), 0, -1)


# ---------------------------------------------------------------- per-frame iterations
@nb.njit(cache=True)
def _interp_subset(cur, xc, yc, h, deg, kind, p, px, py, g):
    """Warped subset of the current frame into ``g`` (row-major); False if any warped pixel
    leaves the valid interpolation domain. ``p`` holds (u-block, v-block) of n_basis(deg).
    ``cur = (coef, oy, ox)``: the coefficients of a window of the frame whose first row and
    column are image row ``oy`` and column ``ox`` (0, 0 for the whole frame)."""
    coef, oy, ox = cur
    xc = xc - ox
    yc = yc - oy
    rows, cols = coef.shape
    side = 2 * h + 1
    nbas = n_basis(deg)
    if deg == 0:
        u, ux, uy, v, vx, vy = p[0], 0.0, 0.0, p[1], 0.0, 0.0
    else:
        u, ux, uy, v, vx, vy = p[0], p[1], p[2], p[nbas], p[nbas + 1], p[nbas + 2]
    ax = 1.0 + ux
    lo_x = 1.0
    hi_x = cols - 2.0
    lo_y = 1.0
    hi_y = rows - 2.0
    for j in range(side):
        dy = float(j - h)
        bx = xc + u + uy * dy
        by = yc + v + (1.0 + vy) * dy
        # row views: indices the compiler knows are >= 0, so the stores vectorise (with
        # px[j * side + k] the negative-index check of each store kept the loop scalar)
        pr = px[j * side:(j + 1) * side]
        qr = py[j * side:(j + 1) * side]
        for k in range(side):
            dx = float(k - h)
            pr[k] = bx + ax * dx
            qr[k] = by + vx * dx
        if deg >= 2:
            for k in range(side):
                dx = float(k - h)
                pr[k] += 0.5 * p[3] * dx * dx + p[4] * dx * dy + 0.5 * p[5] * dy * dy
                qr[k] += 0.5 * p[9] * dx * dx + p[10] * dx * dy + 0.5 * p[11] * dy * dy
    if deg >= 2:
        inside = True
        for i in range(side * side):
            inside &= lo_x <= px[i] < hi_x and lo_y <= py[i] < hi_y
    else:  # affine positions: the subset corners are the extremes
        inside = True
        for i in (0, side - 1, side * (side - 1), side * side - 1):
            inside &= lo_x <= px[i] < hi_x and lo_y <= py[i] < hi_y
    if not inside:
        return False
    interp_block(coef, px, py, side, side, kind, g)
    return True


@nb.njit(cache=True, fastmath=True)
def _residual_rows(nodes, fx, fy, xc, yc, h, deg, g, fm, gm, ratio, dxp, bvec):
    """One pass over the subset: b = -sum sd r with r = (f - f_m) - (df/dg)(g - g_m),
    accumulated as row sums of (f_c r) dx^i times dy^j; returns sum (f - f_m)(g - g_m)."""
    side = 2 * h + 1
    nbas = n_basis(deg)
    for a in range(2 * nbas):
        bvec[a] = 0.0
    cross = 0.0
    x0 = xc - h
    for j in range(side):
        dy = float(j - h)
        y = yc - h + j
        f_row = nodes[y, x0:x0 + side]
        fx_row = fx[y, x0:x0 + side]
        fy_row = fy[y, x0:x0 + side]
        g_row = g[j * side:(j + 1) * side]
        rx0 = rx1 = rx2 = ry0 = ry1 = ry2 = 0.0
        for k in range(side):
            fd = f_row[k] - fm
            gd = g_row[k] - gm
            cross += fd * gd
            r = fd - ratio * gd
            ex = fx_row[k] * r
            ey = fy_row[k] * r
            rx0 += ex
            ry0 += ey
            rx1 += ex * dxp[1, k]
            ry1 += ey * dxp[1, k]
            rx2 += ex * dxp[2, k]
            ry2 += ey * dxp[2, k]
        # basis a = dx^i dy^j: row sum of power i times dy^j
        rx = (rx0, rx1, rx2)
        ry = (ry0, ry1, ry2)
        for a in range(nbas):
            i = BASIS_EXP[a, 0]
            e = BASIS_SCALE[a] * dy ** BASIS_EXP[a, 1]
            bvec[a] -= e * rx[i]
            bvec[nbas + a] -= e * ry[i]
    return cross


@nb.njit(cache=True)
def _warp_matrix(p, W):
    """6x6 matrix of the quadratic warp ``p`` (kernel layout, 12) acting on
    (dx^2, dx dy, dy^2, dx, dy, 1): rows 0-2 the quadratic terms of dx'^2, dx' dy', dy'^2,
    rows 3-4 dx', dy' (Gao et al. 2015)."""
    a1, a2, a3, a4, a5, a6 = 0.5 * p[3], p[4], 0.5 * p[5], 1.0 + p[1], p[2], p[0]
    b1, b2, b3, b4, b5, b6 = 0.5 * p[9], p[10], 0.5 * p[11], p[7], 1.0 + p[8], p[6]
    W[0, 0] = a4 * a4 + 2.0 * a6 * a1
    W[0, 1] = 2.0 * a4 * a5 + 2.0 * a6 * a2
    W[0, 2] = a5 * a5 + 2.0 * a6 * a3
    W[0, 3] = 2.0 * a6 * a4
    W[0, 4] = 2.0 * a6 * a5
    W[0, 5] = a6 * a6
    W[1, 0] = a4 * b4 + a1 * b6 + a6 * b1
    W[1, 1] = a4 * b5 + a5 * b4 + a2 * b6 + a6 * b2
    W[1, 2] = a5 * b5 + a3 * b6 + a6 * b3
    W[1, 3] = a4 * b6 + a6 * b4
    W[1, 4] = a5 * b6 + a6 * b5
    W[1, 5] = a6 * b6
    W[2, 0] = b4 * b4 + 2.0 * b6 * b1
    W[2, 1] = 2.0 * b4 * b5 + 2.0 * b6 * b2
    W[2, 2] = b5 * b5 + 2.0 * b6 * b3
    W[2, 3] = 2.0 * b6 * b4
    W[2, 4] = 2.0 * b6 * b5
    W[2, 5] = b6 * b6
    W[3, 0], W[3, 1], W[3, 2], W[3, 3], W[3, 4], W[3, 5] = a1, a2, a3, a4, a5, a6
    W[4, 0], W[4, 1], W[4, 2], W[4, 3], W[4, 4], W[4, 5] = b1, b2, b3, b4, b5, b6
    for k in range(5):
        W[5, k] = 0.0
    W[5, 5] = 1.0


@nb.njit(cache=True)
def _invert6(A, out):
    """Gauss-Jordan inverse of a 6x6 matrix with partial pivoting; False if singular."""
    M = np.empty((6, 12))
    for i in range(6):
        for j in range(6):
            M[i, j] = A[i, j]
            M[i, 6 + j] = 1.0 if i == j else 0.0
    for c in range(6):
        piv = c
        best = abs(M[c, c])
        for r in range(c + 1, 6):
            if abs(M[r, c]) > best:
                best = abs(M[r, c])
                piv = r
        if not best > 1e-12:
            return False
        if piv != c:
            for j in range(12):
                t = M[c, j]
                M[c, j] = M[piv, j]
                M[piv, j] = t
        d = M[c, c]
        for j in range(12):
            M[c, j] /= d
        for r in range(6):
            if r != c:
                f = M[r, c]
                if f != 0.0:
                    for j in range(12):
                        M[r, j] -= f * M[c, j]
    for i in range(6):
        for j in range(6):
            out[i, j] = M[i, 6 + j]
    return True


@nb.njit(cache=True)
def _compose_quadratic(p, dp):
    """``W(p) <- W(p) W(dp)^-1`` for the second-order warp with 6x6 matrices; at
    convergence dp = 0, so the solution is the exact ZNSSD minimiser over quadratic warps
    whatever the truncation of the composition."""
    Wp = np.empty((6, 6))
    Wd = np.empty((6, 6))
    Wi = np.empty((6, 6))
    _warp_matrix(p, Wp)
    _warp_matrix(dp, Wd)
    if not _invert6(Wd, Wi):
        return False
    row = np.empty(6)
    for r in range(3, 5):
        for j in range(6):
            acc = 0.0
            for k in range(6):
                acc += Wp[r, k] * Wi[k, j]
            row[j] = acc
        o = 0 if r == 3 else 6
        p[o] = row[5]
        p[o + 1] = row[3] - (1.0 if r == 3 else 0.0)
        p[o + 2] = row[4] - (0.0 if r == 3 else 1.0)
        p[o + 3] = 2.0 * row[0]
        p[o + 4] = row[1]
        p[o + 5] = 2.0 * row[2]
    return True


@nb.njit(cache=True)
def _compose_inverse(p, dp, deg):
    """``W(p) <- W(p) W(dp)^-1`` in place (degree 0, 1 or 2); False if W(dp) is singular."""
    if deg == 0:
        p[0] -= dp[0]
        p[1] -= dp[1]
        return True
    if deg == 2:
        return _compose_quadratic(p, dp)
    if deg != 1:
        return False
    du, dux, duy, dv, dvx, dvy = dp[0], dp[1], dp[2], dp[3], dp[4], dp[5]
    a11 = 1.0 + dux
    a12 = duy
    a21 = dvx
    a22 = 1.0 + dvy
    det = a11 * a22 - a12 * a21
    if not abs(det) > 1e-12:
        return False
    i11 = a22 / det
    i12 = -a12 / det
    i21 = -a21 / det
    i22 = a11 / det
    t1 = -(i11 * du + i12 * dv)
    t2 = -(i21 * du + i22 * dv)
    m11 = 1.0 + p[1]
    m12 = p[2]
    m21 = p[4]
    m22 = 1.0 + p[5]
    p[0] = m11 * t1 + m12 * t2 + p[0]
    p[3] = m21 * t1 + m22 * t2 + p[3]
    p[1] = m11 * i11 + m12 * i21 - 1.0
    p[2] = m11 * i12 + m12 * i22
    p[4] = m21 * i11 + m22 * i21
    p[5] = m21 * i12 + m22 * i22 - 1.0
    return True


@nb.njit(cache=True)
def _solve_one(s, p0, ref, cur, hmax, kind, deg, max_iter, tols, min_zncc, max_move, work,
               out_p, out_zncc, out_it, out_status):
    """IC-GN for subset ``s`` from initial warp ``p0`` (``out_p`` layout), reusing the
    prepared reference ``ref = (xs, ys, nodes, fx, fy, fm, df, chol, status, hs)`` (2-D
    node arrays; ``hs[s]`` the subset's half size, ``hmax`` the full one, a compile-time
    constant that sizes the scratch ``work``); ``tols[s]`` the subset's stopping tolerance;
    ``cur`` is the current frame's ``(coef, oy, ox)`` (:func:`_interp_subset`). Full-size subsets run with the
    constant half size (fixed trip counts), shrunk ones with their own.

    Writes out_p[s], out_zncc[s], out_it[s], out_status[s]; failed subsets get NaN params.
    """
    h = ref[9][s]
    if h == hmax:
        _solve_sized(s, p0, ref, cur, hmax, work[3], kind, deg, max_iter, tols[s], min_zncc,
                     max_move, work, out_p, out_zncc, out_it, out_status)
    else:
        _solve_sized(s, p0, ref, cur, h, _dx_powers(h, 2 * MAX_DEG), kind, deg, max_iter,
                     tols[s], min_zncc, max_move, work, out_p, out_zncc, out_it, out_status)


@nb.njit(cache=True)
def _solve_sized(s, p0, ref, cur, h, dxp, kind, deg, max_iter, tol, min_zncc, max_move, work,
                 out_p, out_zncc, out_it, out_status):
    """The IC-GN iterations of :func:`_solve_one` for a subset of half size ``h`` (powers of
    dx ``dxp``); ``work`` is at least that large."""
    xs, ys, nodes, fx, fy, fms, dfs, chol, rstat, _hs = ref
    g, px, py, _dxp, vecs = work
    nbo = out_p.shape[1] // 2
    nbas = n_basis(deg)
    npar = 2 * nbas
    for k in range(out_p.shape[1]):
        out_p[s, k] = np.nan
    out_zncc[s] = np.nan
    out_it[s] = 0
    if rstat[s] != OK:
        out_status[s] = rstat[s]
        return
    xc = xs[s]
    yc = ys[s]
    side = 2 * h + 1
    n = side * side
    fm = fms[s]
    df = dfs[s]
    df2 = df * df
    L = chol[s]
    p = vecs[0]
    bvec = vecs[1]
    dp = vecs[2]
    p[:] = 0.0
    for c in range(2):
        for a in range(nbas):
            p[c * nbas + a] = p0[c * nbo + a]
    u0 = p[0]
    v0 = p[nbas]
    zncc = np.nan
    status = NOT_CONVERGED
    it = 0
    while it < max_iter:
        it += 1
        finite = True
        big = False
        for a in range(npar):
            if not np.isfinite(p[a]):
                finite = False
            if a % nbas != 0 and abs(p[a]) > 0.5:
                big = True
        if not finite:
            status = DIVERGED
            break
        if big or abs(p[0] - u0) > max_move or abs(p[nbas] - v0) > max_move:
            status = DIVERGED
            break
        if not _interp_subset(cur, xc, yc, h, deg, kind, p, px, py, g):
            status = OUT_OF_IMAGE
            break
        gm, dg2 = _moments(g, n)
        if not dg2 > 1e-12 * df2:
            status = LOW_CONTRAST
            break
        dg = np.sqrt(dg2)
        cross = _residual_rows(nodes, fx, fy, xc, yc, h, deg, g, fm, gm, df / dg, dxp, bvec)
        zncc = cross / (df * dg)
        _chol_solve(L, bvec, npar, dp)
        if not _compose_inverse(p, dp, deg):
            status = DIVERGED
            break
        norm2 = 0.0
        for a in range(nbas):
            w = BASIS_SCALE[a] * float(h) ** (BASIS_EXP[a, 0] + BASIS_EXP[a, 1])
            norm2 += (dp[a] * w) ** 2 + (dp[nbas + a] * w) ** 2
        norm = np.sqrt(norm2)
        if not np.isfinite(norm):
            status = DIVERGED
            break
        if norm < tol:
            status = OK
            break
    out_it[s] = it
    out_zncc[s] = zncc
    if status == OK and not zncc >= min_zncc:
        status = LOW_ZNCC
    out_status[s] = status
    if status == OK:
        for c in range(2):
            for a in range(nbo):
                out_p[s, c * nbo + a] = p[c * nbas + a] if a < nbas else 0.0


@nb.njit(cache=True)
def _work(h):
    """Per-thread scratch: warped subset, its positions, powers of dx, and the
    parameter, gradient and update vectors."""
    side = 2 * h + 1
    return (np.empty(side * side), np.empty(side * side), np.empty(side * side),
            _dx_powers(h, 2 * MAX_DEG), np.empty((3, MAX_PAR)))


@nb.njit(cache=True, parallel=True)
def solve_many(idx, p0, nblk, ref, cur, h, kind, deg, max_iter, tols, min_zncc, max_move,
               out_p, out_zncc, out_it, out_status):
    """Solve the subsets ``idx`` in parallel, each from its own initial warp ``p0[j]``, in
    ``nblk`` contiguous blocks of points (one scratch set per block)."""
    nblk = max(1, min(idx.size, nblk))
    for b in nb.prange(nblk):
        work = _work(h)
        for j in range(b * idx.size // nblk, (b + 1) * idx.size // nblk):
            _solve_one(idx[j], p0[j], ref, cur, h, kind, deg, max_iter, tols, min_zncc,
                       max_move, work, out_p, out_zncc, out_it, out_status)


@nb.njit(cache=True)
def _recentre(out_p, s, ddx, ddy, p0):
    """Initial guess the solved subset ``s`` proposes at offset (ddx, ddy): its polynomial
    warp re-expanded about the new centre (translation and gradients)."""
    nbo = out_p.shape[1] // 2
    for c in range(2):
        o = c * nbo
        for a in range(nbo):
            p0[o + a] = out_p[s, o + a]
        if nbo >= 3:
            p0[o] += out_p[s, o + 1] * ddx + out_p[s, o + 2] * ddy
        if nbo >= 6:
            a2, b2, c2 = out_p[s, o + 3], out_p[s, o + 4], out_p[s, o + 5]
            p0[o] += 0.5 * a2 * ddx * ddx + b2 * ddx * ddy + 0.5 * c2 * ddy * ddy
            p0[o + 1] += a2 * ddx + b2 * ddy
            p0[o + 2] += b2 * ddx + c2 * ddy


#: width of the ZNCC classes of the propagation order (see :func:`_priority`)
ZNCC_CLASS = 0.005


@nb.njit(cache=True, inline="always")
def _priority(zncc):
    """Heap key of a point proposed by a subset of correlation ``zncc``: the proposer's
    ZNCC class (``ZNCC_CLASS`` wide, higher first). Within a class the heap pops the smallest
    grid index first, so the front advances row by row over neighbouring subsets, which
    share most of their image rows in the cache (visiting the same points in random order
    takes 1.9 times as long)."""
    return -np.floor(zncc / ZNCC_CLASS)


@nb.njit(cache=True)
def _propagate_region(reg, sources, state, nbr, region, ref, cur, h, kind, deg, max_iter, tols,
                      min_zncc, max_move, out_p, out_zncc, out_it, out_status):
    xs, ys = ref[0], ref[1]
    heap = [(0.0, np.int64(0), np.int64(0))]
    heapq.heappop(heap)
    for j in range(sources.size):
        s = sources[j]
        if region[s] == reg and out_status[s] == OK:
            for k in range(4):
                q = nbr[s, k]
                if q >= 0 and state[q] == 0 and region[q] == reg:
                    heapq.heappush(heap, (_priority(out_zncc[s]), np.int64(q), np.int64(s)))
    p0 = np.empty(out_p.shape[1])
    work = _work(h)
    solved = 0
    while len(heap) > 0:
        item = heapq.heappop(heap)
        q = item[1]
        if state[q] != 0:
            continue
        s = item[2]
        _recentre(out_p, s, float(xs[q] - xs[s]), float(ys[q] - ys[s]), p0)
        _solve_one(q, p0, ref, cur, h, kind, deg, max_iter, tols, min_zncc, max_move, work,
                   out_p, out_zncc, out_it, out_status)
        state[q] = 1
        solved += 1
        if out_status[q] == OK:
            for k in range(4):
                r = nbr[q, k]
                if r >= 0 and state[r] == 0 and region[r] == reg:
                    heapq.heappush(heap, (_priority(out_zncc[q]), np.int64(r), np.int64(q)))
    return solved


@nb.njit(cache=True, parallel=True)
def propagate(sources, state, nbr, region, nreg, ref, cur, h, kind, deg, max_iter, tols,
              min_zncc, max_move, out_p, out_zncc, out_it, out_status):
    """Reliability-guided propagation from the solved subsets ``sources``.

    ``state``: 0 = to solve, 1 = done (solved or failed), 2 = never attempted (masked).
    ``nbr[s]`` lists the 4 grid neighbours of s (-1 = none). The grid is split into ``nreg``
    regions (``region[s]``, vertical strips, one per thread); each region runs its own
    sequential heap keyed by the proposer's ZNCC class (highest first, :func:`_priority`;
    within a class in grid order), all regions in parallel.
    Each popped point takes its proposer's warp re-centred on itself as initial guess
    (:func:`_recentre`). Only OK subsets propose, so a failed point (NaN) never seeds a
    neighbour. Returns the number of points solved.
    """
    counts = np.zeros(nreg, np.int64)
    # reg passed as int64: the parallel loop types its index int64 and, once made parallel,
    # uint64, and each type would compile the region solver once more
    for reg in nb.prange(nreg):
        counts[reg] = _propagate_region(np.int64(reg), sources, state, nbr, region, ref, cur,
                                        h, kind, deg, max_iter, tols, min_zncc, max_move,
                                        out_p, out_zncc, out_it, out_status)
    return counts.sum()
