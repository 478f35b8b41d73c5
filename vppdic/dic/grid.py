"""Region of interest and the grid of subset centres.

Subset centres lie on a regular grid with spacing ``step`` [px] inside the ROI (bounds
inclusive, frame pixels), centred in it. A point whose centre is False in ``mask`` is MASKED
(never attempted); a subset that crosses the image border is OUT_OF_IMAGE (decided in the
kernel). Neighbour lists (4-connectivity) drive reliability-guided propagation.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

ROI_KEYS = ("x_min_px", "x_max_px", "y_min_px", "y_max_px")


def normalise_roi(roi, shape: tuple[int, int]) -> dict[str, int]:
    """ROI as a dict of the four inclusive pixel bounds, clipped to the image.

    Accepts None (whole image), a mapping with ``x_min_px, x_max_px, y_min_px, y_max_px`` or a
    tuple ``(x_min, x_max, y_min, y_max)``.
    """
    rows, cols = shape
    if roi is None:
        return {"x_min_px": 0, "x_max_px": cols - 1, "y_min_px": 0, "y_max_px": rows - 1}
    if isinstance(roi, Mapping):
        missing = [k for k in ROI_KEYS if k not in roi]
        if missing:
            raise ValueError(f"roi: missing key(s) {missing}; give {', '.join(ROI_KEYS)}")
        vals = [roi[k] for k in ROI_KEYS]
    else:
        vals = list(roi)
        if len(vals) != 4:
            raise ValueError("roi: give (x_min_px, x_max_px, y_min_px, y_max_px) or a mapping")
    x0, x1, y0, y1 = (int(round(float(v))) for v in vals)
    x0, y0 = max(x0, 0), max(y0, 0)
    x1, y1 = min(x1, cols - 1), min(y1, rows - 1)
    if x1 < x0 or y1 < y0:
        raise ValueError(f"roi: {roi!r} is empty inside the {rows}x{cols} image; "
                         "check x_min_px <= x_max_px and y_min_px <= y_max_px")
    return {"x_min_px": x0, "x_max_px": x1, "y_min_px": y0, "y_max_px": y1}


def _axis(lo: int, hi: int, step: int) -> np.ndarray:
    n = (hi - lo) // step + 1
    offset = ((hi - lo) - (n - 1) * step) // 2
    return lo + offset + step * np.arange(n, dtype=np.int64)


@dataclass(frozen=True)
class Grid:
    """Subset centres: 1-D axes ``x`` (columns) and ``y`` (rows) and flat per-point arrays."""

    x: np.ndarray
    y: np.ndarray
    roi: dict

    @property
    def shape(self) -> tuple[int, int]:
        return (self.y.size, self.x.size)

    @property
    def size(self) -> int:
        return self.x.size * self.y.size

    def flat(self) -> tuple[np.ndarray, np.ndarray]:
        """Flat (xs, ys) int64 arrays of every point, row-major over (y, x)."""
        yy, xx = np.meshgrid(self.y, self.x, indexing="ij")
        return np.ascontiguousarray(xx.ravel()), np.ascontiguousarray(yy.ravel())

    def neighbours(self) -> np.ndarray:
        """(n, 4) flat indices of the left, right, up, down neighbours (-1 = none)."""
        ny, nx = self.shape
        idx = np.arange(ny * nx).reshape(ny, nx)
        out = np.full((ny, nx, 4), -1, dtype=np.int64)
        out[:, 1:, 0] = idx[:, :-1]
        out[:, :-1, 1] = idx[:, 1:]
        out[1:, :, 2] = idx[:-1, :]
        out[:-1, :, 3] = idx[1:, :]
        return out.reshape(-1, 4)


def make_grid(shape: tuple[int, int], step: int, roi=None) -> Grid:
    """Grid of subset centres at ``step`` px inside ``roi`` (see :func:`normalise_roi`)."""
    if int(step) < 1:
        raise ValueError(f"step={step!r}: use a grid step of at least 1 px (Table III: 8)")
    r = normalise_roi(roi, shape)
    return Grid(x=_axis(r["x_min_px"], r["x_max_px"], int(step)),
                y=_axis(r["y_min_px"], r["y_max_px"], int(step)), roi=r)


def masked_points(grid: Grid, mask: np.ndarray | None, shape: tuple[int, int]) -> np.ndarray:
    """Flat bool array: True where the point is excluded by ``mask`` (False pixels)."""
    if mask is None:
        return np.zeros(grid.size, dtype=bool)
    mask = np.asarray(mask)
    if mask.shape != tuple(shape):
        raise ValueError(f"mask: shape {mask.shape} differs from the image shape {tuple(shape)}")
    xs, ys = grid.flat()
    return ~mask.astype(bool)[ys, xs]


def half_sizes(grid: Grid, shape: tuple[int, int], h: int, h_min: int,
               mask: np.ndarray | None = None, margin: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Per-point subset half size: the largest ``h' <= h`` whose square lies inside the image
    part the interpolant supports (columns 1 .. cols - 3, rows 1 .. rows - 3) and, with a
    ``mask``, wholly on True pixels at least ``margin`` px from any False pixel (the
    presmoothing kernel's radius, which mixes the masked-out region into the edge pixels);
    ``-1`` where ``h' < h_min``.

    Returns ``(hs, limited_by_mask)``; the second array tells, for the points that got -1,
    whether the mask (MASKED) or the image border (OUT_OF_IMAGE) was the limit. Computed
    with the chessboard distance transform: a square of half size h' around a pixel avoids
    every excluded pixel iff their L-infinity distance exceeds h'.
    """
    import cv2

    rows, cols = shape
    xs, ys = grid.flat()

    def allowed(valid, extra):
        v = np.zeros((rows + 2, cols + 2), np.uint8)  # a zero frame = outside the image
        v[1:-1, 1:-1] = valid
        d = cv2.distanceTransform(v, cv2.DIST_C, 3)[1:-1, 1:-1]
        return np.minimum(d[ys, xs].astype(np.int64) - 1 - extra, h)

    # the supported part of the image is a rectangle: its distance is closed-form
    hb = np.minimum(np.minimum(np.minimum(xs - 1, cols - 3 - xs),
                               np.minimum(ys - 1, rows - 3 - ys)), h).astype(np.int64)
    hm = hb
    if mask is not None:
        m = np.asarray(mask, dtype=bool).astype(np.uint8)
        if margin > 0:
            m = cv2.erode(m, np.ones((2 * margin + 1, 2 * margin + 1), np.uint8),
                          borderType=cv2.BORDER_REPLICATE)
        hm = np.minimum(hb, allowed(m, 0))
    hs = np.where(hm >= h_min, hm, -1)
    return hs.astype(np.int64), (hs < 0) & (hb >= h_min)


