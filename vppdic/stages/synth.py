"""Synth stage: render a scene into a raw-layout test folder (docs/design.md §4.1).

``render_scene(scene_path, out_dir, *, threads)`` writes ``images/frame_NNNN.tif``,
``load.csv``, ``pressure.csv``, ``videogauge.csv`` (beam scenes), ``truth.nc`` and, last,
``manifest.yaml`` into a hidden temporary folder beside ``out_dir`` and renames it onto
``out_dir`` only when everything is written, so a killed job leaves nothing to trust.
"""
from __future__ import annotations

import logging
import os
import shutil
from pathlib import Path

import numpy as np
import tifffile
import xarray as xr
import yaml
from tqdm import tqdm

from vppdic import units
from vppdic.io import write_dataset
from vppdic.io.stage_files import Kind, is_result_file
from vppdic.synth import beam as _beam
from vppdic.synth import logs
from vppdic.synth.scene import Scene, load_scene

log = logging.getLogger(__name__)

GAUGE_Y_MM = (15.0, 0.0, -15.0)


def default_roi(scene: Scene) -> dict[str, int]:
    """DIC ROI in frame-0 pixels: the beam face inset 6 px within +-62.5 mm of midspan (the
    paper's 125 mm window) for beam scenes; else the image inset by 20 px plus the motion."""
    rows, cols = scene.shape
    if scene.kind == "beam":
        half_h = 0.5 * scene.specimen["height_mm"] / scene.pixel_size_mm - 6
        half_w = min(62.5 / scene.pixel_size_mm, scene.origin_x_px - 16, cols - 17 - scene.origin_x_px)
        return {"x_min_px": int(np.ceil(scene.origin_x_px - half_w)), "x_max_px": int(np.floor(scene.origin_x_px + half_w)),
                "y_min_px": int(np.ceil(scene.origin_y_px - half_h)), "y_max_px": int(np.floor(scene.origin_y_px + half_h))}
    inset = int(np.ceil(20 + scene._motion_margin_px()))
    return {"x_min_px": inset, "x_max_px": cols - 1 - inset, "y_min_px": inset, "y_max_px": rows - 1 - inset}


def _test_times(scene: Scene) -> np.ndarray:
    t = scene.spec.get("test", {})
    rate = float(t.get("log_rate_Hz", 10.0))
    t_end = scene.test.t_end_s if scene.test is not None else float(scene.frame_times_s[-1]) + 1.0
    t_end = max(t_end, float(scene.frame_times_s[-1]) + 1.0 / rate)
    return np.arange(0.0, t_end + 0.5 / rate, 1.0 / rate)


def _load_log(scene: Scene, rng) -> str:
    t = _test_times(scene)
    test = scene.spec.get("test", {})
    if scene.test is not None:
        st = scene.test.state(t)
        ext, load = st["crosshead_mm"], st["load_N"]
    else:
        ext, load = np.zeros_like(t), np.zeros_like(t)
    load = load + float(test.get("load_noise_N", 0.05)) * rng.standard_normal(t.shape)
    meta = {"Test name": (scene.name,), "Specimen": (scene.specimen["type"],),
            "Method": ("four-point bending (synthetic vppdic scene)",),
            "Rate": (test.get("crosshead_rate_mm_per_min", 10.0), "mm/min"),
            "Support span": (scene.specimen["support_span_mm"], "mm"),
            "Sample rate": (test.get("log_rate_Hz", 10.0), "Hz")}
    return logs.load_log_csv(t, ext, load, meta)


def _pressure_log(scene: Scene, rng) -> str:
    test = scene.spec.get("test", {})
    rate = float(test.get("pressure_rate_Hz", 1.0))
    t_end = float(_test_times(scene)[-1])
    t = np.arange(0.0, t_end + 0.5 / rate, 1.0 / rate)
    p = scene.specimen["vacuum_kPa"] + float(test.get("pressure_noise_kPa", 0.2)) * rng.standard_normal(t.shape)
    return logs.pressure_csv(t, p)


