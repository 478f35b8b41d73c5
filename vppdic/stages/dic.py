"""DIC stage: ``results/ingest/<test>.nc`` -> ``results/dic/<test>.nc`` (docs/design.md §1, Table III).

Reads the frame paths, times, ROI and camera attributes of the ingest file, correlates every
frame to frame 0 (:class:`vppdic.dic.sequence.SequenceRun`) and writes dims (frame, y, x) with
``u, v`` [px] (plus the affine gradients), ``zncc``, ``status``, ``iterations`` and
``frame_time_s``, with provenance (input hashes = the frames' sha256 recorded at ingestion).

The result is streamed: each frame is written to the netCDF file (HDF5 chunks of one frame)
as soon as it is correlated and then dropped, so memory does not grow with the number of
frames; the file appears under its final name only when complete (atomic rename). Merging
frame chunks copies one chunk file at a time, likewise flat in memory.
"""
from __future__ import annotations

import json
import logging
from itertools import chain
from pathlib import Path
from typing import Iterable

import numpy as np

from vppdic.config import DicConfig
from vppdic.io.framestream import write_frame_blocks

log = logging.getLogger(__name__)

_INGEST_ATTRS = ("pixel_size_mm", "origin_x_px", "origin_y_px", "test_id")
_PROVENANCE = ("vppdic_version", "git_commit", "config_json", "input_sha256_json",
               "created_utc", "python_version")


def run_dic(ingest_nc: str | Path, out_nc: str | Path, *, config: DicConfig,
            threads: int | None = None, frames: tuple[int, int] | None = None) -> Path:
    """Correlate one test. ``frames=(start, stop)`` writes only those frames (workflow chunks);
    warm starts restart every ``config.restart_every_frames`` frames in chunked and unchunked
    runs alike, and chunks (``config.frames_per_chunk``, a multiple of it) start at restarts,
    so chunks reproduce the unchunked result exactly. Frames are written in blocks of
    8 as they are correlated (memory flat in frames)."""
    from vppdic.dic.sequence import SequenceRun
    from vppdic.io import sha256_file
    from vppdic.io.images import read_frame
    from vppdic.io.provenance import atomic_path, provenance_attrs
    from vppdic.io.stage_files import check_output_path, load_stage_file

    check_output_path(out_nc, [ingest_nc], kind="dic")
    ing = load_stage_file(ingest_nc, "ingest")
    for name in ("frame_path",):
        if name not in ing:
            raise ValueError(f"{ingest_nc}: no variable {name!r}; re-run the ingest stage")
    paths = [str(p) for p in ing["frame_path"].values]
    times = ing["frame_time_s"].values if "frame_time_s" in ing else None
    roi = json.loads(ing.attrs["roi_px_json"]) if "roi_px_json" in ing.attrs else None
    log.info("dic %s: %d frames, roi %s, threads %s", ingest_nc, len(paths), roi, threads)
    mask = None
    if config.face_mask and all(k in ing.attrs for k in ("height_mm", "pixel_size_mm",
                                                          "origin_y_px")) and paths:
        from vppdic.dic.grid import face_mask

        mask = face_mask(read_frame(paths[0]).shape, height_mm=float(ing.attrs["height_mm"]),
                         pixel_size_mm=float(ing.attrs["pixel_size_mm"]),
                         origin_y_px=float(ing.attrs["origin_y_px"]))
    run = SequenceRun(
        paths, reference_update_every=config.reference_update_every,
        restart_every=config.restart_every_frames, frames=frames, threads=threads,
        subset=config.subset_px, step=config.step_px, roi=roi, mask=mask,
        min_subset=config.min_subset_px,
        shape_function=str(config.shape_function), interpolation=str(config.interpolation),
        presmoothing=str(config.presmoothing), max_iterations=config.max_iterations,
        convergence_tol=config.convergence_tol, min_zncc=config.min_zncc,
        min_contrast=config.min_contrast, max_sigma_px=config.max_sigma_px,
        consistency_sigmas=config.consistency_sigmas)
    parts = run.datasets()
    first = next(parts)  # frame attributes are known after the first frame
    attrs = dict(first.attrs)
    attrs.update({k: ing.attrs[k] for k in _INGEST_ATTRS if k in ing.attrs})
    attrs["criterion"] = str(config.criterion)
    inputs = {}
    if "frame_sha256" in ing:
        inputs = {p: str(h) for p, h in zip(paths, ing["frame_sha256"].values)}
    inputs[str(ingest_nc)] = sha256_file(ingest_nc)
    attrs.update(provenance_attrs({"dic": config.to_dict()}, inputs))
    keep = np.asarray(run.keep, dtype=np.int64)
    with atomic_path(out_nc) as tmp:
        write_frame_blocks(tmp, chain([first], parts), frames=keep, attrs=attrs,
                           frame_time_s=None if times is None else np.asarray(times, float)[keep])
    return Path(out_nc)


def _chunk_index(path) -> tuple[np.ndarray, np.ndarray | None]:
    """Frame indices and frame times [s] (None if absent) of one DIC chunk file."""
    import h5py

    with h5py.File(path, "r") as fh:
        if "frame" not in fh:
            raise ValueError(f"{path}: no 'frame' coordinate; expected a DIC chunk file")
        times = np.asarray(fh["frame_time_s"][...], float) if "frame_time_s" in fh else None
        return np.asarray(fh["frame"][...], dtype=np.int64), times


def merge_dic_chunks(chunk_files: Iterable, out_nc: str | Path) -> Path:
    """Concatenate frame-chunk DIC files (from ``run_dic(..., frames=...)``) in frame order
    into one ``results/dic/<test>.nc``; checks that the chunks tile the frames exactly.

    One chunk is held in memory at a time (memory flat in the number of chunks)."""
    import xarray as xr

    from vppdic.io import sha256_file
    from vppdic.io.provenance import atomic_path, provenance_attrs

    chunk_files = list(chunk_files)
    if not chunk_files:
        raise ValueError("merge_dic_chunks: no chunk files")
    index = sorted((_chunk_index(f) + (f,) for f in chunk_files), key=lambda e: int(e[0][0]))
    frames = np.concatenate([fr for fr, _t, _f in index])
    if not np.array_equal(frames, np.arange(frames.size)):
        raise ValueError(f"merge_dic_chunks: chunks do not tile frames 0..{frames.size - 1} "
                         f"(got {list(frames[:3])}...{list(frames[-3:])})")
    untimed = [str(f) for _fr, t, f in index if t is None]
    if untimed and len(untimed) < len(index):
        raise ValueError(f"merge_dic_chunks: frame_time_s is missing from {untimed}")
    times = None if untimed else np.concatenate([t for _fr, t, _f in index])

    def parts():
        for _fr, _t, f in index:
            with xr.open_dataset(f, engine="h5netcdf") as part:
                part = part.drop_vars("frame_time_s", errors="ignore").load()
            yield part

    it = parts()
    first = next(it)
    attrs = {k: v for k, v in first.attrs.items() if k not in _PROVENANCE}
    config = json.loads(first.attrs.get("config_json", "{}"))
    attrs.update(provenance_attrs(config, {str(f): sha256_file(f) for f in chunk_files}))
    with atomic_path(out_nc) as tmp:
        write_frame_blocks(tmp, chain([first], it), frames=frames, attrs=attrs,
                           frame_time_s=times)
    return Path(out_nc)
