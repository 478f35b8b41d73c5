"""Virtual extensometers: exact line strains, interpolation, clipping, relative error."""
from __future__ import annotations

import numpy as np
import pytest

from vppdic.strain.extensometer import (GaugeLine, clip_to_grid, default_lines,
                                        interpolate_displacement, line_strain, relative_error)


def test_bilinear_interpolation_exact_on_bilinear_field_and_nan_outside():
    x = np.linspace(-10, 10, 11)
    y = np.linspace(5, -5, 6)  # decreasing, as image rows map to specimen Y
    X, Y = np.meshgrid(x, y)
    f = (1 + 2 * X - 3 * Y + 0.5 * X * Y)[None]
    pts_x, pts_y = np.array([-9.3, 0.1, 7.7, 11.0]), np.array([4.2, -3.3, 0.0, 0.0])
    out = interpolate_displacement(f, x, y, pts_x, pts_y)
    np.testing.assert_allclose(out[0, :3], 1 + 2 * pts_x[:3] - 3 * pts_y[:3]
                               + 0.5 * pts_x[:3] * pts_y[:3], rtol=1e-13)
    assert np.isnan(out[0, 3])


def test_line_strain_of_homogeneous_stretch_and_rotation():
    x = np.linspace(-30, 30, 31)
    y = np.linspace(18, -18, 19)
    X, Y = np.meshgrid(x, y)
    e, th = 3e-3, 0.02
    # stretch e along X then rigid rotation th: line length grows by exactly (1 + e)
    c, s = np.cos(th), np.sin(th)
    U = (c * (1 + e) - 1) * X - s * Y
    V = s * (1 + e) * X + (c - 1) * Y
    line = GaugeLine("mid", 0.0, -20.0, 20.0)
    np.testing.assert_allclose(line_strain(line, U[None], V[None], x, y), e, rtol=1e-12)


def test_clip_and_defaults():
    x = np.linspace(-35, 35, 71)  # 1 mm steps
    line = GaugeLine("top", 15.0, -40.0, 40.0, "Top strain")
    c = clip_to_grid(line, x)
    assert (c.x_from_mm, c.x_to_mm, c.column) == (-33.0, 33.0, "Top strain")
    assert clip_to_grid(line, x, margin_points=0).x_to_mm == 35.0
    assert clip_to_grid(GaugeLine("a", 0, -10, 10), x) == GaugeLine("a", 0, -10, 10)
    with pytest.raises(ValueError, match="outside the DIC grid"):
        clip_to_grid(GaugeLine("far", 0, 50, 60), x)
    with pytest.raises(ValueError, match="differ"):
        GaugeLine("z", 0, 1, 1)
    names = [g.name for g in default_lines(40.0)]
    assert names == ["top", "middle", "bottom"] and default_lines(40.0)[0].y_mm == 15.0


def test_relative_error_skips_small_reference():
    rel, med = relative_error(np.array([1.1e-3, 2.2e-3, 5e-4]), np.array([1e-3, 2e-3, 4e-4]))
    np.testing.assert_allclose(rel[:2], 0.1)
    assert np.isnan(rel[2]) and med == pytest.approx(0.1)
