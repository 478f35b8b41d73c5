"""Warm-start predictions from solved neighbours (vppdic.dic.warmstart) and the
far-from-neighbours check (vppdic.dic.checks): closed-form fields and a plain-Python
statement of each rule."""
import math

import numpy as np
import pytest

from vppdic.dic import checks, warmstart
from vppdic.status import Status

OK = int(Status.OK)
STEP = 8


def _grid(ny, nx):
    iy, ix = np.divmod(np.arange(ny * nx), nx)
    return (20 + STEP * ix).astype(np.int64), (30 + STEP * iy).astype(np.int64)


def _quadratic(xs, ys, width):
    """Exact kernel-layout warps of u = 0.3 + 2e-3 x - 1e-3 y + 4e-5 x^2 - 3e-5 x y + 2e-5 y^2
    and v = -0.2 + 1e-3 x + 3e-3 y - 2e-5 x^2 + 5e-5 x y + 1e-5 y^2 at (xs, ys)."""
    x, y = xs.astype(float), ys.astype(float)
    out = np.zeros((x.size, width))
    nbo = width // 2
    for o, (c0, c1, c2, a, b, c) in ((0, (0.3, 2e-3, -1e-3, 4e-5, -3e-5, 2e-5)),
                                     (nbo, (-0.2, 1e-3, 3e-3, -2e-5, 5e-5, 1e-5))):
        out[:, o] = c0 + c1 * x + c2 * y + a * x * x + b * x * y + c * y * y
        out[:, o + 1] = c1 + 2 * a * x + b * y
        out[:, o + 2] = c2 + b * x + 2 * c * y
        if width == 12:
            out[:, o + 3:o + 6] = (2 * a, b, 2 * c)
    return out


def _run(pts, solved, stride, ny, nx, xs, ys, p, zn, st, p0):
    p0 = p0.copy()
    warmstart.neighbour_guesses(pts.astype(np.int64), solved, stride, nx, ny, xs, ys, STEP,
                                p, zn, st, 1.0, p0)
    return p0


@pytest.mark.parametrize("width", [6, 12])
def test_hermite_midpoint_is_exact_for_a_quadratic_field(width):
    ny, nx = 9, 11
    xs, ys = _grid(ny, nx)
    iy, ix = np.divmod(np.arange(ny * nx), nx)
    exact = _quadratic(xs, ys, width)
    solved = (iy % 2 == 0) & (ix % 2 == 0)
    p = np.where(solved[:, None], exact, np.nan)
    zn = np.full(ny * nx, 0.99)
    st = np.where(solved, OK, int(Status.NOT_CONVERGED)).astype(np.uint8)
    # every unsolved point strictly inside has a horizontal, vertical or diagonal pair
    inner = ~solved & (iy > 0) & (iy < ny - 1) & (ix > 0) & (ix < nx - 1)
    pts = np.flatnonzero(inner)
    got = _run(pts, solved, 1, ny, nx, xs, ys, p, zn, st, np.zeros((pts.size, width)))
    nbo = width // 2
    for o in (0, nbo):
        np.testing.assert_allclose(got[:, o], exact[pts, o], rtol=0, atol=1e-12)  # px
        np.testing.assert_allclose(got[:, o + 1:o + 3], exact[pts, o + 1:o + 3], rtol=0,
                                   atol=1e-15)


def test_best_neighbour_recentres_an_affine_field_and_wins_on_zncc():
    ny, nx = 5, 5
    xs, ys = _grid(ny, nx)
    affine = np.array([0.7, 0.01, -0.02, -0.4, 0.03, 0.005])
    field = np.empty((ny * nx, 6))
    dx, dy = xs - 0.0, ys - 0.0
    field[:] = affine
    field[:, 0] = affine[0] + affine[1] * dx + affine[2] * dy
    field[:, 3] = affine[3] + affine[4] * dx + affine[5] * dy
    q = 2 * nx + 2
    good, wrong = 1 * nx + 2, 2 * nx + 3  # above (no partner below) and right (none left)
    p = np.full((ny * nx, 6), np.nan)
    p[good] = field[good]
    p[wrong] = field[wrong] + [5.0, 0, 0, 5.0, 0, 0]
    solved = np.zeros(ny * nx, bool)
    solved[[good, wrong]] = True
    st = np.where(solved, OK, int(Status.NOT_CONVERGED)).astype(np.uint8)
    zn = np.full(ny * nx, np.nan)
    zn[good], zn[wrong] = 0.995, 0.990
    got = _run(np.array([q]), solved, 1, ny, nx, xs, ys, p, zn, st, np.zeros((1, 6)))
    np.testing.assert_allclose(got[0], field[q], rtol=0, atol=1e-13)
    zn[wrong] = 0.999  # now the wrong one is the more reliable proposer
    got = _run(np.array([q]), solved, 1, ny, nx, xs, ys, p, zn, st, np.zeros((1, 6)))
    np.testing.assert_allclose(got[0, [0, 3]], field[q, [0, 3]] + 5.0, rtol=0, atol=1e-13)


