"""Plausibility checks of an ingested test: data that reads cleanly but is physically suspect.

None of these stops a test (the data may be right and the expectation wrong); each returns
warnings that the ingest stage stores with the result (``plausibility_warnings_json``) and
the report shows per test. A warning is ``{"code": ..., "message": ...}``; the codes:

``load_sign`` / ``displacement_sign``
    The log is compression-negative (or the crosshead travel negative). The ingest stage
    orients it by the single sign rule of :func:`vppdic.mechanics.loadlog.detect_signs`
    (dominant excursion positive), so every later stage sees compressive load and downward
    travel as positive; the warning records that the log was flipped.
``vacuum_mismatch``
    The median logged vacuum during loading differs from the manifest's nominal
    ``vacuum_kPa`` by more than the band (wrong manifest, wrong sensor, leaking bag).
``pressure_drift``
    The logged vacuum during loading spans more than the band (the bag leaked or the pump
    stopped during the test: the stiffness is not that of one vacuum level).
``pressure_coverage``
    The pressure log covers less than 90 % of the frames' time span, or has a gap longer
    than 10 % of it and than five of its own sampling intervals: the vacuum checks above see only part of the test (a logger started
    late or stopped early, or a time unit in the header that is not the one of the values,
    e.g. ``Time (ms)`` over seconds).
``load_log_gap``
    The load log has a gap longer than five of its own sampling intervals with frames inside
    it (rows dropped as empty, or the logger paused): those frames' loads are interpolated
    across the gap, not measured.
``duplicate_frames``
    Two or more frames have the same content (sha256): a frame copied over another, or a
    symbolic link to another frame; the sequence does not advance there.
``stiffness_range``
    The initial flexural stiffness estimated from the log, EI = k a^2 (3L - 4a) / 12 with
    k the initial slope of total load over load-point displacement (four-point bending,
    shear span a = (L - load span) / 2), lies outside the configured range; a factor of
    ~1000 off is the signature of a unit mix-up (a ``kN`` header over values in N).
"""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np

Warning_ = dict[str, str]

log = logging.getLogger(__name__)


def _w(code: str, message: str) -> Warning_:
    return {"code": code, "message": message}


def loading_window_s(time_s: np.ndarray, displacement_mm: np.ndarray) -> tuple[float, float]:
    """Time span [s] of the loading part of an (oriented) log: start to peak displacement."""
    k = int(np.argmax(displacement_mm))
    return float(time_s[0]), float(time_s[k])


def pressure_warnings(pressure_time_s, pressure_kPa, window_s: tuple[float, float], *,
                      nominal_kPa: float, band_kPa: float, source: str) -> list[Warning_]:
    """``vacuum_mismatch`` and ``pressure_drift`` over the loading window (module docstring)."""
    t = np.asarray(pressure_time_s, float)
    p = np.asarray(pressure_kPa, float)
    sel = (t >= window_s[0]) & (t <= window_s[1])
    if sel.sum() < 2:  # sparse log: use the samples bracketing the window
        sel = (t >= t[max(np.searchsorted(t, window_s[0]) - 1, 0)]) & \
              (t <= t[min(np.searchsorted(t, window_s[1]), t.size - 1)])
    p = p[sel]
    if p.size == 0:
        return []
    out = []
    med = float(np.median(p))
    if abs(med - nominal_kPa) > band_kPa:
        out.append(_w("vacuum_mismatch",
                      f"{source}: median vacuum during loading {med:.1f} kPa differs from the "
                      f"manifest's vacuum_kPa = {nominal_kPa:g} kPa by {abs(med - nominal_kPa):.1f} kPa "
                      f"(band +-{band_kPa:g} kPa, ingest.pressure_band_kPa); check vacuum_kPa, the "
                      f"sensor and its calibration"))
    lo, hi = float(np.min(p)), float(np.max(p))
    if hi - lo > band_kPa:
        first, last = float(p[0]), float(p[-1])
        out.append(_w("pressure_drift",
                      f"{source}: vacuum changed by {hi - lo:.1f} kPa during loading ({first:.1f} -> "
                      f"{last:.1f} kPa, range {lo:.1f}..{hi:.1f}; band {band_kPa:g} kPa, "
                      f"ingest.pressure_band_kPa): the test did not hold one vacuum level"))
    return out


