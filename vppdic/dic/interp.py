"""Sub-pixel interpolation for the IC-GN kernel: cubic B-spline, Keys bicubic, bilinear.

The cubic B-spline (Table III "cubic spline") interpolates prefiltered coefficients
(:func:`coefficients`, ``scipy.ndimage.spline_filter`` order 3, mirror boundary, once per
frame); the kernel evaluates it with 16 taps, which equals
``scipy.ndimage.map_coordinates(image, order=3, mode="mirror")`` to rounding wherever all taps
lie inside the image. Keys bicubic convolution (a = -0.5) and bilinear interpolation work on the
image itself. Evaluation is exact floating point (no 1/32 px tables as in ``cv2.remap``,
docs/design.md §5). No ``fastmath`` here: the same arithmetic at the same position must give bitwise
the same value in every context (zero motion gives exactly zero displacement).

Valid evaluation domain for every kind: ``1 <= x < cols - 2`` and ``1 <= y < rows - 2``.

Why longer than 400 lines: the three kernels share the prefilter, the tap weights and the
row/run evaluation, all compiled together by numba and called from the IC-GN kernel; one
module keeps the bitwise-identical arithmetic of every kind in one place.
"""
from __future__ import annotations

import numba as nb
import numpy as np
import scipy.ndimage

BSPLINE3, BICUBIC, BILINEAR = 0, 1, 2
#: most stencil rows a B-spline band row may cross (:func:`_band_bspline`)
BAND_ROWS = 3.0
KINDS = {"bspline3": BSPLINE3, "bicubic": BICUBIC, "bilinear": BILINEAR}
#: node weights (value of the interpolant at an integer position, per axis)
_NODE_WEIGHTS = {BSPLINE3: (1 / 6, 4 / 6, 1 / 6), BICUBIC: (0.0, 1.0, 0.0),
                 BILINEAR: (0.0, 1.0, 0.0)}


def kind_code(name: str) -> int:
    """Integer code of an interpolation name; ValueError names the choices."""
    try:
        return KINDS[str(name)]
    except KeyError:
        raise ValueError(f"interpolation={name!r} is not known; use one of {sorted(KINDS)}") from None


_Z = np.sqrt(3.0) - 2.0  # pole of the cubic B-spline prefilter
_GAIN = (1.0 - _Z) * (1.0 - 1.0 / _Z)
_SIXTH = 1.0 / 6.0
_TWO_THIRDS = 2.0 / 3.0


#: lanes one recursion of the prefilter carries side by side: each lane's recursion is a
#: chain of dependent multiply-adds, and independent chains keep the core busy. Rows (lanes
#: strided in memory) run eight at a time (7.7 -> 2.8 ms for a 2448 x 768 image on one
#: thread against one row at a time), columns (contiguous lanes, vectorised) 64 at a time.
ROW_GROUP = 8
COL_BLOCK = 64


@nb.njit(cache=True, parallel=True)
def _prefilter_lanes(a, width):
    """In-place cubic B-spline prefilter along axis 0 of ``a``, mirror boundary (Unser 1999),
    as ``scipy.ndimage.spline_filter1d(order=3, axis=0, mode="mirror")``; the columns of
    ``a`` (lanes) go through the recursion ``width`` at a time, each with the arithmetic it
    would have on its own."""
    n, cols = a.shape
    z = _Z
    zn1 = z ** (n - 1)
    nblk = (cols + width - 1) // width
    # the transpose of a C array (its rows filtered): the recursion axis is the contiguous one
    along_memory = a.flags.f_contiguous
    for b in nb.prange(nblk):
        j0 = b * width
        j1 = min(cols, j0 + width)
        if along_memory:  # scale the block in memory order
            for j in range(j0, j1):
                for i in range(n):
                    a[i, j] *= _GAIN
        else:
            for i in range(n):
                for j in range(j0, j1):
                    a[i, j] *= _GAIN
        c0 = np.empty(j1 - j0)
        for j in range(j0, j1):
            c0[j - j0] = a[0, j] + zn1 * a[n - 1, j]
        zi = z
        for i in range(1, n - 1):
            if abs(zi) < 1e-300:  # the remaining terms are below double precision
                break
            for j in range(j0, j1):
                c0[j - j0] += zi * (a[i, j] + zn1 * a[n - 1 - i, j])
            zi *= z
        for j in range(j0, j1):
            a[0, j] = c0[j - j0] / (1.0 - zn1 * zn1)
        for i in range(1, n):
            for j in range(j0, j1):
                a[i, j] += z * a[i - 1, j]
        for j in range(j0, j1):
            a[n - 1, j] = (z * a[n - 2, j] + a[n - 1, j]) * z / (z * z - 1.0)
        for i in range(n - 2, -1, -1):
            for j in range(j0, j1):
                a[i, j] = z * (a[i + 1, j] - a[i, j])


