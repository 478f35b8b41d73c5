"""Image preparation: intensity normalisation, Gaussian presmoothing, interpolation data.

Integer images are divided by their dtype maximum (uint8 / 255, uint16 / 65535), so an 8-bit
image and its 16-bit equivalent (x 257) give the same float image; float images are used as
given. ZNSSD is offset- and scale-invariant, so this only fixes the meaning of the contrast
threshold (fraction of the full range). Presmoothing is ``cv2.GaussianBlur`` with a 5x5 or
3x3 kernel (Table III "Gaussian 5"), sigma from the kernel size as OpenCV defines it.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from vppdic.dic import interp

PRESMOOTHING = {"none": 0, "gaussian3": 3, "gaussian5": 5}


def as_float(image: np.ndarray, name: str = "image") -> tuple[np.ndarray, float]:
    """Float64 copy of a 2-D image and its full intensity range (1 for normalised integers)."""
    a = np.asarray(image)
    if a.ndim != 2:
        raise ValueError(f"{name}: expected a 2-D grey image [row, col], got shape {a.shape}; "
                         "convert colour images to grey first")
    if a.dtype.kind in "ui":
        return np.divide(a, float(np.iinfo(a.dtype).max), dtype=np.float64), 1.0
    if a.dtype.kind == "f":
        a = a.astype(np.float64)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name}: contains NaN or inf; replace them (e.g. by 0) and mask "
                             "the region instead")
        rng = float(a.max() - a.min())
        return a, rng if rng > 0 else 1.0
    if a.dtype.kind == "b":
        return a.astype(np.float64), 1.0
    raise ValueError(f"{name}: unsupported dtype {a.dtype}; use uint8, uint16 or float")


def presmooth(image: np.ndarray, presmoothing: str) -> np.ndarray:
    """Gaussian presmoothing by kernel name ("none", "gaussian3", "gaussian5")."""
    try:
        k = PRESMOOTHING[str(presmoothing)]
    except KeyError:
        raise ValueError(f"presmoothing={presmoothing!r}: use one of {sorted(PRESMOOTHING)}") from None
    if k == 0:
        return np.ascontiguousarray(image)
    return cv2.GaussianBlur(image, (k, k), 0, borderType=cv2.BORDER_REFLECT_101)


@dataclass
class Prepared:
    """Everything the kernel needs from one frame."""

    coef: np.ndarray  #: flat interpolation coefficients (B-spline) or the smoothed image
    shape: tuple = ()
    nodes: np.ndarray | None = None  #: interpolant at integer nodes (reference only)
    gx: np.ndarray | None = None  #: d/dx of the interpolant at nodes (reference only)
    gy: np.ndarray | None = None
    smooth32: np.ndarray | None = None  #: float32 smoothed image for cv2.matchTemplate
    range: float = 1.0
    origin: tuple = (0, 0)  #: image (row, column) of the first element of a window

    @property
    def window(self) -> bool:
        """True if only a window of the frame was prepared."""
        return self.origin != (0, 0) or self.shape != self.full_shape

    full_shape: tuple = ()  #: shape of the whole frame


def prepare(image: np.ndarray, *, kind: int, presmoothing: str, reference: bool, h: int,
            name: str = "image", window: tuple | None = None) -> Prepared:
    """Normalise, presmooth and build interpolation data for a reference or current frame.

    ``window = (y0, y1, x0, x1)``: prepare only rows y0..y1-1 and columns x0..x1-1 (a current
    frame whose subsets stay well inside them; see ``docs/performance.md``). The float32 copy
    for template matching is made for whole frames only."""
    full_shape = np.shape(image)
    origin = (0, 0)
    if window is not None:
        y0, y1, x0, x1 = (int(w) for w in window)
        image = np.asarray(image)[y0:y1, x0:x1]
        origin = (y0, x0)
    a, rng = as_float(image, name)
    sm = presmooth(a, presmoothing)  # a new array, or ``a`` itself: owned here either way
    smooth32 = sm.astype(np.float32) if window is None else None
    coef = interp.coefficients(sm, kind, overwrite=True)
    out = Prepared(coef=coef.ravel(), shape=coef.shape, range=rng, origin=origin,
                   full_shape=tuple(full_shape), smooth32=smooth32)
    if reference:
        out.nodes = interp.node_values(coef, kind, h)
        out.gx, out.gy = interp.node_gradients(coef, kind)
    return out
