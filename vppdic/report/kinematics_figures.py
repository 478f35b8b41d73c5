"""Strain maps and midspan profile plots (paper Figs. 6-7 style), PNG.

``<test>_strain_maps.png``: full-field exx and eyy (specimen frame, mm) at the frame whose
crosshead displacement is closest to a chosen value (default: the last frame).
``<test>_profiles.png``: exx(Y) and eyy(Y) at midspan at several load levels, with the neutral
axis marked, plus the neutral axis, curvature and thinning against displacement.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from vppdic.report.style import new_figure, save
from vppdic.strain.frames import pixel_to_specimen

__all__ = ["pick_frame", "plot_strain_maps", "plot_profiles", "write_kinematics_figures"]


def pick_frame(profiles: xr.Dataset, displacement_mm: float | None = None) -> int:
    """Index of the frame closest to ``displacement_mm`` (last frame when None/unknown)."""
    d = profiles["frame_displacement_mm"].values if "frame_displacement_mm" in profiles else None
    if displacement_mm is None or d is None or not np.isfinite(d).any():
        return profiles.sizes["frame"] - 1
    return int(np.nanargmin(np.abs(d - displacement_mm)))


def plot_strain_maps(strain: xr.Dataset, index: int, path, *, pixel_size_mm: float,
                     origin_x_px: float, origin_y_px: float, title: str = "") -> Path:
    """Full-field exx and eyy of one frame in the specimen frame."""
    X, Y = pixel_to_specimen(strain.x.values, strain.y.values, pixel_size_mm=pixel_size_mm,
                             origin_x_px=origin_x_px, origin_y_px=origin_y_px)
    fig, axes = new_figure(2, 1, width_in=11, height_in=3.4)
    seq = strain if "frame" in strain["exx"].dims else strain.expand_dims(frame=[0])
    for ax, name in zip(axes[0], ("exx", "eyy")):
        f = seq[name].isel(frame=index).values
        lim = np.nanmax(np.abs(f)) if np.isfinite(f).any() else 1.0
        lim = lim if lim > 0 else 1.0
        im = ax.pcolormesh(X, Y, f, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="nearest")
        ax.set_aspect("equal")
        ax.set_xlabel("X along the beam [mm]")
        ax.set_ylabel("Y from mid-height [mm]")
        ax.set_title(f"{name} {title}".strip())
        fig.colorbar(im, ax=ax, shrink=0.8, label=f"{name} [1]")
    save(fig, path)
    return Path(path)


def plot_profiles(profiles: xr.Dataset, path, *, n_levels: int = 5, title: str = "") -> Path:
    """Profiles at ``n_levels`` load levels and the kinematics histories."""
    fig, axes = new_figure(3, 1, width_in=12, height_in=3.8)
    ax_x, ax_y, ax_h = axes[0]
    nf = profiles.sizes["frame"]
    picks = np.unique(np.linspace(0, nf - 1, min(n_levels, nf)).round().astype(int))
    h = profiles.height.values
    load = profiles["frame_load_N"].values if "frame_load_N" in profiles else np.full(nf, np.nan)
    for i in picks:
        label = f"frame {int(profiles.frame.values[i])}"
        if np.isfinite(load[i]):
            label += f", P = {load[i]:.1f} N"
        hh = profiles.profile_height_mm.values[i] if "profile_height_mm" in profiles else h
        line, = ax_x.plot(profiles.exx_profile.values[i], hh, label=label)
        ax_y.plot(profiles.eyy_profile.values[i], hh, color=line.get_color())
        na = profiles.neutral_axis_mm.values[i]
        if np.isfinite(na):
            ax_x.axhline(na, color=line.get_color(), ls=":", lw=0.8)
    for ax, name in ((ax_x, "axial exx"), (ax_y, "transverse eyy")):
        ax.axvline(0, color="grey", lw=0.6)
        ax.set_xlabel(f"{name} [1]")
        ax.set_ylabel("Y from mid-height [mm]")
    ax_x.legend(fontsize=7)
    ax_x.set_title(f"midspan profiles {title}".strip())
    xd = profiles["frame_displacement_mm"].values if "frame_displacement_mm" in profiles else None
    xd = xd if xd is not None and np.isfinite(xd).any() else profiles.frame.values
    ax_h.plot(xd, profiles.neutral_axis_mm.values, "k.-", label="neutral axis [mm]")
    ax_h.plot(xd, profiles.thinning_integral_mm.values * 10, "b-", label="thinning x10 [mm]")
    ax_h.plot(xd, profiles.thinning_edges_mm.values * 10, "b--", label="thinning (edges) x10")
    ax_h.set_xlabel("crosshead displacement [mm]" if "frame_displacement_mm" in profiles
                    else "frame")
    ax2 = ax_h.twinx()
    ax2.plot(xd, profiles.curvature_per_mm.values, "r-", label="curvature [1/mm]")
    ax2.set_ylabel("curvature [1/mm]", color="r")
    ax_h.legend(fontsize=7, loc="upper left")
    save(fig, path)
    return Path(path)


def write_kinematics_figures(strain: xr.Dataset, profiles: xr.Dataset, figures_dir, *,
                             test_id: str, pixel_size_mm: float, origin_x_px: float,
                             origin_y_px: float, displacement_mm: float | None = None) -> list[Path]:
    """Both figures of one test under ``figures_dir``; returns their paths."""
    d = Path(figures_dir)
    i = pick_frame(profiles, displacement_mm)
    disp = profiles["frame_displacement_mm"].values[i] if "frame_displacement_mm" in profiles \
        else np.nan
    label = f"{test_id}, frame {int(profiles.frame.values[i])}"
    if np.isfinite(disp):
        label += f", {disp:.1f} mm"
    return [plot_strain_maps(strain, i, d / f"{test_id}_strain_maps.png",
                             pixel_size_mm=pixel_size_mm, origin_x_px=origin_x_px,
                             origin_y_px=origin_y_px, title=f"({label})"),
            plot_profiles(profiles, d / f"{test_id}_profiles.png", title=f"({test_id})")]