def _prefilter_rows(a: np.ndarray) -> None:
    """:func:`_prefilter_lanes` along axis 1 (the rows of ``a``, ``ROW_GROUP`` at a time)."""
    _prefilter_lanes(a.T, ROW_GROUP)


def _prefilter_cols(a: np.ndarray) -> None:
    """:func:`_prefilter_lanes` along axis 0 (``COL_BLOCK`` columns at a time)."""
    _prefilter_lanes(a, COL_BLOCK)


def coefficients(image: np.ndarray, kind: int, overwrite: bool = False) -> np.ndarray:
    """Array the kernel interpolates: B-spline coefficients, or the image itself (float64).

    The B-spline prefilter runs in parallel (numba) along rows, then along columns; it equals
    ``scipy.ndimage.spline_filter(order=3, mode="mirror")`` to rounding. ``overwrite=True``
    lets it filter a contiguous float64 ``image`` in place (the caller's own scratch copy).
    """
    given = image
    image = np.ascontiguousarray(image, dtype=np.float64)
    if kind == BSPLINE3:
        if min(image.shape) < 3:
            return np.ascontiguousarray(scipy.ndimage.spline_filter(image, order=3, mode="mirror"))
        a = image if (overwrite or image is not given) else image.copy()
        _prefilter_rows(a)
        _prefilter_cols(a)
        return a
    return image


@nb.njit(cache=True, inline="always")
def _reflect101(i, n):
    """Index ``i`` mirrored into 0..n-1 without repeating the edge (OpenCV BORDER_REFLECT_101)."""
    if i < 0:
        return -i
    if i >= n:
        return 2 * n - 2 - i
    return i


@nb.njit(cache=True, inline="always")
def _grad_at(a, b, d, x, xm, xp, w0, w1, w2):
    gx = w0 * (0.5 * (a[xp] - a[xm])) + w1 * (0.5 * (b[xp] - b[xm])) + w2 * (0.5 * (d[xp] - d[xm]))
    gy = w0 * (0.5 * (d[xm] - a[xm])) + w1 * (0.5 * (d[x] - a[x])) + w2 * (0.5 * (d[xp] - a[xp]))
    return gx, gy


@nb.njit(cache=True, parallel=True)
def _gradients(c, w0, w1, w2, gx, gy):
    rows, cols = c.shape
    for y in nb.prange(rows):
        a = c[_reflect101(y - 1, rows)]
        b = c[y]
        d = c[_reflect101(y + 1, rows)]
        gxr = gx[y]
        gyr = gy[y]
        for x in range(1, cols - 1):  # interior: contiguous, vectorised
            gxr[x], gyr[x] = _grad_at(a, b, d, x, x - 1, x + 1, w0, w1, w2)
        for x in (0, cols - 1):
            gxr[x], gyr[x] = _grad_at(a, b, d, x, _reflect101(x - 1, cols),
                                      _reflect101(x + 1, cols), w0, w1, w2)


