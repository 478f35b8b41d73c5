"""Analytic displacement Datasets (exact truth) in the DIC output contract."""
from __future__ import annotations

import numpy as np
import xarray as xr


def make_grid(nx=60, ny=30, step=8.0, x0=40.0, y0=20.0):
    return x0 + step * np.arange(nx), y0 + step * np.arange(ny)


def displacement_dataset(u, v, x, y, *, subset_px=25, frames=False, **attrs):
    dims = ("frame", "y", "x") if frames else ("y", "x")
    coords = {"x": ("x", x, {"units": "px"}), "y": ("y", y, {"units": "px"})}
    if frames:
        coords["frame"] = np.arange(np.shape(u)[0])
    ds = xr.Dataset({"u": (dims, u, {"units": "px"}), "v": (dims, v, {"units": "px"})},
                    coords=coords)
    ds.attrs.update({"subset_px": subset_px, "step_px": float(x[1] - x[0])}, **attrs)
    return ds




def beam_sequence(*, kappa, y_na, eyy, p=0.05, height_mm=40.0, half_span_mm=30.0,
                  margin_mm=1.0, step=8.0, noise_px=0.0, seed=0, zone_mm=None, zone_length_mm=4.0):
    """Exact pure bending about a moving neutral axis plus uniform transverse strain.

    Specimen frame: U = -kappa (Y - Y_na) X, V = kappa X^2 / 2 + c Y, so that
    exx = -kappa (Y - Y_na), eyy = c, exy = 0 and the thinning h0 - h = -c h. ``zone_mm``
    (per frame) adds a bottom-edge thinning zone V -= t (1 - exp(-(Y + h/2)/l)) / (1 - exp(-h/l)),
    which removes exactly t of height (thinning -c h + t).
    Returns (dataset on (frame, y, x) in px, origin_x_px, origin_y_px).
    """
    ox, oy = 700.0, 500.0
    nx = int(2 * half_span_mm / p / step) + 1
    ny = int((height_mm - 2 * margin_mm) / p / step) + 1
    x = ox - (nx - 1) / 2 * step + step * np.arange(nx)
    y = oy - (ny - 1) / 2 * step + step * np.arange(ny)
    Xp, Yp = np.meshgrid(x, y)
    X, Y = (Xp - ox) * p, -(Yp - oy) * p
    k = np.asarray(kappa, float)[:, None, None]
    yn = np.asarray(y_na, float)[:, None, None]
    c = np.asarray(eyy, float)[:, None, None]
    U = -k * (Y - yn) * X
    V = 0.5 * k * X**2 + c * Y
    if zone_mm is not None:
        t = np.asarray(zone_mm, float)[:, None, None]
        L, h = zone_length_mm, height_mm
        V = V - t * (-np.expm1(-(Y + h / 2) / L)) / (-np.expm1(-h / L))
    u, v = U / p, -V / p
    if noise_px:
        rng = np.random.default_rng(seed)
        u = u + rng.normal(0, noise_px, u.shape)
        v = v + rng.normal(0, noise_px, v.shape)
    ds = displacement_dataset(u, v, x, y, frames=True, pixel_size_mm=p, origin_x_px=ox,
                              origin_y_px=oy)
    ds["status"] = (("frame", "y", "x"), np.zeros(u.shape, np.uint8), {"units": "1"})
    ds["frame_time_s"] = ("frame", np.arange(u.shape[0], dtype=float), {"units": "s"})
    return ds, ox, oy


def ingest_dataset(n_frames, *, p, ox, oy, height_mm=40.0, manifest=None, test_folder=""):
    """A minimal results/ingest/<test>.nc per the common contract."""
    import json
    t = np.arange(n_frames, dtype=float)
    ds = xr.Dataset({
        "frame_time_s": ("frame", t, {"units": "s"}),
        "frame_load_N": ("frame", 5.0 * t, {"units": "N"}),
        "frame_displacement_mm": ("frame", 2.0 * t, {"units": "mm"})})
    ds.attrs.update({"ingest_status": "ok", "test_id": "beam-test", "test_folder": test_folder,
                     "manifest_json": json.dumps(manifest or {}), "height_mm": height_mm,
                     "width_mm": 120.0, "length_mm": 580.0, "support_span_mm": 480.0,
                     "load_span_mm": 240.0, "pixel_size_mm": p, "origin_x_px": ox,
                     "origin_y_px": oy})
    return ds


def bending_state_px(x_px, y_px, kappa, y_na, eyy, zone_mm, rigid_v_mm, *, p, ox, oy,
                     height_mm, zone_length_mm=4.0):
    """Image-pixel displacement and gradient of the :func:`beam_sequence` field at points
    (for rendering): returns u, v [px] and ux, uy, vx, vy [1] (image frame)."""
    X, Y = (np.asarray(x_px, float) - ox) * p, -(np.asarray(y_px, float) - oy) * p
    h, L = height_mm, zone_length_mm
    den = -np.expm1(-h / L)
    U = -kappa * (Y - y_na) * X
    V = 0.5 * kappa * X**2 + eyy * Y - zone_mm * (-np.expm1(-(Y + h / 2) / L)) / den - rigid_v_mm
    dUdX, dUdY = -kappa * (Y - y_na), -kappa * X
    dVdX = kappa * X
    dVdY = eyy - zone_mm * np.exp(-(Y + h / 2) / L) / (L * den)
    # image frame: u = U/p, v = -V/p, x = ox + X/p, y = oy - Y/p
    return U / p, -V / p, dUdX, -dUdY, -dVdX, dVdY
