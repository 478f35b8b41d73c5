"""Ingest stage: one raw-layout test folder -> ``results/ingest/<test>.nc`` (docs/design.md §4.2).

Reads (never writes) the folder: ``manifest.yaml`` (validated), the image sequence (checked
and hashed, referenced by path, not copied), the load log, the pressure log, the optional
timestamps file and video-gauge export. Frame times are synchronised to the load log and the
load and crosshead displacement are interpolated at every frame. The output is written
atomically with :func:`vppdic.io.write_dataset`; its provenance lists the sha256 of every raw
file read. Any problem raises ValueError naming the file and field, and leaves no output.

Every path of the manifest must stay inside the test folder (:mod:`vppdic.io.paths`); the
frames must be numbered without gaps (or ``images.allow_gaps`` with a timestamps file).
The load log is oriented by the single sign rule of
:func:`vppdic.mechanics.loadlog.detect_signs` (compressive load and downward crosshead travel
positive in every stage). Plausibility warnings (:mod:`vppdic.io.plausibility`, hidden files
that match the frame pattern) are stored in ``plausibility_warnings_json``.

:func:`run_ingest` is what the workflow runs: it also writes the per-test *record*
(``results/ingest/<test>.json``: status, error message, warnings, raw-file states for
:mod:`vppdic.io.fingerprint`). On a data error it writes the record with ``status:
failed`` and a stub ingest file (root attributes only, ``ingest_status = "failed"``), so that
one broken folder fails its own test without failing the workflow: the report and the
campaign check read the records.
"""
from __future__ import annotations

import json
import logging
import time
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from vppdic.config import IngestConfig
from vppdic.io import davis, davis_metadata
from vppdic.io.fingerprint import folder_states
from vppdic.io.images import (FrameInfo, check_numbering, check_sequence, hash_files,
                              hidden_matches, list_frames, natural_key, sha256_large)
from vppdic.io.loadlog import read_load_log
from vppdic.io.manifest import MANIFEST_NAME, check_roi_in_image, load_manifest
from vppdic.io.paths import check_files_inside, confined
from vppdic.io import plausibility
from vppdic.io.pressure import read_pressure_log
from vppdic.io.provenance import write_dataset
from vppdic.io.stage_files import check_output_path
from vppdic.io.sync import (SyncError, frame_times_from_rate, frame_times_from_stamps,
                            interpolate_at_frames)
from vppdic.io.tabular import LogFormatError, check_time, locate_table, parse_column
from vppdic.io.videogauge import read_video_gauge

log = logging.getLogger(__name__)


def _file_in(test_dir: Path, rel: str, field: str) -> Path:
    path = confined(test_dir, rel, field, source=test_dir / MANIFEST_NAME)
    if not path.is_file():
        raise ValueError(f"{path}: missing; expected the file named in manifest {field}")
    return path


def read_timestamps(path: Path, files: list[Path]) -> np.ndarray:
    """Per-frame times [s] from a ``file,time_s`` CSV; every image must appear exactly once."""
    table = locate_table(path)
    lower = [n.lower() for n in table.names]
    if "file" not in lower or "time_s" not in lower:
        raise LogFormatError(f"{path}: line {table.header_line}: header {table.names}; expected "
                             f"columns file,time_s")
    jf, jt = lower.index("file"), lower.index("time_s")
    t = parse_column(table, jt)
    by_name: dict[str, tuple[float, int]] = {}
    for line, row, ti in zip(table.row_lines, table.rows, t):
        name = row[jf]
        if Path(name).name != name:
            raise LogFormatError(f"{path}: line {line}: file {name!r} has a folder part; expected "
                                 f"the bare file name of a frame")
        if name in by_name:
            raise LogFormatError(f"{path}: line {line}: file {name!r} listed twice (first at "
                                 f"line {by_name[name][1]}); expected one row per image")
        if np.isnan(ti):
            raise LogFormatError(f"{path}: line {line}: column 'time_s' is empty for {name!r}; "
                                 f"expected a time in s")
        by_name[name] = (float(ti), line)
    missing = [f.name for f in files if f.name not in by_name]
    if missing:
        raise LogFormatError(f"{path}: no time for image(s) {', '.join(missing[:5])}"
                             f"{' ...' if len(missing) > 5 else ''}; expected one row per image")
    extra = sorted(set(by_name) - {f.name for f in files}, key=natural_key)
    if extra:
        raise LogFormatError(f"{path}: line {by_name[extra[0]][1]}: file {extra[0]!r} is not in the "
                             f"image sequence; expected only names of existing frames")
    stamps = np.array([by_name[f.name][0] for f in files])
    check_time(path, stamps, [by_name[f.name][1] for f in files], name="frame time")
    return stamps