def node_gradients(coef: np.ndarray, kind: int) -> tuple[np.ndarray, np.ndarray]:
    """Exact derivatives d/dx (columns), d/dy (rows) of the interpolant at the integer nodes.

    For every kind the derivative of the 1-D kernel at a node is the central difference
    [-1/2, 0, 1/2]; the other axis takes the node weights (B-spline: [1/6, 4/6, 1/6]).
    Gradients are therefore consistent with the interpolant the current image uses. Mirror
    border without repeating the edge (as OpenCV's BORDER_REFLECT_101); one parallel pass
    computes both (4x faster than two float64 ``cv2.sepFilter2D`` calls).
    """
    c = np.ascontiguousarray(coef, dtype=np.float64)
    w0, w1, w2 = _NODE_WEIGHTS[kind]
    gx = np.empty_like(c)
    gy = np.empty_like(c)
    _gradients(c, float(w0), float(w1), float(w2), gx, gy)
    return gx, gy


@nb.njit(cache=True, inline="always")
def _w_bspline(t):
    """Cubic B-spline weights at fractional offset t (multiplications only: a division per
    weight would dominate the interpolation loop)."""
    t2 = t * t
    t3 = t2 * t
    s = 1.0 - t
    return (s * s * s * _SIXTH, 0.5 * t3 - t2 + _TWO_THIRDS,
            _SIXTH + 0.5 * (t + t2 - t3), t3 * _SIXTH)


@nb.njit(cache=True, inline="always")
def _w_keys(t):
    t2 = t * t
    t3 = t2 * t
    return (-0.5 * t3 + t2 - 0.5 * t, 1.5 * t3 - 2.5 * t2 + 1.0,
            -1.5 * t3 + 2.0 * t2 + 0.5 * t, 0.5 * t3 - 0.5 * t2)


@nb.njit(cache=True, inline="always")
def _cubic_w(tx, ty, kind):
    if kind == BSPLINE3:
        wx0, wx1, wx2, wx3 = _w_bspline(tx)
        wy0, wy1, wy2, wy3 = _w_bspline(ty)
    else:
        wx0, wx1, wx2, wx3 = _w_keys(tx)
        wy0, wy1, wy2, wy3 = _w_keys(ty)
    return wx0, wx1, wx2, wx3, wy0, wy1, wy2, wy3


@nb.njit(cache=True, inline="always")
def _cubic(c0, c1, c2, c3, k, tx, ty, kind):
    """16-tap separable cubic; ``c0..c3`` are the four image rows of the stencil, ``k`` the
    column of its first tap."""
    wx0, wx1, wx2, wx3, wy0, wy1, wy2, wy3 = _cubic_w(tx, ty, kind)
    r0 = wx0 * c0[k] + wx1 * c0[k + 1] + wx2 * c0[k + 2] + wx3 * c0[k + 3]
    r1 = wx0 * c1[k] + wx1 * c1[k + 1] + wx2 * c1[k + 2] + wx3 * c1[k + 3]
    r2 = wx0 * c2[k] + wx1 * c2[k + 1] + wx2 * c2[k + 2] + wx3 * c2[k + 3]
    r3 = wx0 * c3[k] + wx1 * c3[k + 1] + wx2 * c3[k + 2] + wx3 * c3[k + 3]
    return wy0 * r0 + wy1 * r1 + wy2 * r2 + wy3 * r3


@nb.njit(cache=True, inline="always")
def _linear(c0, c1, k, tx, ty):
    """Bilinear; ``c0, c1`` the two image rows, ``k`` the column of the first tap."""
    r0 = c0[k] * (1.0 - tx) + c0[k + 1] * tx
    r1 = c1[k] * (1.0 - tx) + c1[k + 1] * tx
    return r0 * (1.0 - ty) + r1 * ty


@nb.njit(cache=True, inline="always")
def _regular_bspline(c0, c1, c2, c3, px, py, g, m, fx0, fy0):
    bad = 0
    for k in range(m):
        tx = px[k] - (fx0 + k)
        ty = py[k] - fy0
        bad |= (tx < 0.0) | (tx >= 1.0) | (ty < 0.0) | (ty >= 1.0)
        g[k] = _cubic(c0, c1, c2, c3, k, tx, ty, BSPLINE3)
    return bad == 0


