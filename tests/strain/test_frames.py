"""Image -> specimen frame: coordinates, displacements and the strain sign rules."""
from __future__ import annotations

import numpy as np
import pytest

from vppdic.strain import pixel_to_specimen, specimen_to_pixel, strain_field, to_specimen_frame
from strain_cases import displacement_dataset, make_grid

P, OX, OY = 0.05, 280.0, 136.0


def test_coordinates_round_trip_and_orientation():
    X, Y = pixel_to_specimen([OX, OX + 10, OX], [OY, OY, OY - 20], pixel_size_mm=P,
                             origin_x_px=OX, origin_y_px=OY)
    np.testing.assert_allclose(X, [0, 0.5, 0])
    np.testing.assert_allclose(Y, [0, 0, 1.0])  # 20 px up the image = +1 mm
    x, y = specimen_to_pixel(X, Y, pixel_size_mm=P, origin_x_px=OX, origin_y_px=OY)
    np.testing.assert_allclose([x, y], [[OX, OX + 10, OX], [OY, OY, OY - 20]])
    with pytest.raises(ValueError, match="pixel_size_mm"):
        pixel_to_specimen(0, 0, pixel_size_mm=0, origin_x_px=0, origin_y_px=0)


@pytest.mark.parametrize("measure", ["small", "green-lagrange"])
def test_strain_of_converted_field_equals_converted_strain(measure):
    """Fit strain in the image frame then convert == convert displacement (mm, Y up) and fit
    the same plane in specimen coordinates: exx, eyy unchanged, exy flips sign."""
    x, y = make_grid(30, 20)
    Xp, Yp = np.meshgrid(x, y)
    u = 2e-3 * Xp + 1.5e-3 * Yp
    v = -2.5e-3 * Xp + 4e-4 * Yp
    img = strain_field(displacement_dataset(u, v, x, y), measure=measure)
    spec = to_specimen_frame(img, pixel_size_mm=P, origin_x_px=OX, origin_y_px=OY)
    # direct derivative in the specimen frame: U = u p, V = -v p, X = (x - OX) p, Y = -(y - OY) p
    UX, UY, VX, VY = 2e-3, -1.5e-3, 2.5e-3, 4e-4
    if measure == "small":
        exp = (UX, VY, 0.5 * (UY + VX))
    else:
        exp = (UX + 0.5 * (UX**2 + VX**2), VY + 0.5 * (UY**2 + VY**2),
               0.5 * (UY + VX + UX * UY + VX * VY))
    ok = np.isfinite(spec.exx.values)
    for name, e in zip(("exx", "eyy", "exy"), exp):
        np.testing.assert_allclose(spec[name].values[ok], e, atol=1e-12)
    np.testing.assert_allclose(spec.exy.values[ok], -img.exy.values[ok])
    assert spec.x.attrs["units"] == "mm" and spec.attrs["frame"] == "specimen"


def test_displacement_conversion():
    x, y = make_grid(5, 4)
    u = np.full((4, 5), 2.0)
    v = np.full((4, 5), 3.0)  # 3 px down the image
    spec = to_specimen_frame(displacement_dataset(u, v, x, y), pixel_size_mm=P,
                             origin_x_px=OX, origin_y_px=OY)
    np.testing.assert_allclose(spec.u.values, 0.1)
    np.testing.assert_allclose(spec.v.values, -0.15)
    np.testing.assert_allclose(spec.x_px.values, x)
    np.testing.assert_allclose(spec.y.values, -(y - OY) * P)
    assert spec.v.attrs["units"] == "mm"