def pressure_coverage_warnings(pressure_time_s, frame_time_s, *, source: str,
                               min_fraction: float = 0.9,
                               max_gap_fraction: float = 0.1) -> list[Warning_]:
    """``pressure_coverage`` when the log misses part of the frames' span (module docstring)."""
    t = np.asarray(pressure_time_s, float)
    f = np.asarray(frame_time_s, float)
    if t.size == 0 or f.size < 2 or not f[-1] > f[0]:
        return []
    a, b = float(f[0]), float(f[-1])
    span = b - a
    covered = max(0.0, min(b, float(t[-1])) - max(a, float(t[0])))
    inside = np.concatenate([[max(a, float(t[0]))], t[(t > a) & (t < b)], [min(b, float(t[-1]))]])
    gap = float(np.max(np.diff(inside))) if covered > 0 else span
    spacing = float(np.median(np.diff(t))) if t.size >= 2 else span
    if covered < min_fraction * span:
        problem = f"covers {covered / span:.0%} of the frames' span ({t[0]:g} .. {t[-1]:g} s)"
    elif gap > max_gap_fraction * span and gap > 5.0 * spacing:  # a gap, not the sampling
        problem = f"has a gap of {gap:g} s"
    else:
        return []
    return [_w("pressure_coverage",
               f"{source}: the pressure log {problem}; the frames span {a:g} .. {b:g} s, so "
               f"the vacuum checks see only part of the test (check that the logger ran "
               f"through the test and the time unit of its header)")]


def load_gap_warnings(load_time_s, frame_time_s, *, source: str,
                      factor: float = 5.0) -> list[Warning_]:
    """``load_log_gap`` for the largest gap with frames inside (module docstring)."""
    t = np.asarray(load_time_s, float)
    f = np.asarray(frame_time_s, float)
    if t.size < 3 or f.size == 0:
        return []
    d = np.diff(t)
    wide = np.flatnonzero(d > factor * float(np.median(d)))
    inside = [(k, int(np.sum((f > t[k]) & (f < t[k + 1])))) for k in wide]
    inside = [(k, n) for k, n in inside if n]
    if not inside:
        return []
    k, n = max(inside, key=lambda kn: d[kn[0]])
    total = sum(n for _, n in inside)
    more = f" ({len(inside)} such gaps, {total} frames in all)" if len(inside) > 1 else ""
    return [_w("load_log_gap",
               f"{source}: the load log has a gap of {d[k]:g} s ({t[k]:g} .. {t[k + 1]:g} s; "
               f"it samples every {np.median(d):g} s) with {n} frame(s) inside{more}: their "
               f"load and displacement are interpolated across the gap, not measured")]


def duplicate_frame_warnings(frames, hashes, *, source: str) -> list[Warning_]:
    """``duplicate_frames`` when frames share a sha256 (module docstring)."""
    first: dict[str, str] = {}
    pairs = []
    for f, h in zip(frames, hashes):
        name = Path(f).name
        if h in first:
            pairs.append(f"{name} = {first[h]}")
        else:
            first[h] = name
    if not pairs:
        return []
    return [_w("duplicate_frames",
               f"{source}: {len(pairs)} frame(s) identical to an earlier one: "
               f"{', '.join(pairs[:5])}{' ...' if len(pairs) > 5 else ''} (a copied frame or a "
               f"symbolic link; the sequence does not advance there)")]


def initial_stiffness_Nmm2(displacement_mm, load_N, *, support_span_mm: float,
                           load_span_mm: float, fraction: float = 0.2) -> float:
    """Order-of-magnitude EI [N mm^2] from the first ``fraction`` of the loading branch.

    Least-squares slope k [N/mm] of total load over load-point displacement on the samples
    up to ``fraction`` of the peak displacement, then EI = k a^2 (3L - 4a) / 12 (load-point
    deflection of four-point bending, a = (L - load span) / 2). NaN when not computable.
    """
    d = np.asarray(displacement_mm, float)
    p = np.asarray(load_N, float)
    ok = np.isfinite(d) & np.isfinite(p)
    d, p = d[ok], p[ok]
    if d.size < 3:
        return float("nan")
    end = int(np.argmax(d)) + 1
    d, p = d[:end], p[:end]
    if d.size < 3 or not d[-1] > d[0]:
        return float("nan")
    sel = d <= d[0] + fraction * (d[-1] - d[0])
    if sel.sum() < 3:
        sel = np.arange(d.size) < 3
    dd, pp = d[sel], p[sel]
    if np.ptp(dd) <= 0:
        return float("nan")
    k = float(np.polyfit(dd, pp, 1)[0])
    a = 0.5 * (support_span_mm - load_span_mm)
    return k * a * a * (3.0 * support_span_mm - 4.0 * a) / 12.0