@nb.njit(cache=True, inline="always")
def _regular_keys(c0, c1, c2, c3, px, py, g, m, fx0, fy0):
    bad = 0
    for k in range(m):
        tx = px[k] - (fx0 + k)
        ty = py[k] - fy0
        bad |= (tx < 0.0) | (tx >= 1.0) | (ty < 0.0) | (ty >= 1.0)
        g[k] = _cubic(c0, c1, c2, c3, k, tx, ty, BICUBIC)
    return bad == 0


@nb.njit(cache=True, inline="always")
def _regular_linear(c0, c1, px, py, g, m, fx0, fy0):
    bad = 0
    for k in range(m):
        tx = px[k] - (fx0 + k)
        ty = py[k] - fy0
        bad |= (tx < 0.0) | (tx >= 1.0) | (ty < 0.0) | (ty >= 1.0)
        g[k] = _linear(c0, c1, k, tx, ty)
    return bad == 0


@nb.njit(cache=True)
def _row_general(c, px, py, m, kind, g):
    """Any positions: each pixel with its own stencil (:func:`_cubic` / :func:`_linear` on the
    four or two image rows under it), so the values are bitwise those of every other path.

    The path for rows that cross more than one pixel boundary (subsets under rotation or
    stretch of a few per cent and more): there the stencil changes every few pixels, and a
    per-pixel stencil is about twice as fast as splitting the row into contiguous runs
    (30 vs 62 ns per pixel at a gradient of 0.2 on random subsets, one thread)."""
    for k in range(m):
        fx = np.floor(px[k])
        fy = np.floor(py[k])
        iy = int(fy)
        ix = int(fx)
        if kind == BILINEAR:
            g[k] = _linear(c[iy], c[iy + 1], ix, px[k] - fx, py[k] - fy)
        else:
            g[k] = _cubic(c[iy - 1], c[iy], c[iy + 1], c[iy + 2], ix - 1, px[k] - fx,
                          py[k] - fy, kind)


@nb.njit(cache=True)
def interp_block(c, px, py, nrows, m, kind, g):
    """Interpolant of the 2-D coefficient array ``c`` at ``nrows`` rows of ``m`` positions
    (``px, py`` row-major, x = column, y = row) into ``g`` (same layout).

    The hot loop of IC-GN (one call per warped subset). A subset row under a warp with small
    gradients covers consecutive columns of one image row: it is evaluated with contiguous
    loads of the four stencil rows (vectorised across the row). A B-spline row whose stencil
    moves by at most one column and one row along it takes the 5 x 5 one-step pass
    (:func:`_one_step_bspline`), one whose stencil moves by two or three rows a 6 x 5 or
    7 x 5 band pass (:func:`_band_bspline`); any other row is evaluated pixel by pixel
    (:func:`_row_general`). Every path evaluates the same expression per pixel (the
    fractional offset is ``x - floor(x)`` either way), so the value at a position does not
    depend on the path. No ``fastmath``: the same position gives bitwise the same value in
    every context (the reference node values come from here too, so zero motion gives
    exactly zero). No bounds check: the caller keeps every position inside
    ``1 <= x < cols - 2``, ``1 <= y < rows - 2``.
    """
    if kind == BSPLINE3:
        _block_bspline(c, px, py, nrows, m, g)
    elif kind == BICUBIC:
        _block_keys(c, px, py, nrows, m, g)
    else:
        _block_linear(c, px, py, nrows, m, g)


