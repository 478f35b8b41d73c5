"""The band order of the kernel's parallel passes (:func:`vppdic.dic.grid.tile_order`): a
permutation visiting bands of grid columns row by row, and results that do not depend on it."""
import numpy as np
import pytest

from vppdic.dic import Correlator
from vppdic.dic import engine
from vppdic.dic.grid import tile_order
from vppdic.status import Status
from vppdic.testing import dic_images as T


def test_is_a_permutation_in_bands_of_columns_row_by_row():
    nx, ny, tile = 10, 4, 3
    idx = np.arange(nx * ny)
    order = idx[tile_order(idx, nx, tile)]
    assert sorted(order) == list(idx)
    iy, ix = np.divmod(order, nx)
    band = ix // tile
    assert np.all(np.diff(band) >= 0)  # band after band
    for b in np.unique(band):  # inside a band: row by row, left to right
        sel = band == b
        key = iy[sel] * nx + ix[sel]
        assert np.all(np.diff(key) > 0)
    assert list(order[:7]) == [0, 1, 2, 10, 11, 12, 20]


def test_subset_of_points_and_a_tile_wider_than_the_grid():
    nx = 7
    idx = np.array([30, 3, 15, 8, 22])
    assert list(idx[tile_order(idx, nx, 1000)]) == sorted(idx)  # one band: grid order
    assert tile_order(np.zeros(0, np.int64), nx, 4).size == 0


@pytest.mark.parametrize("warm", [False, True])
def test_results_are_bitwise_those_of_the_grid_order(monkeypatch, warm):
    shape = (200, 320)
    ref = T.render(shape, seed=5)
    f1 = T.bending(2e-4, 160, 100, u0=0.7, v0=1.3)
    f2 = T.bending(2.1e-4, 160, 100, u0=0.74, v0=1.36)
    cur, nxt = T.render(shape, f1, seed=5), T.render(shape, f2, seed=5)
    out = {}
    for tile in (3, 10 ** 6):  # bands of 3 grid columns against one band (grid order)
        monkeypatch.setattr(engine, "TILE_POINTS", tile)
        c = Correlator(ref, roi={"x_min_px": 16, "x_max_px": 303, "y_min_px": 16,
                                 "y_max_px": 183})
        first = c.run(cur)
        out[tile] = c.run(nxt, first[0]) if warm else first
    a, b = out[3], out[10 ** 6]
    assert np.count_nonzero(a[3] == Status.OK) > 0.9 * a[3].size
    np.testing.assert_array_equal(a[3], b[3])
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