def _var(dim: str, values, units: str, long_name: str) -> xr.Variable:
    return xr.Variable(dim, values, {"units": units, "long_name": long_name})


def build_dataset(test_dir: Path, manifest: dict[str, Any], frames: list[Path], hashes: list[str],
                  frame_time_s: np.ndarray, load_df, pressure_df, info, vg_df=None, *,
                  pixel_size_mm: float | None = None, warnings: list[dict] | None = None) -> xr.Dataset:
    """Assemble the ingest dataset per the data contract (see the module docstring)."""
    t = load_df["time_s"].to_numpy()
    f_load = interpolate_at_frames(t, load_df["load_N"].to_numpy(), frame_time_s,
                                   source=str(test_dir / manifest["load_log"]["file"]))
    f_disp = interpolate_at_frames(t, load_df["displacement_mm"].to_numpy(), frame_time_s,
                                   source=str(test_dir / manifest["load_log"]["file"]))
    data = {
        "frame_path": _var("frame", np.array([str(f) for f in frames], dtype=object), "1",
                           "image file path (from the working directory)"),
        "frame_sha256": _var("frame", np.array(hashes, dtype=object), "1", "sha256 of the image file"),
        "frame_time_s": _var("frame", frame_time_s, "s", "frame time on the load-log clock"),
        "frame_load_N": _var("frame", f_load, "N", "load at the frame time (interpolated)"),
        "frame_displacement_mm": _var("frame", f_disp, "mm",
                                      "crosshead displacement at the frame time (interpolated)"),
        "time_s": _var("sample", load_df["time_s"].to_numpy(copy=True), "s", "load-log time"),
        "displacement_mm": _var("sample", load_df["displacement_mm"].to_numpy(copy=True), "mm",
                                "crosshead displacement"),
        "load_N": _var("sample", load_df["load_N"].to_numpy(copy=True), "N", "load"),
        "pressure_time_s": _var("psample", pressure_df["time_s"].to_numpy(copy=True), "s",
                                "pressure-log time"),
        "pressure_kPa": _var("psample", pressure_df["pressure_kPa"].to_numpy(copy=True), "kPa",
                             "vacuum (gauge, below ambient)"),
    }
    if vg_df is not None:
        names = [ln["name"] for ln in manifest["video_gauge"]["lines"]]
        data["videogauge_time_s"] = _var("vgsample", vg_df["time_s"].to_numpy(copy=True), "s",
                                         "video-gauge time")
        data["videogauge_strain"] = xr.Variable(
            ("vgsample", "vgline"), vg_df[names].to_numpy(copy=True),
            {"units": "1", "long_name": "video-gauge axial strain per line"})
    ds = xr.Dataset(data, coords={"frame": np.arange(len(frames))})
    if vg_df is not None:
        ds = ds.assign_coords(vgline=np.array(names, dtype=object))
    g, cam = manifest["geometry"], manifest["camera"]
    ds.attrs.update({
        "test_id": manifest["test_id"], "test_folder": str(test_dir),
        "manifest_json": json.dumps(manifest, sort_keys=True),
        "vacuum_kPa": float(manifest["vacuum_kPa"]),
        **{k: float(g[k]) for k in ("width_mm", "height_mm", "length_mm", "support_span_mm",
                                    "load_span_mm")},
        "pixel_size_mm": float(cam["pixel_size_mm"] if pixel_size_mm is None else pixel_size_mm),
        "roi_px_json": json.dumps({k: int(manifest["roi"][k]) for k in
                                   ("x_min_px", "x_max_px", "y_min_px", "y_max_px")}),
        "origin_x_px": float(manifest["specimen_origin_px"]["x_px"]),
        "origin_y_px": float(manifest["specimen_origin_px"]["y_px"]),
        "image_shape_json": json.dumps(list(info.shape)), "bit_depth": int(info.bit_depth),
        "load_log_dropped_rows": int(load_df.attrs.get("dropped_rows", 0)),
        "pressure_log_dropped_rows": int(pressure_df.attrs.get("dropped_rows", 0)),
        "videogauge_dropped_rows": (int(vg_df.attrs.get("dropped_rows", 0))
                                    if vg_df is not None else 0),
        "load_log_source_units_json": json.dumps(load_df.attrs.get("source_units", {})),
        "load_log_metadata_json": json.dumps(load_df.attrs.get("metadata", {})),
        "load_log_signs_json": json.dumps(load_df.attrs.get("signs", {"displacement": 1.0, "load": 1.0})),
        "ingest_status": "ok",
        "plausibility_warnings_json": json.dumps(warnings or []),
    })
    return ds