@nb.njit(cache=True)
def _block_bspline(c, px, py, nrows, m, g):
    """:func:`interp_block` for the B-spline: each row goes to the one pass its extent
    (:func:`_row_extent`, read from its two ends) calls for. Trying the passes in turn until
    one accepted the row cost more than the per-pixel pass itself on steep rows: each refused
    attempt is a call that is handed its own views of the row, and a view handed to a call
    keeps its reference counting (atomic updates in numba's runtime), which the compiler
    drops only for views used inside this function. So the views are made in the branch
    that uses them: the contiguous pass is inlined and its views cost nothing."""
    for j in range(nrows):
        o = j * m
        x0, y0, kx, ky = _row_extent(px, py, o, m)
        if kx == 0.0 and ky == 0.0:
            iy = int(y0)
            ix = int(x0)
            if _regular_bspline(c[iy - 1, ix - 1:ix + m + 2], c[iy, ix - 1:ix + m + 2],
                                c[iy + 1, ix - 1:ix + m + 2], c[iy + 2, ix - 1:ix + m + 2],
                                px[o:o + m], py[o:o + m], g[o:o + m], m, x0, y0):
                continue
        elif kx <= 1.0 and ky <= 1.0:
            if _one_step_bspline(c, px[o:o + m], py[o:o + m], m, g[o:o + m]):
                continue
        elif kx <= 1.0 and ky <= BAND_ROWS:
            if _band_bspline(c, px[o:o + m], py[o:o + m], m, g[o:o + m]):
                continue
        _row_general(c, px[o:o + m], py[o:o + m], m, BSPLINE3, g[o:o + m])


@nb.njit(cache=True, inline="always")
def _pad5(w0, w1, w2, w3, e):
    """Four tap weights placed at offset e (0 or 1) among five; B-spline weights are >= 0,
    so the zero-weight products are exact zeros and every sum equals the four-tap one."""
    f = 1.0 - e
    return f * w0, f * w1 + e * w0, f * w2 + e * w1, f * w3 + e * w2, e * w3


@nb.njit(cache=True, inline="always")
def _row_extent(pr, qr, o, m):
    """Band origin of the row of m positions that starts at index o: the lowest stencil column
    net of the pixel step (x0) and the lowest stencil row (y0) among its two ends, and how
    many columns (kx) and rows (ky) the stencil moves along it (exact for affine rows; the
    pixel passes check every pixel)."""
    e = m - 1
    ax = np.floor(pr[o])
    bx = np.floor(pr[o + e]) - e
    ay = np.floor(qr[o])
    by = np.floor(qr[o + e])
    x0 = min(ax, bx)
    y0 = min(ay, by)
    return x0, y0, max(ax, bx) - x0, max(ay, by) - y0


@nb.njit(cache=True)
def _one_step_bspline(c, pr, qr, m, gr):
    """A row whose stencil moves by at most one column (beyond its own pixel step) and one
    row along it - one pixel-boundary crossing each way, the common case for subsets with
    small rotation or stretch: every pixel is evaluated with a 5 x 5 stencil in which its
    own 4 x 4 weights sit at its offset and the rest are zero, in one vectorised pass. The
    sums are those of the 4 x 4 path term by term (leading and trailing zero terms are exact),
    so the values are bitwise those of :func:`_row_general`. False (nothing written) if the row
    needs more than one step, or the 5 x 5 stencil would leave the array."""
    rows, cols = c.shape
    x0, y0, kx, ky = _row_extent(pr, qr, 0, m)
    if kx > 1.0 or ky > 1.0:
        return False
    iy = int(y0)
    ix = int(x0)
    if iy < 1 or iy + 3 > rows - 1 or ix < 1 or ix + m + 2 > cols - 1:
        return False
    c0 = c[iy - 1, ix - 1:ix + m + 3]
    c1 = c[iy, ix - 1:ix + m + 3]
    c2 = c[iy + 1, ix - 1:ix + m + 3]
    c3 = c[iy + 2, ix - 1:ix + m + 3]
    c4 = c[iy + 3, ix - 1:ix + m + 3]
    bad = 0
    for k in range(m):
        fx = np.floor(pr[k])
        fy = np.floor(qr[k])
        ex = fx - (x0 + k)
        ey = fy - y0
        bad |= (ex < 0.0) | (ex > 1.0) | (ey < 0.0) | (ey > 1.0)
        wx0, wx1, wx2, wx3 = _w_bspline(pr[k] - fx)
        wy0, wy1, wy2, wy3 = _w_bspline(qr[k] - fy)
        X0, X1, X2, X3, X4 = _pad5(wx0, wx1, wx2, wx3, ex)
        Y0, Y1, Y2, Y3, Y4 = _pad5(wy0, wy1, wy2, wy3, ey)
        r0 = X0 * c0[k] + X1 * c0[k + 1] + X2 * c0[k + 2] + X3 * c0[k + 3] + X4 * c0[k + 4]
        r1 = X0 * c1[k] + X1 * c1[k + 1] + X2 * c1[k + 2] + X3 * c1[k + 3] + X4 * c1[k + 4]
        r2 = X0 * c2[k] + X1 * c2[k + 1] + X2 * c2[k + 2] + X3 * c2[k + 3] + X4 * c2[k + 4]
        r3 = X0 * c3[k] + X1 * c3[k + 1] + X2 * c3[k + 2] + X3 * c3[k + 3] + X4 * c3[k + 4]
        r4 = X0 * c4[k] + X1 * c4[k + 1] + X2 * c4[k + 2] + X3 * c4[k + 3] + X4 * c4[k + 4]
        gr[k] = Y0 * r0 + Y1 * r1 + Y2 * r2 + Y3 * r3 + Y4 * r4
    return bad == 0


