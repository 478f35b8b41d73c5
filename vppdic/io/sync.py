"""Frame times and synchronisation of frames to the load log (numpy in, numpy out).

Frame times: ``first_frame_time_s + i / frame_rate_Hz`` for a constant frame rate, or the
per-frame timestamps (shifted so frame 0 is at ``first_frame_time_s`` when that is given).
Load and displacement per frame are linear interpolations of the load log at the frame times;
every frame time must lie inside the span of the log (no extrapolation).
"""
from __future__ import annotations

import numpy as np


class SyncError(ValueError):
    """Frames and the load log do not overlap as required."""


def frame_times_from_rate(n_frames: int, frame_rate_Hz: float, first_frame_time_s: float) -> np.ndarray:
    """Times [s] of ``n_frames`` frames at a constant rate."""
    if frame_rate_Hz <= 0:
        raise ValueError(f"frame_rate_Hz = {frame_rate_Hz}: expected a positive rate in Hz")
    return first_frame_time_s + np.arange(n_frames, dtype=float) / frame_rate_Hz


def frame_times_from_stamps(stamps_s: np.ndarray, first_frame_time_s: float | None = None) -> np.ndarray:
    """Per-frame timestamps [s], optionally shifted so that frame 0 is at ``first_frame_time_s``."""
    t = np.asarray(stamps_s, dtype=float).copy()
    if first_frame_time_s is not None and t.size:
        t += first_frame_time_s - t[0]
    return t


def interpolate_at_frames(log_time_s: np.ndarray, values: np.ndarray, frame_time_s: np.ndarray, *,
                          source: str = "load log") -> np.ndarray:
    """Linear interpolation of ``values(log_time_s)`` at the frame times.

    ``log_time_s`` must be strictly increasing (the readers guarantee it). Raises SyncError
    naming the frames outside the log span; a relative tolerance of 1e-9 of the span absorbs
    rounding of times written with few decimals.
    """
    lt = np.asarray(log_time_s, dtype=float)
    ft = np.asarray(frame_time_s, dtype=float)
    tol = 1e-9 * max(lt[-1] - lt[0], 1.0)
    outside = np.flatnonzero((ft < lt[0] - tol) | (ft > lt[-1] + tol))
    if outside.size:
        shown = ", ".join(map(str, outside[:8])) + (" ..." if outside.size > 8 else "")
        raise SyncError(f"{source} covers {lt[0]:g}..{lt[-1]:g} s but frames {shown} "
                        f"({outside.size} of {ft.size}) lie at {ft[outside[0]]:g} s and beyond, "
                        f"the frames span {ft[0]:g}..{ft[-1]:g} s; expected the log to cover "
                        f"every frame (check camera.first_frame_time_s / frame_rate_Hz or "
                        f"the timestamps, or whether the log was cut short)")
    return np.interp(np.clip(ft, lt[0], lt[-1]), lt, np.asarray(values, dtype=float))