def _gauge(scene: Scene, rng) -> tuple[str, dict]:
    vg = scene.spec.get("video_gauge", {})
    rate = float(vg.get("rate_Hz", 1.0))
    t = np.arange(0.0, scene.test.t_end_s + 0.5 / rate, 1.0 / rate)
    y = [float(v) for v in vg.get("y_mm", GAUGE_Y_MM)]
    x0, x1 = float(vg.get("x_from_mm", -40.0)), float(vg.get("x_to_mm", 40.0))
    strain = logs.video_gauge_table(scene.test, t, y, x0, x1, float(vg.get("noise", 1e-4)), rng)
    lines = [{"name": n, "column": f"{n.capitalize()} strain", "y_mm": yy, "x_from_mm": x0, "x_to_mm": x1}
             for n, yy in zip(("top", "middle", "bottom"), y)]
    return logs.video_gauge_csv(t, strain), {"file": "videogauge.csv", "time_column": "Time (s)", "lines": lines}


def truth_dataset(scene: Scene, roi: dict[str, int], *, step_px: int = 8,
                  max_values: int = 1_000_000) -> xr.Dataset:
    """Exact truth: per-frame beam state, the load-displacement curve with its equivalent
    tangent EI, and u, v, exx, eyy, exy (image frame) on a grid of frame-0 pixels in the ROI
    (step doubled until grid points x frames <= ``max_values``; any other point: use
    :meth:`Scene.truth_displacement`)."""
    w, h = roi["x_max_px"] - roi["x_min_px"] + 1, roi["y_max_px"] - roi["y_min_px"] + 1
    while np.ceil(w / step_px) * np.ceil(h / step_px) * scene.n_frames > max_values:
        step_px *= 2
    gx = np.arange(roi["x_min_px"], roi["x_max_px"] + 1, step_px, dtype=float)
    gy = np.arange(roi["y_min_px"], roi["y_max_px"] + 1, step_px, dtype=float)
    X, Y = np.meshgrid(gx, gy)
    n = scene.n_frames
    fields = {k: np.empty((n, gy.size, gx.size)) for k in ("u", "v", "exx", "eyy", "exy")}
    for f in range(n):
        fields["u"][f], fields["v"][f] = scene.truth_displacement(f, X, Y)
        fields["exx"][f], fields["eyy"][f], fields["exy"][f] = scene.truth_strain(f, X, Y)
    dims = ("frame", "y", "x")
    meta = {"u": ("px", "exact displacement along columns from frame 0"),
            "v": ("px", "exact displacement along rows from frame 0"),
            "exx": ("1", "exact small strain xx (image frame)"), "eyy": ("1", "exact small strain yy (image frame)"),
            "exy": ("1", "exact small shear strain xy (image frame)")}
    ds = xr.Dataset({k: (dims, fields[k], {"units": meta[k][0], "long_name": meta[k][1]}) for k in fields},
                    coords={"frame": np.arange(n), "y": ("y", gy, {"units": "px"}), "x": ("x", gx, {"units": "px"})})
    ds["frame_time_s"] = ("frame", scene.frame_times_s, {"units": "s", "long_name": "frame time on the load-log clock"})
    ds.attrs.update({"scene": scene.name, "deformation_kind": scene.kind, "grid_step_px": step_px, "pixel_size_mm": scene.pixel_size_mm,
                     "origin_x_px": scene.origin_x_px, "origin_y_px": scene.origin_y_px,
                     "scene_json": scene.summary_json(), "effects_json": str(scene.effects)})
    if scene.test is None:
        return ds
    test = scene.test
    st = test.state(scene.frame_times_s)
    per_frame = {
        "crosshead_mm": ("mm", "crosshead (load-point) displacement"), "load_N": ("N", "total load P"),
        "moment_Nmm": ("N mm", "constant-region moment M = P a / 2"),
        "curvature_per_mm": ("1/mm", "curvature of the constant-moment region"),
        "neutral_axis_mm": ("mm", "neutral-axis height above mid-height"),
        "thinning_zone_mm": ("mm", "height loss of the bottom thinning zone"),
        "midspan_deflection_mm": ("mm", "midspan deflection"),
        "rigid_v_mm": ("mm", "rigid downward translation seen by the camera")}
    for k, (u_, ln) in per_frame.items():
        ds[k] = ("frame", st[k], {"units": u_, "long_name": ln})
    kins = [scene.beam_kinematics(f) for f in range(n)]
    ds["thinning_mm"] = ("frame", [k.thinning_mm for k in kins],
                         {"units": "mm", "long_name": "height loss = -integral of eyy over the height"})
    ds["top_strain"] = ("frame", [k.top_strain for k in kins], {"units": "1", "long_name": "axial strain at the top fibre"})
    ds["bottom_strain"] = ("frame", [k.bottom_strain for k in kins], {"units": "1", "long_name": "axial strain at the bottom fibre"})
    d = np.linspace(0.0, test.max_crosshead_mm, 361)
    M = test.geometry.moment_at_crosshead(test.law, d)
    ds["curve_crosshead_mm"] = ("curve", d, {"units": "mm", "long_name": "crosshead displacement (loading)"})
    ds["curve_load_N"] = ("curve", 2 * M / test.geometry.a_mm, {"units": "N", "long_name": "exact load (loading)"})
    ds["curve_tangent_EI_Nmm2"] = ("curve", test.geometry.equivalent_tangent_EI(test.law, M),
                                   {"units": units.N_MM2, "long_name": "equivalent tangent EI = dP/d(delta) a^2 (3L-4a)/12"})
    b = scene.deformation
    lo, hi = float(b.get("fit_from_mm", 45.0)), float(b.get("fit_to_mm", 90.0))
    reading = str(b.get("ei_p_reading", "secant" if isinstance(test.law, _beam.SaturatingLaw) else "tangent"))
    if isinstance(test.law, _beam.SaturatingLaw):
        law_attrs = {"law": "saturating (Kondner hyperbola, vppdic.synth.beam.SaturatingLaw)",
                     "law_M_u_Nmm": test.law.M_u_Nmm, "law_exponent": test.law.exponent}
    else:
        law_attrs = {"law": "smooth-bilinear hyperbola (vppdic.synth.beam.SectionLaw)",
                     "law_EI_pp_Nmm2": test.law.EI_pp_Nmm2, "law_sharpness": test.law.sharpness}
    ds.attrs.update({
        "EI_i_Nmm2": float(b["EI_i_Nmm2"]), "EI_p_Nmm2": float(b["EI_p_Nmm2"]),
        "EI_p_reading": reading, "EI_p_fit_from_mm": lo, "EI_p_fit_to_mm": hi,
        **law_attrs, "law_EI_i_Nmm2": test.law.EI_i_Nmm2, "law_M0_Nmm": test.law.M0_Nmm,
        "EI_p_tangent_Nmm2": test.geometry.fitted_EI(test.law, lo, hi),
        "EI_p_secant_Nmm2": test.geometry.secant_EI(test.law, test.max_crosshead_mm),
        "EI_p_fitted_Nmm2": test.geometry.read_EI_p(test.law, reading, end_mm=test.max_crosshead_mm,
                                                    fit_from_mm=lo, fit_to_mm=hi),
        "support_span_mm": test.geometry.support_span_mm, "a_mm": test.geometry.a_mm,
        "poisson": test.poisson, "thinning_length_mm": test.thinning_length_mm,
        "hold_s": test.hold_s, "rate_mm_per_s": test.rate_mm_per_s, "t_end_s": test.t_end_s})
    return ds