@nb.njit(cache=True, inline="always")
def _pad6(w0, w1, w2, w3, e):
    """:func:`_pad5` among six taps, offset e in 0..2 (exact selections)."""
    return (w0 if e == 0.0 else 0.0, w1 if e == 0.0 else (w0 if e == 1.0 else 0.0),
            w2 if e == 0.0 else (w1 if e == 1.0 else w0),
            w3 if e == 0.0 else (w2 if e == 1.0 else w1),
            0.0 if e == 0.0 else (w3 if e == 1.0 else w2), w3 if e == 2.0 else 0.0)


@nb.njit(cache=True, inline="always")
def _pad7(w0, w1, w2, w3, e):
    """:func:`_pad5` among seven taps, offset e in 0..3 (exact selections)."""
    return (w0 if e == 0.0 else 0.0, w1 if e == 0.0 else (w0 if e == 1.0 else 0.0),
            w2 if e == 0.0 else (w1 if e == 1.0 else (w0 if e == 2.0 else 0.0)),
            w3 if e == 0.0 else (w2 if e == 1.0 else (w1 if e == 2.0 else w0)),
            0.0 if e == 0.0 else (w3 if e == 1.0 else (w2 if e == 2.0 else w1)),
            0.0 if e <= 1.0 else (w3 if e == 2.0 else w2), w3 if e == 3.0 else 0.0)


@nb.njit(cache=True, inline="always")
def _tap5(r, k, x0, x1, x2, x3, x4):
    """Five-tap row sum at column k, left to right (leading/trailing zero weights exact)."""
    return x0 * r[k] + x1 * r[k + 1] + x2 * r[k + 2] + x3 * r[k + 3] + x4 * r[k + 4]


@nb.njit(cache=True, inline="always")
def _band_pixel(pr, qr, k, x0, y0):
    """Pixel k of a band row: its stencil offsets (ex, ey) from the band origin (x0 + k, y0),
    its five padded column weights and its four row weights."""
    fx = np.floor(pr[k])
    fy = np.floor(qr[k])
    ex = fx - (x0 + k)
    wx0, wx1, wx2, wx3 = _w_bspline(pr[k] - fx)
    wy0, wy1, wy2, wy3 = _w_bspline(qr[k] - fy)
    X0, X1, X2, X3, X4 = _pad5(wx0, wx1, wx2, wx3, ex)
    return ex, fy - y0, X0, X1, X2, X3, X4, wy0, wy1, wy2, wy3