def orient_load_log(load_df):
    """The load log with the sign rule applied (module docstring); signs in ``attrs["signs"]``."""
    from vppdic.mechanics.loadlog import detect_signs

    d = load_df["displacement_mm"].to_numpy()
    p = load_df["load_N"].to_numpy()
    sd, sp = detect_signs(d, p) if d.size else (1.0, 1.0)
    out = load_df.copy()
    out["displacement_mm"] = d * sd
    out["load_N"] = p * sp
    out.attrs = dict(load_df.attrs, signs={"displacement": float(sd), "load": float(sp)})
    return out


def resolve_davis_metadata(manifest: dict[str, Any], manifest_times_s, seq, frames: list[Path],
                           source: Path) -> tuple[np.ndarray, float, list[str]]:
    """Frame times and pixel size of DaVis frames, the manifest overriding what DaVis stored.

    Returns ``(frame_time_s, pixel_size_mm, mismatch notes)``; each note is logged as a
    warning (and stored in the ingest file by :func:`add_davis_metadata`).
    """
    cam = manifest["camera"]
    px, notes = davis_metadata.resolve_pixel_size(cam.get("pixel_size_mm"), seq, frames, source)
    ft, tnotes = davis_metadata.resolve_frame_times(manifest_times_s, cam.get("first_frame_time_s"),
                                                    seq, frames, source)
    notes += tnotes
    i0 = seq.intensity[0]
    k = next((i for i, s in enumerate(seq.intensity) if s != i0), None)
    if k is not None:
        notes.append(f"{frames[k]}: DaVis intensity scale {seq.intensity[k]} differs from "
                     f"{i0} of {frames[0].name} (ZNSSD is insensitive to it)")
    for n in notes:
        log.warning("%s", n)
    return ft, px, notes


def add_davis_metadata(ds: xr.Dataset, seq, notes: list[str]) -> None:
    """What DaVis stored, beside the values used: intensity scale, calibration, times."""
    i0 = seq.intensity[0]
    ds["davis_frame_time_s"] = _var("frame", seq.time_s, "s",
                                    "DaVis acquisition time since the recording start (AcqTimeSeries)")
    ds.attrs.update({
        "image_format": "davis",
        "davis_intensity_slope": float(i0.slope), "davis_intensity_offset": float(i0.offset),
        "davis_intensity_unit": i0.unit,
        "davis_pixel_size_mm": float(seq.pixel_size_mm[0]),
        "metadata_mismatch_json": json.dumps(notes),
    })


def check_finite_metadata(frame_time_s, pixel_size_mm, frames: list[Path], source: Path) -> None:
    """Frame times and pixel size taken from image metadata must be finite numbers."""
    ft = np.asarray(frame_time_s, dtype=float)
    bad = np.flatnonzero(~np.isfinite(ft))
    if bad.size:
        raise ValueError(f"{frames[int(bad[0])]}: frame time {ft[int(bad[0])]} from the image "
                         f"metadata; expected a finite time in s (give camera.timestamps_file or "
                         f"frame_rate_Hz in {source.name})")
    if pixel_size_mm is None or not np.isfinite(pixel_size_mm) or pixel_size_mm <= 0:
        raise ValueError(f"{frames[0]}: pixel size {pixel_size_mm} mm from the image metadata; "
                         f"expected a positive finite size (give camera.pixel_size_mm in "
                         f"{source.name})")


