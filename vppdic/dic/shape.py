"""Affine (first-order) subset shape function as a small algebra.

Parameters in the project order ``p = (u, ux, uy, v, vx, vy)`` [px, 1, 1, px, 1, 1]. A local
subset coordinate (dx, dy) relative to the subset centre maps to

    dx' = u + (1 + ux) dx + uy dy,     dy' = v + vx dx + (1 + vy) dy,

i.e. the 3x3 homogeneous matrix ``W(p) = [[1+ux, uy, u], [vx, 1+vy, v], [0, 0, 1]]``.
IC-GN (Pan et al. 2013) updates ``W(p) <- W(p) W(dp)^-1``. The zero-order shape function is
the special case ux = uy = vx = vy = 0. Arrays broadcast over leading dimensions.
"""
from __future__ import annotations

import numpy as np

N_PARAMS = 6
NAMES = ("u", "ux", "uy", "v", "vx", "vy")


def to_matrix(p: np.ndarray) -> np.ndarray:
    """Warp matrices ``(..., 3, 3)`` from parameters ``(..., 6)``."""
    p = np.asarray(p, dtype=np.float64)
    if p.shape[-1] != N_PARAMS:
        raise ValueError(f"p: last dimension must be 6 (u, ux, uy, v, vx, vy), got {p.shape}")
    m = np.zeros(p.shape[:-1] + (3, 3))
    m[..., 0, 0] = 1.0 + p[..., 1]
    m[..., 0, 1] = p[..., 2]
    m[..., 0, 2] = p[..., 0]
    m[..., 1, 0] = p[..., 4]
    m[..., 1, 1] = 1.0 + p[..., 5]
    m[..., 1, 2] = p[..., 3]
    m[..., 2, 2] = 1.0
    return m


def from_matrix(m: np.ndarray) -> np.ndarray:
    """Parameters ``(..., 6)`` from affine matrices ``(..., 3, 3)`` (last row must be 0 0 1)."""
    m = np.asarray(m, dtype=np.float64)
    return np.stack([m[..., 0, 2], m[..., 0, 0] - 1.0, m[..., 0, 1],
                     m[..., 1, 2], m[..., 1, 0], m[..., 1, 1] - 1.0], axis=-1)


def compose(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Parameters of ``W(p) W(q)`` (apply q first, then p)."""
    return from_matrix(to_matrix(p) @ to_matrix(q))


def invert(p: np.ndarray) -> np.ndarray:
    """Parameters of ``W(p)^-1``; ValueError if the warp is singular (det <= 0 folds the subset)."""
    m = to_matrix(p)
    det = m[..., 0, 0] * m[..., 1, 1] - m[..., 0, 1] * m[..., 1, 0]
    if np.any(~(np.abs(det) > 0)):
        raise ValueError("p: singular warp (1+ux)(1+vy) - uy vx = 0 cannot be inverted")
    return from_matrix(np.linalg.inv(m))


def apply(p: np.ndarray, dx: np.ndarray, dy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Warped local coordinates (dx', dy') of (dx, dy) under ``W(p)``."""
    p = np.asarray(p, dtype=np.float64)
    u, ux, uy, v, vx, vy = (p[..., k] for k in range(N_PARAMS))
    return u + (1.0 + ux) * dx + uy * dy, v + vx * dx + (1.0 + vy) * dy


def displacement_at(p: np.ndarray, dx: np.ndarray, dy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Displacement (u, v) at local offset (dx, dy) predicted by the subset's affine warp."""
    x, y = apply(p, dx, dy)
    return x - dx, y - dy


def shifted(p: np.ndarray, dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """The same affine field re-expressed about a centre moved by (dx, dy): the initial guess
    a solved subset proposes to a neighbour (reliability-guided propagation)."""
    p = np.array(p, dtype=np.float64, copy=True)
    du, dv = displacement_at(p, dx, dy)
    p[..., 0] = du
    p[..., 3] = dv
    return p
