"""Analytic displacement Datasets (exact truth) in the DIC output contract."""
from __future__ import annotations

import numpy as np
import pytest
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