def ingest_test(test_dir: str | Path, out_nc: str | Path, *, config: IngestConfig | None = None,
                hash_workers: int = 2, test_id: str | None = None) -> Path:
    """Validate and synchronise one test folder; write ``out_nc`` (atomically) and return it.

    ``hash_workers`` threads hash the image files (a runtime setting: it changes nothing in the
    result, so it is not part of ``config``). ``test_id``: when given (the workflow passes the
    folder name), the manifest's ``test_id`` must equal it."""
    check_output_path(out_nc, raw_folder=test_dir, kind="ingest")
    cfg = config or IngestConfig()
    test_dir = Path(test_dir)
    t0 = time.perf_counter()
    manifest = load_manifest(test_dir, folder_name=test_id)
    raw_files: dict[str, Path] = {"manifest": test_dir / MANIFEST_NAME}
    im = manifest["images"]
    source = test_dir / MANIFEST_NAME
    hidden: list[str] = []
    if "set" in im:
        confined(test_dir, im["set"], "images.set", source=source)
        frames = davis.set_frames(test_dir, im["set"], im["count"])
        check_files_inside(test_dir, frames, "images.set", source=source)
    else:
        img_dir = confined(test_dir, im["folder"], "images.folder", source=source)
        frames = list_frames(img_dir, im["pattern"], im["count"])
        check_files_inside(test_dir, frames, "images.pattern", source=source)
        hidden = hidden_matches(img_dir, im["pattern"])
    check_numbering(frames, allow_gaps=bool(im.get("allow_gaps", False)))
    if "set" in im and davis.set_folder(test_dir, im["set"]).with_suffix(".set").is_file():
        raw_files["davis_set"] = davis.set_folder(test_dir, im["set"]).with_suffix(".set")
    dv = None
    if davis.is_davis_image(frames[0]):
        dv = davis_metadata.read_sequence(frames)  # every frame decoded once (no cheap header)
        info = FrameInfo(frames[0], dv.shape, dv.bit_depth)
    else:
        info = check_sequence(frames, decode=str(cfg.decode_frames))
    check_roi_in_image(manifest, info.shape, source=test_dir / MANIFEST_NAME)

    ll = manifest["load_log"]
    raw_files["load_log"] = _file_in(test_dir, ll["file"], "load_log.file")
    load_df = orient_load_log(read_load_log(raw_files["load_log"], encoding=ll.get("encoding"),
                                            columns=ll.get("columns")))
    pl = manifest["pressure_log"]
    raw_files["pressure_log"] = _file_in(test_dir, pl["file"], "pressure_log.file")
    cal = pl.get("calibration", {})
    pressure_df = read_pressure_log(raw_files["pressure_log"], quantity=pl["quantity"],
                                    slope_kPa_per_V=cal.get("slope_kPa_per_V"),
                                    offset_kPa=cal.get("offset_kPa", 0.0), encoding=pl.get("encoding"))
    cam = manifest["camera"]
    if "timestamps_file" in cam:
        raw_files["timestamps"] = _file_in(test_dir, cam["timestamps_file"], "camera.timestamps_file")
        ft = frame_times_from_stamps(read_timestamps(raw_files["timestamps"], frames),
                                     cam.get("first_frame_time_s"))
    elif "frame_rate_Hz" in cam:
        ft = frame_times_from_rate(len(frames), cam["frame_rate_Hz"], cam["first_frame_time_s"])
    else:
        ft = None
    pixel_size_mm, notes = cam.get("pixel_size_mm"), []
    if dv is not None:
        ft, pixel_size_mm, notes = resolve_davis_metadata(manifest, ft, dv, frames, test_dir / MANIFEST_NAME)
        check_finite_metadata(ft, pixel_size_mm, frames, source)
    elif ft is None or pixel_size_mm is None:
        raise ValueError(f"{test_dir / MANIFEST_NAME}: field camera."
                         f"{'pixel_size_mm' if pixel_size_mm is None else 'frame_rate_Hz'}: missing; "
                         f"expected it to be given ({frames[0].suffix} frames store no "
                         f"{'calibration' if pixel_size_mm is None else 'acquisition times'})")
    vg_df = None
    if "video_gauge" in manifest:
        raw_files["video_gauge"] = _file_in(test_dir, manifest["video_gauge"]["file"], "video_gauge.file")
        vg_df = read_video_gauge(raw_files["video_gauge"], manifest["video_gauge"])
    warnings = plausibility.ingest_warnings(test_dir, manifest, load_df, pressure_df, cfg,
                                            hidden, frame_time_s=ft)
    t_checked = time.perf_counter()

    hashes = hash_files(frames, workers=hash_workers, progress=len(frames) > 50)
    for w in plausibility.duplicate_frame_warnings(frames, hashes,
                                                   source=str(Path(frames[0]).parent)):
        log.warning("%s", w["message"])
        warnings.append(w)
    inputs = {str(p): sha256_large(p) for p in raw_files.values()}
    inputs.update({str(f): h for f, h in zip(frames, hashes)})
    t_hashed = time.perf_counter()
    try:
        ds = build_dataset(test_dir, manifest, frames, hashes, ft, load_df, pressure_df, info, vg_df,
                           pixel_size_mm=pixel_size_mm, warnings=warnings)
    except SyncError as exc:
        raise SyncError(f"{test_dir}: {exc}") from None
    if dv is not None:
        add_davis_metadata(ds, dv, notes)
    write_dataset(ds, out_nc, config={"ingest": cfg.to_dict()}, inputs=inputs)
    log.info("%s: %d frames %s %d-bit; checks %.2f s, hashing %.2f s, write %.2f s", test_dir,
             len(frames), info.shape, info.bit_depth, t_checked - t0, t_hashed - t_checked,
             time.perf_counter() - t_hashed)
    return Path(out_nc)