def manifest(scene: Scene, roi: dict[str, int], video_gauge: dict | None) -> dict:
    s = scene.specimen
    m = {"test_id": scene.name,
         "specimen": {"type": s["type"], "skin_thickness_mm": float(s["skin_thickness_mm"])},
         "vacuum_kPa": float(s["vacuum_kPa"]),
         "geometry": {k: float(s[k]) for k in ("length_mm", "width_mm", "height_mm", "support_span_mm", "load_span_mm")},
         "camera": {"pixel_size_mm": scene.pixel_size_mm, "frame_rate_Hz": scene.frame_rate_Hz,
                    "first_frame_time_s": scene.first_frame_time_s},
         "images": {"folder": "images", "pattern": "*.tif", "count": scene.n_frames},
         "roi": roi,
         "specimen_origin_px": {"x_px": scene.origin_x_px, "y_px": scene.origin_y_px},
         "load_log": {"file": "load.csv"},
         "pressure_log": {"file": "pressure.csv", "quantity": "kPa"}}
    if video_gauge:
        m["video_gauge"] = video_gauge
    m["notes"] = f"synthetic scene {scene.name} rendered by vppdic.synth; exact truth in truth.nc"
    return m


#: the ground truth a render writes beside its frames
TRUTH = Kind("vppdic synth SCENE --out DIR (DIR/truth.nc)", attrs=("scene", "deformation_kind"))