def test_a_disagreeing_pair_is_not_used_and_no_neighbour_keeps_the_prior():
    ny, nx = 3, 5
    xs, ys = _grid(ny, nx)
    q, a, b = 7, 6, 8  # horizontal pair around the centre
    p = np.full((ny * nx, 6), np.nan)
    p[a] = [1.0, 0, 0, 0.0, 0, 0]
    p[b] = [2.5, 0, 0, 0.0, 0, 0]  # predictions 1.0 and 2.5 differ by more than 1 px
    solved = np.zeros(ny * nx, bool)
    solved[[a, b]] = True
    st = np.where(solved, OK, int(Status.NOT_CONVERGED)).astype(np.uint8)
    zn = np.full(ny * nx, 0.9)
    zn[b] = 0.95
    got = _run(np.array([q]), solved, 1, ny, nx, xs, ys, p, zn, st, np.zeros((1, 6)))
    assert got[0, 0] == 2.5  # the better single neighbour, not the midpoint 1.75
    p[b, 0] = 1.8  # now they agree: Hermite midpoint (zero gradients: the mean)
    got = _run(np.array([q]), solved, 1, ny, nx, xs, ys, p, zn, st, np.zeros((1, 6)))
    assert got[0, 0] == pytest.approx(1.4, abs=1e-15)
    up, down = q - nx, q + nx  # a vertical pair of the same reliability: the horizontal wins
    p[up], p[down] = [0.5, 0, 0, 0.0, 0, 0], [0.7, 0, 0, 0.0, 0, 0]
    solved[[up, down]] = True
    st[[up, down]] = OK
    zn[:] = 0.9
    got = _run(np.array([q]), solved, 1, ny, nx, xs, ys, p, zn, st, np.zeros((1, 6)))
    assert got[0, 0] == pytest.approx(1.4, abs=1e-15)
    zn[[up, down]] = 0.91  # ... unless it is more reliable
    got = _run(np.array([q]), solved, 1, ny, nx, xs, ys, p, zn, st, np.zeros((1, 6)))
    assert got[0, 0] == pytest.approx(0.6, abs=1e-15)
    st[:] = int(Status.DIVERGED)  # solved but not OK: nobody proposes
    prior = np.full((1, 6), 0.125)
    got = _run(np.array([q]), solved, 1, ny, nx, xs, ys, p, zn, st, prior)
    assert np.array_equal(got, prior)


def _reference_guess(q, solved, stride, ny, nx, xs, ys, p, zn, st, prior, agree=1.0):
    """The rule of vppdic.dic.warmstart in plain Python (same operations, same order)."""
    width = p.shape[1]
    nbo = width // 2
    ry, rx = divmod(int(q), nx)
    use = [bool(solved[s]) and int(st[s]) == OK for s in range(ny * nx)]
    best, score = None, -math.inf
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        ay, ax, by, bx = ry - dy * stride, rx - dx * stride, ry + dy * stride, rx + dx * stride
        if not (0 <= ay < ny and 0 <= ax < nx and 0 <= by < ny and 0 <= bx < nx):
            continue
        a, b = ay * nx + ax, by * nx + bx
        if not (use[a] and use[b]):
            continue
        ddx, ddy = float(dx * stride * STEP), float(dy * stride * STEP)
        agrees = True
        for o in (0, nbo):
            fa = p[a, o] + p[a, o + 1] * ddx + p[a, o + 2] * ddy
            fb = p[b, o] - p[b, o + 1] * ddx - p[b, o + 2] * ddy
            agrees &= abs(fa - fb) <= agree
        sc = min(zn[a], zn[b])
        if agrees and not (math.isnan(zn[a]) or math.isnan(zn[b])) and sc > score:
            best, score = (a, b, ddx, ddy), sc
    if best is not None:
        a, b, ddx, ddy = best
        out = [0.5 * (p[a, k] + p[b, k]) for k in range(width)]
        for o in (0, nbo):
            out[o] += 0.25 * ((p[a, o + 1] - p[b, o + 1]) * ddx + (p[a, o + 2] - p[b, o + 2]) * ddy)
        return np.array(out)
    src, score = None, -math.inf
    for dy in (-stride, 0, stride):
        for dx in (-stride, 0, stride):
            sy, sx = ry + dy, rx + dx
            if 0 <= sy < ny and 0 <= sx < nx and use[sy * nx + sx] and zn[sy * nx + sx] > score:
                src, score = sy * nx + sx, zn[sy * nx + sx]
    if src is None:
        return prior.copy()
    out = p[src].copy()
    dx, dy = float(xs[q] - xs[src]), float(ys[q] - ys[src])
    out[0] = p[src, 0] + (1.0 + p[src, 1]) * dx + p[src, 2] * dy - dx
    out[nbo] = p[src, nbo] + p[src, nbo + 1] * dx + (1.0 + p[src, nbo + 2]) * dy - dy
    return out