def face_mask(shape: tuple[int, int], *, height_mm: float, pixel_size_mm: float,
              origin_y_px: float) -> np.ndarray:
    """Reference-frame mask of the beam's side face: True on the rows whose pixels lie wholly
    within ``|y - origin_y| p <= height / 2`` (beam faces horizontal in the reference)."""
    if not pixel_size_mm > 0 or not height_mm > 0:
        raise ValueError(f"face_mask: need positive height_mm and pixel_size_mm, got "
                         f"{height_mm!r}, {pixel_size_mm!r}")
    rows, cols = shape
    y = np.arange(rows, dtype=np.float64)
    on = np.abs(y - origin_y_px) * pixel_size_mm + 0.5 * pixel_size_mm <= 0.5 * height_mm + 1e-9
    return np.broadcast_to(on[:, None], (rows, cols)).copy()


def tile_order(idx: np.ndarray, nx: int, tile: int) -> np.ndarray:
    """Permutation of the point indices ``idx`` (row-major on a grid of ``nx`` columns) that
    visits them in vertical bands of ``tile`` grid columns, each band row by row.

    Neighbouring subsets overlap (25 px subsets every 8 px share 17 of 25 columns and rows),
    and a band keeps the image rows under one row of its subsets in the core's cache until
    the next row of subsets reads them again; in plain grid order one row of subsets spans
    the whole region of interest (several MB of node values, gradients and coefficients at
    camera width), more than the cache holds. The order does not change any result: every
    subset in a pass of the kernel is solved from its own initial guess."""
    iy, ix = np.divmod(np.asarray(idx, dtype=np.int64), nx)
    return np.lexsort((ix, iy, ix // max(int(tile), 1)))
