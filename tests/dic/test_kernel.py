"""The split IC-GN kernel: row interpolation paths, per-reference subset data, reuse."""
import numpy as np
import pytest

from vppdic.dic import Correlator, correlate, icgn, interp
from vppdic.testing import dic_images as T
from vppdic.status import Status


@pytest.fixture(scope="module")
def coef():
    return interp.coefficients(T.render((64, 96), seed=4), interp.BSPLINE3)


def _scalar(c, px, py, kind):
    """Reference in plain Python floats (IEEE double, no fused multiply-add): the separable
    stencil sum of each position, term by term in the kernel's order."""
    out = np.empty(px.size)
    w = interp._w_bspline.py_func if kind == interp.BSPLINE3 else interp._w_keys.py_func
    for k in range(px.size):
        x, y = float(px[k]), float(py[k])
        ix, iy = int(np.floor(x)), int(np.floor(y))
        tx, ty = x - ix, y - iy
        if kind == interp.BILINEAR:
            r0 = float(c[iy, ix]) * (1.0 - tx) + float(c[iy, ix + 1]) * tx
            r1 = float(c[iy + 1, ix]) * (1.0 - tx) + float(c[iy + 1, ix + 1]) * tx
            out[k] = r0 * (1.0 - ty) + r1 * ty
            continue
        wx, wy = w(tx), w(ty)
        rows = []
        for j in range(4):
            r = wx[0] * float(c[iy - 1 + j, ix - 1])
            for i in range(1, 4):
                r = r + wx[i] * float(c[iy - 1 + j, ix - 1 + i])
            rows.append(r)
        v = wy[0] * rows[0]
        for j in range(1, 4):
            v = v + wy[j] * rows[j]
        out[k] = v
    return out


@pytest.mark.parametrize("kind", [interp.BSPLINE3, interp.BICUBIC, interp.BILINEAR])
@pytest.mark.parametrize("ux, vx", [(0.0, 0.0), (0.013, -0.021), (-0.04, 0.03), (0.6, 0.2)])
def test_row_paths_bitwise_equal(coef, kind, ux, vx):
    """Contiguous, segmented and general rows give bitwise the values of the per-pixel
    evaluation (the path taken never changes a number)."""
    dx = np.arange(-12, 13, dtype=np.float64)
    for x0, y0 in [(40.0, 30.0), (40.37, 30.99), (39.999, 31.5), (41.5, 29.0001)]:
        px = x0 + (1.0 + ux) * dx
        py = y0 + vx * dx
        got = np.empty(px.size)
        interp.interp_row(coef, px, py, px.size, kind, got)
        assert np.array_equal(got, _scalar(coef, px, py, kind))


def test_one_step_rows_bitwise_equal_to_per_pixel():
    """Rows that cross one pixel boundary each way (small rotation and stretch) take the
    5 x 5 one-step path: bitwise the values of the per-pixel evaluation, for 2000 random
    affine rows."""
    rng = np.random.default_rng(0)
    c = interp.coefficients(T.render((200, 200), seed=8), interp.BSPLINE3)
    dx = np.arange(-12, 13, dtype=np.float64)
    taken = 0
    for _ in range(2000):
        x0, y0 = rng.uniform(20, 170, 2)
        px = x0 + (1.0 + rng.uniform(-0.03, 0.03)) * dx
        py = y0 + rng.uniform(-0.04, 0.04) * dx
        row, one = np.empty(25), np.empty(25)
        interp._row_general(c, px, py, 25, interp.BSPLINE3, row)
        if interp._one_step_bspline(c, px, py, 25, one):
            taken += 1
            assert np.array_equal(one, row)
        assert np.array_equal(row, _scalar(c, px, py, interp.BSPLINE3))
    assert taken > 1000


def test_band_rows_bitwise_equal_to_per_pixel():
    """Rows whose stencil moves by two or three rows (rotation of ~4-12 %) take the 6 x 5 /
    7 x 5 band pass: bitwise the values of the per-pixel evaluation, for 3000 random affine
    rows, and the whole-row entry point agrees with both."""
    rng = np.random.default_rng(1)
    c = interp.coefficients(T.render((200, 200), seed=9), interp.BSPLINE3)
    dx = np.arange(-12, 13, dtype=np.float64)
    taken = {2: 0, 3: 0}
    for _ in range(3000):
        x0, y0 = rng.uniform(20, 170, 2)
        px = x0 + (1.0 + rng.uniform(-0.03, 0.03)) * dx
        py = y0 + rng.choice([-1.0, 1.0]) * rng.uniform(0.04, 0.13) * dx
        row, band, block = np.empty(25), np.empty(25), np.empty(25)
        interp._row_general(c, px, py, 25, interp.BSPLINE3, row)
        if interp._band_bspline(c, px, py, 25, band):
            taken[int(np.floor(py).max() - np.floor(py).min())] += 1
            assert np.array_equal(band, row)
        interp.interp_row(c, px, py, 25, interp.BSPLINE3, block)
        assert np.array_equal(block, row)
        assert np.array_equal(row, _scalar(c, px, py, interp.BSPLINE3))
    assert taken[2] > 500 and taken[3] > 500, taken