@pytest.mark.parametrize("width,stride", [(6, 1), (6, 2), (12, 1)])
def test_predictions_are_bitwise_those_of_the_plain_rule(width, stride):
    rng = np.random.default_rng(11 + width + stride)
    ny, nx = 14, 17
    xs, ys = _grid(ny, nx)
    p = rng.normal(0, 0.01, (ny * nx, width))
    p[:, [0, width // 2]] = rng.normal(3.0, 0.4, (ny * nx, 2))  # pairs agree or not
    p[rng.random((ny * nx, width)) < 0.01] = np.nan
    zn = rng.choice([0.95, 0.97, 0.99], ny * nx)  # many ties
    zn[rng.random(ny * nx) < 0.05] = np.nan
    st = np.where(rng.random(ny * nx) < 0.9, OK, int(Status.DIVERGED)).astype(np.uint8)
    solved = rng.random(ny * nx) < 0.6
    pts = np.flatnonzero(~solved)
    prior = rng.normal(0, 1, (pts.size, width))
    got = _run(pts, solved, stride, ny, nx, xs, ys, p, zn, st, prior)
    want = np.array([_reference_guess(q, solved, stride, ny, nx, xs, ys, p, zn, st, prior[j])
                     for j, q in enumerate(pts)])
    assert np.array_equal(got, want, equal_nan=True)
    hermite = np.array([_reference_guess(q, solved, stride, ny, nx, xs, ys, p, zn, st,
                                         prior[j], agree=-1.0) for j, q in enumerate(pts)])
    from_pairs = ~np.all((hermite == want) | np.isnan(want), axis=1)
    assert 0.2 < from_pairs.mean() < 0.9  # both branches are exercised


def test_far_from_neighbours_flags_a_jump_and_lists_the_isolated():
    ny, nx = 6, 7
    n = ny * nx
    nbr = np.full((n, 4), -1, np.int64)
    for s in range(n):
        y, x = divmod(s, nx)
        for k, (dy, dx) in enumerate(((0, -1), (0, 1), (-1, 0), (1, 0))):
            if 0 <= y + dy < ny and 0 <= x + dx < nx:
                nbr[s, k] = (y + dy) * nx + x + dx
    params = np.zeros((n, 6))
    params[:, 0] = 0.01 * np.arange(n)
    ok = np.ones(n, bool)
    jump = 3 * nx + 3
    params[jump, 3] = 20.0  # v of one point 20 px off its neighbours
    lone = 0
    ok[[1, nx]] = False  # the corner's two neighbours failed
    alone, bad = checks.far_from_neighbours(params, ok, nbr, 6.0, 3)
    assert alone.tolist() == [lone]
    assert bad.tolist() == [jump]
    # a plain statement of the rule on random data: bitwise the same flags
    rng = np.random.default_rng(5)
    params = rng.normal(0, 4, (n, 6))
    params[rng.random((n, 6)) < 0.05] = np.nan
    ok = rng.random(n) < 0.7
    alone, bad = checks.far_from_neighbours(params, ok, nbr, 6.0, 3)
    want_alone, want_bad = [], []
    for s in np.flatnonzero(ok):
        nb = [q for q in nbr[s] if q >= 0 and ok[q]]
        if not nb:
            want_alone.append(s)
            continue
        for comp in (0, 3):
            vals = sorted(params[q, comp] for q in nb if np.isfinite(params[q, comp]))
            if vals:
                med = 0.5 * (vals[(len(vals) - 1) // 2] + vals[len(vals) // 2])
                if abs(params[s, comp] - med) > 6.0:
                    want_bad.append(s)
                    break
    assert alone.tolist() == want_alone
    assert bad.tolist() == want_bad