def is_synthetic_render(folder: str | os.PathLike) -> bool:
    """True if ``folder`` holds a render of :func:`render_scene` (its ``truth.nc`` carries the
    scene name and deformation kind, which no lab folder has)."""
    return is_result_file(Path(folder) / "truth.nc", TRUTH)


def check_render_target(out_dir: str | os.PathLike, *, owned: bool = False) -> Path:
    """Refuse (``ValueError``) an output folder that rendering would destroy: a file, the working
    folder or one that holds it, or an existing folder that is neither empty nor an earlier
    render (a lab test folder, a results tree...). Rendering replaces the folder as a whole.

    ``owned=True``: the caller owns the folder and what is left in it (the workflow's
    ``results/synthetic/<scene>``, whose declared outputs Snakemake removes before a re-render
    but not an undeclared ``videogauge.csv``), so only the first two are refused."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"{out}: is a file; expected the folder to render the scene into")
    if not out.exists():
        return out
    here = Path.cwd().resolve()
    if out.resolve() == here or out.resolve() in here.parents:
        raise ValueError(f"{out}: is the working folder or holds it; a render replaces its "
                         f"folder as a whole: give a new folder (e.g. results/synthetic/<scene>)")
    if not owned and any(out.iterdir()) and not is_synthetic_render(out):
        raise ValueError(f"{out}: exists and is not an earlier synthetic render (no truth.nc "
                         f"written by vppdic synth); a render replaces its folder as a whole, so "
                         f"it is refused here: give a new or empty folder")
    return out


def render_scene(scene_path: str | os.PathLike, out_dir: str | os.PathLike, *, threads: int = 1,
                 owned: bool = False) -> Path:
    """Render ``scene_path`` (YAML) into the raw-layout folder ``out_dir`` (replaced atomically).

    ``out_dir`` must be new, empty or an earlier render (:func:`check_render_target`): any
    other folder, a lab test folder above all, is refused before anything is rendered;
    ``owned=True`` (the workflow) replaces whatever its own output folder holds."""
    import numba

    out = check_render_target(out_dir, owned=owned)
    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    scene = load_scene(scene_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.parent / f".{out.name}.tmp-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    (tmp / "images").mkdir(parents=True)
    try:
        roi = scene.spec.get("roi") or default_roi(scene)
        rng = np.random.default_rng([scene.seed, 7])
        for f in tqdm(range(scene.n_frames), desc=f"synth {scene.name}", unit="frame", disable=None):
            img = scene.to_camera(scene.render_frame(f))
            tifffile.imwrite(tmp / "images" / f"frame_{f:04d}.tif", img)
            if (f + 1) % max(1, scene.n_frames // 10) == 0:
                log.info("%s: frame %d/%d rendered", scene.name, f + 1, scene.n_frames)
        (tmp / "load.csv").write_text(_load_log(scene, rng), encoding="utf-8")
        (tmp / "pressure.csv").write_text(_pressure_log(scene, rng), encoding="utf-8")
        vg = None
        if scene.test is not None:
            text, vg = _gauge(scene, rng)
            (tmp / "videogauge.csv").write_text(text, encoding="utf-8")
        write_dataset(truth_dataset(scene, roi), tmp / "truth.nc", config=scene.spec, inputs=[scene_path])
        (tmp / "manifest.yaml").write_text(yaml.safe_dump(manifest(scene, roi, vg), sort_keys=False), encoding="utf-8")
        if out.exists():
            shutil.rmtree(out)
        os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    log.info("rendered %s: %d frames into %s", scene.name, scene.n_frames, out)
    return out