def test_subset_rows_of_every_kind_go_to_a_pass_that_gives_the_per_pixel_values():
    """A whole warped subset through the kernel's block entry point, rows of every kind mixed:
    contiguous, one crossing, two or three (band), steeper, stretched by two columns, a
    quadratic row whose ends look contiguous but whose middle crosses a pixel row, one whose
    ends look like one crossing but whose middle dips below both, and rows against the edges
    (one where the band's padding would leave the array). Each row is sent to one
    pass by its extent; the values are bitwise the per-pixel evaluation either way."""
    c = interp.coefficients(T.render((80, 120), seed=5), interp.BSPLINE3)
    dx = np.arange(-12, 13, dtype=np.float64)
    rows = [(40.3 + dx, 30.4 + 0 * dx), (40.3 + 1.02 * dx, 30.9 + 0.03 * dx),
            (40.3 + dx, 30.5 + 0.1 * dx), (40.3 + dx, 30.5 - 0.12 * dx),
            (40.3 + dx, 30.5 + 0.3 * dx), (40.3 + 1.09 * dx, 30.5 + 0.02 * dx),
            (40.3 + dx, 30.5 + 0.004 * dx * dx), (40.3 + dx, 30.02 + 0.04 * dx + 0.008 * dx * dx),
            (13.1 + dx, 30.4 + 0.03 * dx),
            (105.6 + dx, 30.4 + 0.1 * dx), (40.3 + dx, 2.2 + 0.04 * dx),
            (40.3 + dx, 76.7 - 0.05 * dx)]
    px = np.concatenate([r[0] for r in rows])
    py = np.concatenate([r[1] for r in rows])
    got = np.full(px.size, np.nan)
    interp.interp_block(c, px, py, np.int64(len(rows)), np.int64(25), np.int64(interp.BSPLINE3),
                        got)
    assert np.array_equal(got, _scalar(c, px, py, interp.BSPLINE3))


def test_band_pass_refuses_rows_it_cannot_take():
    """Four rows crossed, two columns crossed, or a band whose padding column would leave
    the array (last pixel at the right edge of the valid domain): the band pass declines
    (the row goes pixel by pixel); a row it can take gives the per-pixel values."""
    c = interp.coefficients(T.render((60, 60), seed=3), interp.BSPLINE3)
    dx = np.arange(-12, 13, dtype=np.float64)
    out = np.empty(25)
    assert not interp._band_bspline(c, 30.2 + dx, 30.4 + 0.17 * dx, 25, out)  # 4 rows
    assert not interp._band_bspline(c, 30.2 + 1.09 * dx, 30.4 + 0.1 * dx, 25, out)  # 2 columns
    assert not interp._band_bspline(c, 45.5 + dx, 30.4 + 0.1 * dx, 25, out)  # right edge
    interp.interp_row(c, 45.5 + dx, 30.4 + 0.1 * dx, 25, interp.BSPLINE3, out)
    assert np.array_equal(out, _scalar(c, 45.5 + dx, 30.4 + 0.1 * dx, interp.BSPLINE3))
    px, py = 30.2 + dx, 30.4 + 0.1 * dx
    assert interp._band_bspline(c, px, py, 25, out)
    assert np.array_equal(out, _scalar(c, px, py, interp.BSPLINE3))


def test_reference_hessian_is_sd_transpose_sd(coef):
    """Hessian from row moments equals sum sd sd^T with sd = (f_x, f_x dx, f_x dy, f_y, ...)."""
    nodes = interp.node_values(coef, interp.BSPLINE3, 12)
    fx, fy = interp.node_gradients(coef, interp.BSPLINE3)
    xs = np.array([40, 47], dtype=np.int64)
    ys = np.array([30, 33], dtype=np.int64)
    n = xs.size
    fm, df = np.empty(n), np.empty(n)
    chol = np.zeros((n, 6, 6))
    st = np.zeros(n, np.uint8)
    hs = np.array([12, 7], dtype=np.int64)  # the second subset shrunk to 15 px
    icgn.prepare_reference(np.arange(n), xs, ys, hs, nodes, fx, fy, 1, 1e-6, fm, df, chol, st,
                           *icgn.no_shared_rows(n, 1))
    assert np.all(st == Status.OK)
    for s in range(n):
        h = hs[s]
        dy, dx = np.mgrid[-h:h + 1, -h:h + 1].astype(float)
        win = (slice(ys[s] - h, ys[s] + h + 1), slice(xs[s] - h, xs[s] + h + 1))
        gx, gy = fx[win], fy[win]
        sd = np.stack([gx, gx * dx, gx * dy, gy, gy * dx, gy * dy]).reshape(6, -1)
        H = sd @ sd.T
        L = np.tril(chol[s])
        assert np.allclose(L @ L.T, H, rtol=1e-12, atol=1e-12 * np.abs(H).max())
        f = nodes[win]
        assert fm[s] == pytest.approx(f.mean(), rel=1e-14)
        assert df[s] == pytest.approx(np.sqrt(((f - f.mean()) ** 2).sum()), rel=1e-12)


