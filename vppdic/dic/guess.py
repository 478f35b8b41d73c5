"""Integer-pixel initial guess at seed points with ``cv2.matchTemplate`` (TM_CCOEFF_NORMED).

Seeds are the best-textured valid points of a coarse block partition of the grid (texture =
sum of the squared reference gradient over the subset, the denominator of the Cramer-Rao
bound; :meth:`vppdic.dic.engine.Correlator._seed_scores`). Each seed's reference subset is
searched in a window of +-``search`` px around the predicted position, so jumps much larger
than a subset are found. The integer peak is the
IC-GN start (``subpixel=True`` adds a parabola fit through the peak, used by the benchmark's
naive baseline); keeping the start integer makes zero motion come out exactly zero.
"""
from __future__ import annotations

import cv2
import numpy as np


def pick_seeds(candidates: np.ndarray, score: np.ndarray, grid_shape: tuple[int, int],
               n_seeds: int) -> np.ndarray:
    """Best-scoring candidate (flat index) in each of ~n_seeds blocks of the grid."""
    if candidates.size == 0:
        return candidates
    ny, nx = grid_shape
    nb = max(1, int(round(np.sqrt(n_seeds))))
    by = np.minimum((candidates // nx) * nb // max(ny, 1), nb - 1)
    bx = np.minimum((candidates % nx) * nb // max(nx, 1), nb - 1)
    block = by * nb + bx
    order = np.lexsort((-score[candidates], block))
    first = np.ones(order.size, dtype=bool)
    first[1:] = block[order][1:] != block[order][:-1]
    return candidates[order[first]]


def _parabola(c_m: float, c_0: float, c_p: float) -> float:
    den = c_m - 2.0 * c_0 + c_p
    if not den < 0:
        return 0.0
    return float(np.clip(0.5 * (c_m - c_p) / den, -0.5, 0.5))


def match(ref32: np.ndarray, cur32: np.ndarray, xc: int, yc: int, h: int, u0: float, v0: float,
          search: int, subpixel: bool = False) -> tuple[float, float, float]:
    """Displacement (u, v) [px] and peak TM_CCOEFF_NORMED of one subset; NaN if impossible."""
    rows, cols = cur32.shape
    tpl = ref32[yc - h:yc + h + 1, xc - h:xc + h + 1]
    if tpl.shape != (2 * h + 1, 2 * h + 1) or float(tpl.std()) == 0.0:
        return np.nan, np.nan, np.nan
    cx = int(round(xc + u0))
    cy = int(round(yc + v0))
    x0, x1 = max(cx - h - search, 0), min(cx + h + search + 1, cols)
    y0, y1 = max(cy - h - search, 0), min(cy + h + search + 1, rows)
    if x1 - x0 < tpl.shape[1] or y1 - y0 < tpl.shape[0]:
        return np.nan, np.nan, np.nan
    res = cv2.matchTemplate(cur32[y0:y1, x0:x1], tpl, cv2.TM_CCOEFF_NORMED)
    res = np.nan_to_num(res, nan=-1.0)
    iy, ix = np.unravel_index(int(np.argmax(res)), res.shape)
    peak = float(res[iy, ix])
    sx = sy = 0.0
    if subpixel and 0 < ix < res.shape[1] - 1:
        sx = _parabola(res[iy, ix - 1], peak, res[iy, ix + 1])
    if subpixel and 0 < iy < res.shape[0] - 1:
        sy = _parabola(res[iy - 1, ix], peak, res[iy + 1, ix])
    u = x0 + ix + h + sx - xc
    v = y0 + iy + h + sy - yc
    return float(u), float(v), peak


def prior_array(initial_guess, grid_shape: tuple[int, int], names: tuple[str, ...],
                second: tuple[str, ...] = ()) -> np.ndarray:
    """Per-point prior of a frame: (n, 2) (u, v) centres for the seed search, or a warm start
    (n, 6) / (n, 12) in the project order ``names`` (+ ``second``, the second-order names,
    used when a Dataset has them all). Accepts None (zero motion), a uniform ``(u, v)``,
    arrays (n, k) / grid_shape + (k,) for k = 2, 6, 12, or a Dataset with u, v on the grid."""
    import xarray as xr

    n = grid_shape[0] * grid_shape[1]
    if initial_guess is None:
        return np.zeros((n, 2))
    if isinstance(initial_guess, xr.Dataset):
        if "u" not in initial_guess or "v" not in initial_guess:
            raise ValueError("initial_guess: a Dataset needs variables u and v")
        keys = list(names)
        if second and all(k in initial_guess for k in second):
            keys += list(second)
        g = np.stack([np.asarray(initial_guess[k]) if k in initial_guess
                      else np.zeros(grid_shape) for k in keys], axis=-1)
        return g.reshape(n, len(keys))
    g = np.asarray(initial_guess, dtype=np.float64)
    if g.shape == (2,):
        return np.tile(g, (n, 1))
    for k in (2, 6, 12):
        if g.shape in ((n, k), tuple(grid_shape) + (k,)):
            return g.reshape(n, k).copy()
    raise ValueError(f"initial_guess: shape {g.shape} not understood; give (u, v), an "
                     f"array {tuple(grid_shape) + (6,)} or a Dataset with u, v on the grid")
