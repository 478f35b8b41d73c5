"""Profiles, neutral axis, curvature, fibre strains and thinning against closed forms."""
from __future__ import annotations

import numpy as np
import pytest

from vppdic.status import Status
from vppdic.strain import profiles as pr

H = 40.0


def bending_rows(y, kappa, y_na):
    """exx(Y) = -kappa (Y - Y_na): compression on top for positive (sagging) curvature."""
    return -kappa[:, None] * (y[None, :] - y_na[:, None])


def test_band_profiles_mean_std_count():
    x = np.linspace(-30, 30, 61)
    f = np.tile(x, (3, 1)) * 1e-4 + np.arange(3)[:, None]
    f[1, 30] = np.nan
    mean, std, n = pr.band_profiles(f, x, 20.0)
    band = np.abs(x) <= 10
    assert n.tolist() == [band.sum(), band.sum() - 1, band.sum()]
    np.testing.assert_allclose(mean, [0, 1, 2], atol=1e-15)
    np.testing.assert_allclose(std[0], np.std(x[band] * 1e-4))
    with pytest.raises(ValueError, match="band"):
        pr.band_profiles(f, x + 100, 20.0)


def test_neutral_axis_curvature_fibres_exact():
    y = np.linspace(-17, 17, 35)
    kappa = np.array([1e-4, 2e-4, 5e-4])
    y_na = np.array([0.0, 3.0, -6.5])
    e = bending_rows(y, kappa, y_na)
    fit = pr.fit_profile(y, e, np.full(e.shape, 10))
    na, na_std, st = pr.neutral_axis(fit, H)
    np.testing.assert_allclose(na, y_na, atol=1e-10)
    np.testing.assert_allclose(na_std, 0, atol=1e-8)
    assert (st == Status.OK).all()
    np.testing.assert_allclose(-fit["slope"], kappa, rtol=1e-12)
    top, bot = pr.fibre_strains(fit, H)
    np.testing.assert_allclose(top, -kappa * (H / 2 - y_na), rtol=1e-10)
    np.testing.assert_allclose(bot, -kappa * (-H / 2 - y_na), rtol=1e-10)


def test_neutral_axis_uncertainty_matches_scatter():
    """The delta-method std of Y_na agrees with the scatter of Y_na over noisy realisations."""
    rng = np.random.default_rng(5)
    y = np.linspace(-17, 17, 35)
    n = 2000
    e = bending_rows(y, np.full(n, 2e-4), np.full(n, 2.0)) + rng.normal(0, 5e-5, (n, y.size))
    fit = pr.fit_profile(y, e, np.ones(e.shape))
    na, na_std, st = pr.neutral_axis(fit, H)
    assert (st == Status.OK).all()
    assert np.median(na_std) == pytest.approx(np.std(na), rel=0.1)
    assert np.mean(na) == pytest.approx(2.0, abs=3 * np.std(na) / np.sqrt(n))


def test_missing_rows_reduce_count():
    y = np.linspace(-17, 17, 35)
    e = bending_rows(y, np.array([3e-4]), np.array([1.0]))
    w = np.full(e.shape, 8.0)
    e[0, 10:16] = np.nan
    fit = pr.fit_profile(y, e, w)
    assert fit["rows"][0] == 29
    na, _, st = pr.neutral_axis(fit, H)
    assert na[0] == pytest.approx(1.0, abs=1e-10) and st[0] == Status.OK


def test_thinning_integral_uniform_is_c_h():
    y = np.linspace(-16.3, 17.1, 30)  # rows do not reach the edges
    c = np.array([[-2e-3], [1e-3]]) * np.ones((2, y.size))
    np.testing.assert_allclose(pr.thinning_from_integral(y, c, H), [2e-3 * H, -1e-3 * H],
                               rtol=1e-13)


def test_thinning_integral_linear_profile_exact():
    # trapezoid + linear end strips are exact for a linear eyy: integral = 1e-3 h (odd part 0)
    y = np.linspace(-14, 16, 31)
    eyy = (1e-3 + 5e-5 * y)[None, :]
    np.testing.assert_allclose(pr.thinning_from_integral(y, eyy, H), -1e-3 * H, rtol=1e-12)


def test_thinning_edges_quadratic_v_exact():
    # V quadratic in Y (eyy linear): the degree-2 edge extrapolation is exact
    y = np.linspace(-19, 19, 39)
    V = (2e-4 * y**2 - 1.1e-3 * y + 0.3)[None, :, None] * np.ones((1, 1, 4))
    thin, _, _ = pr.thinning_from_edges(V, y, H)
    np.testing.assert_allclose(thin, -(-1.1e-3 * H), rtol=1e-12)


def test_thinning_edges_uniform_and_with_deflection():
    y = np.linspace(15, -15, 31)  # image order: rows go down
    x = np.linspace(-10, 10, 11)
    c = -1.5e-3
    V = c * y[:, None] - 0.3 * x[None, :] ** 2 * 1e-3 - 2.0  # uniform eyy + deflection shape
    V = V[None]
    thin, yt, yb = pr.thinning_from_edges(V, y, H)
    assert yt[0] == 15 and yb[0] == -15
    np.testing.assert_allclose(thin, -c * H, rtol=1e-12)
    V[0, 0, :] = np.nan  # lose the top row: next row becomes the edge row
    thin2, yt2, _ = pr.thinning_from_edges(V, y, H)
    assert yt2[0] == 14
    np.testing.assert_allclose(thin2, -c * H, rtol=1e-12)