@nb.njit(cache=True, inline="always")
def _band6(c0, c1, c2, c3, c4, c5, pr, qr, m, gr, x0, y0):
    bad = 0
    for k in range(m):
        ex, ey, X0, X1, X2, X3, X4, wy0, wy1, wy2, wy3 = _band_pixel(pr, qr, k, x0, y0)
        bad |= (ex < 0.0) | (ex > 1.0) | (ey < 0.0) | (ey > 2.0)
        Y0, Y1, Y2, Y3, Y4, Y5 = _pad6(wy0, wy1, wy2, wy3, ey)
        gr[k] = (Y0 * _tap5(c0, k, X0, X1, X2, X3, X4) + Y1 * _tap5(c1, k, X0, X1, X2, X3, X4)
                 + Y2 * _tap5(c2, k, X0, X1, X2, X3, X4) + Y3 * _tap5(c3, k, X0, X1, X2, X3, X4)
                 + Y4 * _tap5(c4, k, X0, X1, X2, X3, X4) + Y5 * _tap5(c5, k, X0, X1, X2, X3, X4))
    return bad == 0


@nb.njit(cache=True, inline="always")
def _band7(c0, c1, c2, c3, c4, c5, c6, pr, qr, m, gr, x0, y0):
    bad = 0
    for k in range(m):
        ex, ey, X0, X1, X2, X3, X4, wy0, wy1, wy2, wy3 = _band_pixel(pr, qr, k, x0, y0)
        bad |= (ex < 0.0) | (ex > 1.0) | (ey < 0.0) | (ey > 3.0)
        Y0, Y1, Y2, Y3, Y4, Y5, Y6 = _pad7(wy0, wy1, wy2, wy3, ey)
        gr[k] = (Y0 * _tap5(c0, k, X0, X1, X2, X3, X4) + Y1 * _tap5(c1, k, X0, X1, X2, X3, X4)
                 + Y2 * _tap5(c2, k, X0, X1, X2, X3, X4) + Y3 * _tap5(c3, k, X0, X1, X2, X3, X4)
                 + Y4 * _tap5(c4, k, X0, X1, X2, X3, X4) + Y5 * _tap5(c5, k, X0, X1, X2, X3, X4)
                 + Y6 * _tap5(c6, k, X0, X1, X2, X3, X4))
    return bad == 0


@nb.njit(cache=True)
def _band_bspline(c, pr, qr, m, gr):
    """A row whose stencil moves by at most one column (beyond its own pixel step) and by
    two or three rows (at most ``BAND_ROWS``) along it - rotation or shear of ~4-12 %, beyond
    :func:`_one_step_bspline`: every pixel is evaluated with a (4 + ky) x 5 stencil (ky rows
    crossed) in which its own 4 x 4 weights sit at its offset and the rest are zero, in one
    vectorised pass over contiguous stencil rows. The nonzero products are summed in the
    4 x 4 order and the leading and trailing zero terms are exact, so the values are bitwise
    those of :func:`_row_general`. False (nothing usable written) if the row needs more,
    or the band would leave the array."""
    rows, cols = c.shape
    x0, y0, kx, ky = _row_extent(pr, qr, 0, m)
    if kx > 1.0 or ky > BAND_ROWS:
        return False
    iy = int(y0)
    ix = int(x0)
    if ky <= 1.0 or iy < 1 or iy + 2 + int(ky) > rows - 1 or ix < 1 or ix + m + 2 > cols - 1:
        return False
    s = slice(ix - 1, ix + m + 3)
    if ky <= 2.0:
        return _band6(c[iy - 1, s], c[iy, s], c[iy + 1, s], c[iy + 2, s], c[iy + 3, s],
                      c[iy + 4, s], pr, qr, m, gr, x0, y0)
    return _band7(c[iy - 1, s], c[iy, s], c[iy + 1, s], c[iy + 2, s], c[iy + 3, s],
                  c[iy + 4, s], c[iy + 5, s], pr, qr, m, gr, x0, y0)