def stiffness_warnings(EI_Nmm2: float, expected_Nmm2: tuple[float, float], *, units: dict,
                       source: str) -> list[Warning_]:
    """``stiffness_range`` when the estimate lies outside ``expected_Nmm2`` (module docstring)."""
    lo, hi = expected_Nmm2
    if not np.isfinite(EI_Nmm2) or lo <= EI_Nmm2 <= hi:
        return []
    ratio = EI_Nmm2 / hi if EI_Nmm2 > hi else lo / EI_Nmm2 if EI_Nmm2 > 0 else float("inf")
    orders = np.log10(ratio) if np.isfinite(ratio) and ratio > 0 else float("inf")
    hint = ""
    if orders >= 2:
        hint = (f"; {orders:.1f} orders of magnitude off: check the units of the log (header units "
                f"load {units.get('load')!r}, displacement {units.get('displacement')!r}; e.g. 'kN' "
                f"over values in N gives 1000x)")
    return [_w("stiffness_range",
               f"{source}: initial flexural stiffness from the log EI ~ {EI_Nmm2:.3g} N mm^2 is "
               f"outside the expected {lo:.3g}..{hi:.3g} N mm^2 (ingest.stiffness_min_Nmm2 .. stiffness_max_Nmm2){hint}")]


def sign_warnings(sign_displacement: float, sign_load: float, *, source: str) -> list[Warning_]:
    """``displacement_sign`` / ``load_sign`` when the log was flipped (module docstring)."""
    out = []
    if sign_load < 0:
        out.append(_w("load_sign", f"{source}: the load is logged compression-negative; it is "
                                   f"stored negated so that compressive load is positive in every stage"))
    if sign_displacement < 0:
        out.append(_w("displacement_sign", f"{source}: the crosshead travel is logged negative; it "
                                           f"is stored negated so that downward travel is positive"))
    return out


def ingest_warnings(test_dir: Path, manifest: dict[str, Any], load_df, pressure_df, cfg,
                    hidden: list[str], frame_time_s=None) -> list[Warning_]:
    """Every warning of this module for one ingested (oriented) test, plus hidden files.

    ``cfg``: the ingest options (``pressure_band_kPa``, ``stiffness_min_Nmm2``,
    ``stiffness_max_Nmm2``); ``hidden``: hidden files that matched the frame pattern;
    ``frame_time_s``: the frames' times, for ``pressure_coverage``. Each warning is logged."""
    out: list[dict] = []
    if hidden:
        out.append({"code": "hidden_files", "message": (
            f"{test_dir / manifest['images']['folder']}: hidden file(s) matching images.pattern were "
            f"not taken as frames: {', '.join(hidden[:10])}{' ...' if len(hidden) > 10 else ''} "
            f"(e.g. macOS '._' copies; delete them from the copy)")})
    ll = str(test_dir / manifest["load_log"]["file"])
    pl = str(test_dir / manifest["pressure_log"]["file"])
    signs = load_df.attrs.get("signs", {})
    out += sign_warnings(signs.get("displacement", 1.0), signs.get("load", 1.0), source=ll)
    t = load_df["time_s"].to_numpy()
    d = load_df["displacement_mm"].to_numpy()
    p = load_df["load_N"].to_numpy()
    tp = pressure_df["time_s"].to_numpy()
    if t.size >= 2:
        out += pressure_warnings(tp, pressure_df["pressure_kPa"].to_numpy(),
                                 loading_window_s(t, d), nominal_kPa=float(manifest["vacuum_kPa"]),
                                 band_kPa=cfg.pressure_band_kPa, source=pl)
        g = manifest["geometry"]
        ei = initial_stiffness_Nmm2(d, p, support_span_mm=g["support_span_mm"],
                                    load_span_mm=g["load_span_mm"])
        out += stiffness_warnings(ei, (cfg.stiffness_min_Nmm2, cfg.stiffness_max_Nmm2),
                                  units=load_df.attrs.get("source_units", {}), source=ll)
    if frame_time_s is not None:
        out += load_gap_warnings(t, frame_time_s, source=ll)
        out += pressure_coverage_warnings(tp, frame_time_s, source=pl)
    for w in out:
        log.warning("%s", w["message"])
    return out
