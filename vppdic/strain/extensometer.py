"""Virtual extensometers: the video gauge's tracking lines re-made from the DIC field.

Paper Sec. II.A/II.B: the video gauge tracks a line at the top, one at mid-height and one at
the bottom of the beam along the span, and the DIC was validated against it (< 10%). Here the
two end points of each line (specimen frame of frame 0, mm) are moved with the DIC
displacement, bilinearly interpolated on the grid, and the engineering strain of the line is
``(L - L0) / L0`` with ``L`` the deformed end-to-end distance. numpy in, numpy out.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["GaugeLine", "clip_to_grid", "default_lines", "interpolate_displacement",
           "line_strain", "relative_error"]


@dataclass(frozen=True)
class GaugeLine:
    """A gauge line in the specimen frame of frame 0 [mm]; ``column`` names the video-gauge
    export column holding its strain (None when there is no export)."""

    name: str
    y_mm: float
    x_from_mm: float
    x_to_mm: float
    column: str | None = None

    def __post_init__(self) -> None:
        if not self.x_to_mm != self.x_from_mm:
            raise ValueError(f"gauge line {self.name!r}: x_from_mm and x_to_mm must differ")


def default_lines(height_mm: float, *, half_length_mm: float = 40.0,
                  fraction: float = 0.375) -> list[GaugeLine]:
    """Top / middle / bottom lines at Y = +-fraction h and 0, X in [-half, +half] mm
    (the manifest example: +-15 mm of a 40 mm beam, +-40 mm along the span)."""
    y = fraction * height_mm
    return [GaugeLine("top", y, -half_length_mm, half_length_mm),
            GaugeLine("middle", 0.0, -half_length_mm, half_length_mm),
            GaugeLine("bottom", -y, -half_length_mm, half_length_mm)]


def clip_to_grid(line: GaugeLine, x_mm: np.ndarray, *, margin_points: int = 2) -> GaugeLine:
    """The line shortened symmetrically about its centre so that both ends lie inside the
    grid's X extent less ``margin_points`` grid steps (the outermost columns are the first to
    leave the image as the beam moves). A video-gauge line may be longer than the DIC window;
    in the constant-moment region the strain of the shorter line measures the same quantity.
    Unchanged when it fits; ValueError when its centre is outside the grid."""
    x = np.sort(np.asarray(x_mm, float))
    m = min(margin_points, (x.size - 2) // 2) if x.size > 2 else 0
    lo, hi = float(x[m]), float(x[-1 - m])
    c = 0.5 * (line.x_from_mm + line.x_to_mm)
    if not lo < c < hi:
        raise ValueError(f"gauge line {line.name!r}: centre X = {c} mm is outside the DIC grid "
                         f"[{lo}, {hi}] mm; check the manifest video_gauge lines")
    half = min(0.5 * abs(line.x_to_mm - line.x_from_mm), c - lo, hi - c)
    if half >= 0.5 * abs(line.x_to_mm - line.x_from_mm):
        return line
    return GaugeLine(line.name, line.y_mm, c - half, c + half, line.column)


def interpolate_displacement(field: np.ndarray, x_grid: np.ndarray, y_grid: np.ndarray,
                             x_pts: np.ndarray, y_pts: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of ``field (frames, ny, nx)`` at points ``(x_pts, y_pts)``
    (same units as the grid coordinates; either axis may be decreasing). A point outside the
    grid or with a NaN corner gives NaN. Returns ``(frames, npts)``."""
    f = np.asarray(field, float)
    xg, yg = np.asarray(x_grid, float), np.asarray(y_grid, float)
    if xg[0] > xg[-1]:
        xg, f = xg[::-1], f[..., ::-1]
    if yg[0] > yg[-1]:
        yg, f = yg[::-1], f[..., ::-1, :]
    xp, yp = np.atleast_1d(np.asarray(x_pts, float)), np.atleast_1d(np.asarray(y_pts, float))
    inside = (xp >= xg[0]) & (xp <= xg[-1]) & (yp >= yg[0]) & (yp <= yg[-1])
    i = np.clip(np.searchsorted(xg, xp, side="right") - 1, 0, xg.size - 2)
    j = np.clip(np.searchsorted(yg, yp, side="right") - 1, 0, yg.size - 2)
    tx = (xp - xg[i]) / (xg[i + 1] - xg[i])
    ty = (yp - yg[j]) / (yg[j + 1] - yg[j])
    out = ((1 - tx) * (1 - ty) * f[:, j, i] + tx * (1 - ty) * f[:, j, i + 1]
           + (1 - tx) * ty * f[:, j + 1, i] + tx * ty * f[:, j + 1, i + 1])
    out[:, ~inside] = np.nan
    return out


def line_strain(line: GaugeLine, u_mm: np.ndarray, v_mm: np.ndarray, x_mm: np.ndarray,
                y_mm: np.ndarray) -> np.ndarray:
    """Engineering strain ``(L - L0)/L0`` of a gauge line per frame from the specimen-frame
    displacement ``U, V (frames, ny, nx)`` [mm] on the grid ``x_mm, y_mm``."""
    xs = np.array([line.x_from_mm, line.x_to_mm])
    ys = np.array([line.y_mm, line.y_mm])
    U = interpolate_displacement(u_mm, x_mm, y_mm, xs, ys)
    V = interpolate_displacement(v_mm, x_mm, y_mm, xs, ys)
    l0 = abs(line.x_to_mm - line.x_from_mm)
    dx = (xs[1] - xs[0]) + (U[:, 1] - U[:, 0])
    dy = V[:, 1] - V[:, 0]
    return np.hypot(dx, dy) / l0 - 1.0


def relative_error(dic_strain: np.ndarray, reference_strain: np.ndarray, *,
                   min_abs_strain: float = 1e-3):
    """Relative error (DIC - reference) / reference per frame, NaN where
    |reference| < ``min_abs_strain`` (no division by a near-zero strain); plus its median
    absolute value over the remaining frames (NaN when none)."""
    d = np.asarray(dic_strain, float)
    r = np.asarray(reference_strain, float)
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.where(np.abs(r) >= min_abs_strain, (d - r) / r, np.nan)
    summary = float(np.nanmedian(np.abs(rel))) if np.isfinite(rel).any() else float("nan")
    return rel, summary