def _record_files(test_dir: Path, inputs: dict[str, str]) -> dict[str, dict]:
    """States of the raw files read (relative paths) with their sha256 from ingestion."""
    states = folder_states(test_dir, list(inputs), small_bytes=0)
    for rel, st in states.items():
        st["sha256"] = inputs.get(str(test_dir / rel), st.get("sha256"))
    return states


def write_record(path: str | Path, record: dict[str, Any]) -> Path:
    """Write a per-test ingest record (JSON) atomically."""
    from vppdic.io.provenance import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(record, indent=1, sort_keys=True), encoding="utf-8")
    return Path(path)


def run_ingest(test_dir: str | Path, out_nc: str | Path, record_json: str | Path, *,
               config: IngestConfig | None = None, test_id: str | None = None,
               hash_workers: int = 2) -> dict[str, Any]:
    """:func:`ingest_test` that never fails on bad data: writes ``out_nc`` and the record.

    On success the record holds ``status: ok``, the warnings and the raw-file states; on a
    data error (any exception of the readers and checks) ``status: failed`` and the one-line
    message, and ``out_nc`` is a stub whose root attributes say so. Returns the record.
    """
    test_dir = Path(test_dir)
    tid = test_id or test_dir.name
    # a wrong output path is the caller's error, not the data's
    check_output_path(out_nc, raw_folder=test_dir, kind="ingest")
    check_output_path(record_json, raw_folder=test_dir)
    try:
        ingest_test(test_dir, out_nc, config=config, test_id=test_id, hash_workers=hash_workers)
    except (KeyboardInterrupt, MemoryError):
        raise
    except Exception as exc:  # noqa: BLE001 - one broken folder must fail alone
        if isinstance(exc, (ValueError, OSError)):
            message = str(exc)
        else:
            log.exception("unexpected error ingesting %s", test_dir)
            message = (f"{test_dir}: unexpected {type(exc).__name__}: {exc} (this input is not "
                       f"handled by vppdic; please report it with the folder)")
        log.error("%s", message)
        stub = xr.Dataset(attrs={"test_id": tid, "test_folder": str(test_dir),
                                 "ingest_status": "failed", "ingest_error": message})
        write_dataset(stub, out_nc, config={"ingest": (config or IngestConfig()).to_dict()})
        record = {"test_id": tid, "folder": str(test_dir), "status": "failed", "stage": "ingest",
                  "error": message, "warnings": [], "files": {}}
        write_record(record_json, record)
        return record
    with xr.open_dataset(out_nc, engine="h5netcdf") as ds:
        warnings = json.loads(ds.attrs.get("plausibility_warnings_json", "[]"))
        inputs = json.loads(ds.attrs.get("input_sha256_json", "{}"))
    record = {"test_id": tid, "folder": str(test_dir), "status": "ok", "stage": "ingest",
              "error": "", "warnings": warnings, "files": _record_files(test_dir, inputs)}
    write_record(record_json, record)
    return record
