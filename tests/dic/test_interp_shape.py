"""Interpolation exactness and the affine shape-function algebra."""
import numpy as np
import pytest
import scipy.ndimage as ndi

from vppdic.dic import interp, shape
from vppdic.testing import dic_images as T


@pytest.fixture(scope="module")
def image():
    return T.render((48, 56), seed=5)


def test_bspline_equals_map_coordinates(image):
    c = interp.coefficients(image, interp.BSPLINE3)
    rng = np.random.default_rng(0)
    x, y = rng.uniform(1, 53, 400), rng.uniform(1, 45, 400)
    got = interp.evaluate(c, x, y, interp.BSPLINE3)
    want = ndi.map_coordinates(image, [y, x], order=3, mode="mirror")
    assert np.max(np.abs(got - want)) < 1e-12


def test_bilinear_equals_map_coordinates_order1(image):
    rng = np.random.default_rng(1)
    x, y = rng.uniform(1, 53, 400), rng.uniform(1, 45, 400)
    got = interp.evaluate(image, x, y, interp.BILINEAR)
    assert np.max(np.abs(got - ndi.map_coordinates(image, [y, x], order=1))) < 1e-12


@pytest.mark.parametrize("kind", [interp.BSPLINE3, interp.BICUBIC, interp.BILINEAR])
def test_interpolants_reproduce_nodes(image, kind):
    c = interp.coefficients(image, kind)
    nodes = interp.node_values(c, kind, 5)
    inner = (slice(1, -2), slice(1, -2))
    assert np.nanmax(np.abs(nodes[inner] - image[inner])) < 1e-12


def test_keys_reproduces_cubic_polynomial():
    y, x = np.mgrid[0:20, 0:20].astype(float)
    img = 0.3 * x ** 2 - 0.1 * x * y + 0.05 * y ** 2   # Keys (a=-1/2) is exact to 2nd order
    got = interp.evaluate(img, np.array([7.3, 9.81]), np.array([5.55, 12.2]), interp.BICUBIC)
    xx, yy = np.array([7.3, 9.81]), np.array([5.55, 12.2])
    assert np.allclose(got, 0.3 * xx ** 2 - 0.1 * xx * yy + 0.05 * yy ** 2, atol=1e-12)


def test_gradients_are_derivatives_of_the_spline(image):
    c = interp.coefficients(image, interp.BSPLINE3)
    gx, gy = interp.node_gradients(c, interp.BSPLINE3)
    e = 1e-5
    r, q = 20, 30
    fd_x = (interp.evaluate(c, np.array([q + e]), np.array([r]), 0)
            - interp.evaluate(c, np.array([q - e]), np.array([r]), 0)) / (2 * e)
    fd_y = (interp.evaluate(c, np.array([q]), np.array([r + e]), 0)
            - interp.evaluate(c, np.array([q]), np.array([r - e]), 0)) / (2 * e)
    assert abs(fd_x[0] - gx[r, q]) < 1e-7 and abs(fd_y[0] - gy[r, q]) < 1e-7


def test_gradients_mirror_the_border_without_repeating_the_edge():
    """At the image border the stencil mirrors about the edge pixel (index -1 -> 1), for
    every kind (checked against the same stencil on an explicitly mirrored array)."""
    rng = np.random.default_rng(3)
    c = rng.random((9, 11))
    pad = np.pad(c, 1, mode="reflect")  # numpy "reflect" does not repeat the edge
    for kind in (interp.BSPLINE3, interp.BICUBIC, interp.BILINEAR):
        w0, w1, w2 = interp._NODE_WEIGHTS[kind]
        d = 0.5 * (pad[:, 2:] - pad[:, :-2])
        want_x = w0 * d[:-2] + w1 * d[1:-1] + w2 * d[2:]
        e = 0.5 * (pad[2:] - pad[:-2])
        want_y = w0 * e[:, :-2] + w1 * e[:, 1:-1] + w2 * e[:, 2:]
        gx, gy = interp.node_gradients(c, kind)
        assert np.allclose(gx, want_x, rtol=0, atol=1e-15)
        assert np.allclose(gy, want_y, rtol=0, atol=1e-15)


def test_shape_algebra():
    p = np.array([1.5, 0.01, -0.02, -0.7, 0.03, 0.005])
    q = np.array([-0.2, -0.004, 0.01, 0.3, 0.002, -0.01])
    assert np.allclose(shape.compose(p, shape.invert(p)), 0.0, atol=1e-15)
    dx, dy = np.array([3.0, -7.0]), np.array([2.0, 5.0])
    x1, y1 = shape.apply(q, dx, dy)
    x2, y2 = shape.apply(p, x1, y1)
    x3, y3 = shape.apply(shape.compose(p, q), dx, dy)
    assert np.allclose([x2, y2], [x3, y3], atol=1e-13)
    s = shape.shifted(p, 8.0, 0.0)
    assert np.isclose(s[0], 1.5 + 0.01 * 8) and np.isclose(s[3], -0.7 + 0.03 * 8)
    with pytest.raises(ValueError, match="singular"):
        shape.invert(np.array([0, -1.0, 0, 0, 0, 0]))


@pytest.mark.parametrize("shape", [(48, 56), (7, 5), (3, 300)])
def test_prefilter_equals_scipy_spline_filter(shape):
    a = np.random.default_rng(2).uniform(size=shape)
    got = interp.coefficients(a, interp.BSPLINE3)
    assert np.max(np.abs(got - ndi.spline_filter(a, order=3, mode="mirror"))) < 1e-12


def test_row_prefilter_of_a_row_does_not_depend_on_the_rows_beside_it():
    """Rows are filtered in groups (interp.ROW_GROUP) whose recursions advance together; each
    row's coefficients are bitwise those of the row filtered on its own, in every position of
    a group and in a last, partial group."""
    a = np.random.default_rng(5).uniform(size=(2 * interp.ROW_GROUP + 3, 97))
    together = a.copy()
    interp._prefilter_rows(together)
    for r in range(a.shape[0]):
        alone = a[r:r + 1].copy()
        interp._prefilter_rows(alone)
        assert np.array_equal(together[r], alone[0]), r