@pytest.mark.parametrize("deg", [1, 2])
def test_shared_row_sums_give_the_per_subset_hessian(coef, deg):
    """Hessians from the row sums shared by a grid (icgn.row_moments) equal those each subset
    sums itself, to rounding, and the means and norms are bitwise the same."""
    nodes = interp.node_values(coef, interp.BSPLINE3, 12)
    fx, fy = interp.node_gradients(coef, interp.BSPLINE3)
    gx = np.array([20, 28, 36, 44], dtype=np.int64)
    gy = np.array([18, 26, 34], dtype=np.int64)
    yy, xx = np.meshgrid(gy, gx, indexing="ij")
    xs, ys = xx.ravel().copy(), yy.ravel().copy()
    n = xs.size
    hs = np.full(n, 12, np.int64)
    hs[5] = 7  # a shrunk subset takes the per-subset path in both runs
    npar = 2 * icgn.n_basis(deg)
    runs = []
    for shared in (False, True):
        fm, df = np.empty(n), np.empty(n)
        chol = np.zeros((n, npar, npar))
        st = np.zeros(n, np.uint8)
        if shared:
            y0, y1 = int(gy.min()) - 12, int(gy.max()) + 13
            extra = (np.arange(n, dtype=np.int64) % gx.size,
                     icgn.row_moments(fx, fy, y0, y1, gx, 12, deg), y0, 12)
        else:
            extra = icgn.no_shared_rows(n, deg)
        icgn.prepare_reference(np.arange(n), xs, ys, hs, nodes, fx, fy, deg, 1e-6, fm, df,
                               chol, st, *extra)
        runs.append((fm, df, chol, st))
    (fm0, df0, c0, s0), (fm1, df1, c1, s1) = runs
    assert np.all(s0 == Status.OK) and np.array_equal(s0, s1)
    assert np.array_equal(fm0, fm1) and np.array_equal(df0, df1)
    assert np.allclose(c1, c0, rtol=0, atol=1e-13 * np.abs(c0).max())


def test_seed_score_is_the_subset_sum_of_the_squared_gradient():
    """The texture score read from the Cholesky factors equals sum |grad f|^2 over the subset."""
    c = Correlator(T.render((200, 300), seed=4))
    use = (c.hs == c.h) & (c.refdata[8] == Status.OK)
    e = c.ref.gx ** 2 + c.ref.gy ** 2
    for s in np.flatnonzero(use)[::37]:
        x, y = c.xs[s], c.ys[s]
        want = e[y - c.h:y + c.h + 1, x - c.h:x + c.h + 1].sum()
        assert c.score[s] == pytest.approx(want, rel=1e-12)
    assert np.all(c.score[~use] == 0)


def test_correlator_reused_over_frames_equals_fresh_calls():
    """One prepared reference serves every frame: identical to a fresh correlate per frame."""
    shape = (120, 160)
    ref = T.render(shape, seed=6)
    roi = {"x_min_px": 20, "x_max_px": 139, "y_min_px": 20, "y_max_px": 99}
    c = Correlator(ref, roi=roi)
    for field in (T.translation(0.4, -0.2), T.affine(1.2, 2e-3, 0.0, 0.3, 0.0, -1e-3, 80, 60)):
        cur = T.render(shape, field, seed=6)
        a = c.to_dataset(c.run(cur))
        b = correlate(ref, cur, roi=roi)
        for name in ("u", "v", "ux", "vy", "zncc", "status", "iterations"):
            assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name


def test_result_independent_of_thread_count():
    """Propagation regions are fixed, not one per thread: 1 and 2 threads agree bitwise."""
    shape = (120, 160)
    ref = T.render(shape, seed=8)
    cur = T.render(shape, T.affine(0.7, 1e-3, 0.0, -0.4, 0.0, 5e-4, 80, 60), seed=8)
    a = correlate(ref, cur, threads=1)
    b = correlate(ref, cur, threads=2)
    for name in ("u", "v", "ux", "vy", "zncc", "status", "iterations"):
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name