@nb.njit(cache=True)
def _block_keys(c, px, py, nrows, m, g):
    e = m - 1
    for j in range(nrows):
        o = j * m
        fx0 = np.floor(px[o])
        fy0 = np.floor(py[o])
        if np.floor(px[o + e]) == fx0 + e and np.floor(py[o + e]) == fy0:
            iy = int(fy0)
            ix = int(fx0)
            if _regular_keys(c[iy - 1, ix - 1:ix + m + 2], c[iy, ix - 1:ix + m + 2],
                             c[iy + 1, ix - 1:ix + m + 2], c[iy + 2, ix - 1:ix + m + 2],
                             px[o:o + m], py[o:o + m], g[o:o + m], m, fx0, fy0):
                continue
        _row_general(c, px[o:o + m], py[o:o + m], m, BICUBIC, g[o:o + m])


@nb.njit(cache=True)
def _block_linear(c, px, py, nrows, m, g):
    e = m - 1
    for j in range(nrows):
        o = j * m
        fx0 = np.floor(px[o])
        fy0 = np.floor(py[o])
        if np.floor(px[o + e]) == fx0 + e and np.floor(py[o + e]) == fy0:
            iy = int(fy0)
            ix = int(fx0)
            if _regular_linear(c[iy, ix:ix + m + 1], c[iy + 1, ix:ix + m + 1], px[o:o + m],
                               py[o:o + m], g[o:o + m], m, fx0, fy0):
                continue
        _row_general(c, px[o:o + m], py[o:o + m], m, BILINEAR, g[o:o + m])


@nb.njit(cache=True)
def interp_row(c, px, py, m, kind, g):
    """:func:`interp_block` for one row of ``m`` positions. The counts and the kind are passed
    as plain int64: a constant argument would be typed as a literal, and numba would compile
    another specialisation of the whole interpolation for it (22 s of a first run's compile
    on a slow day), where this one is the IC-GN kernel's own."""
    interp_block(c, px, py, np.int64(1), np.int64(m), np.int64(kind), g)


@nb.njit(cache=True, parallel=True)
def _evaluate(c, xs, ys, kind, out):
    rows, cols = c.shape
    for i in nb.prange(xs.size):
        x = xs[i:i + 1]
        y = ys[i:i + 1]
        if 1.0 <= x[0] < cols - 2 and 1.0 <= y[0] < rows - 2:
            interp_row(c, x, y, 1, kind, out[i:i + 1])
        else:
            out[i] = np.nan


def evaluate(coef: np.ndarray, x: np.ndarray, y: np.ndarray, kind: int) -> np.ndarray:
    """Interpolant at arbitrary points by the kernel's own routine (NaN outside the valid
    domain); for tests and tools. ``coef`` is 2-D."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    out = np.empty(x.size)
    _evaluate(np.ascontiguousarray(coef, dtype=np.float64), x.ravel(), y.ravel(), kind, out)
    return out.reshape(x.shape)


@nb.njit(cache=True, parallel=True)
def _nodes(c, kind, out):
    rows, cols = c.shape
    m = cols - 3
    for y in nb.prange(1, rows - 2):
        px = np.arange(1, cols - 2).astype(np.float64)
        py = np.full(m, float(y))
        interp_block(c, px, py, np.int64(1), m, kind, out[y, 1:cols - 2])  # see interp_row


def node_values(coef: np.ndarray, kind: int, h: int) -> np.ndarray:
    """The interpolant at every interior integer node, computed by :func:`interp_block` itself.

    The reference subset intensities come from here, so that an unchanged image interpolated
    at the same positions is bitwise equal (exact zero for zero motion). NaN on the 1-2 px
    border where the 4x4 stencil does not fit, and everywhere if the image is smaller than
    one subset of half size ``h``.
    """
    rows, cols = coef.shape
    out = np.full(coef.shape, np.nan)
    if rows - 3 >= 2 * h + 1 and cols - 3 >= 2 * h + 1:
        _nodes(np.ascontiguousarray(coef, dtype=np.float64), kind, out)
    return out
