"""Sequences (warm starts, incremental reference, exact chunks) and the DIC stage contract."""
import json

import numpy as np
import pytest
import tifffile
import xarray as xr

from vppdic.config import DicConfig
from vppdic.dic import correlate_sequence
from vppdic.testing import dic_images as T
from vppdic.status import Status

SHAPE = (150, 220)


def field(k):
    return T.affine(2.5 * k, 1e-3 * k, 0.0, -1.5 * k, 0.0, -5e-4 * k, 110.0, 75.0)


@pytest.fixture(scope="module")
def frames():
    return np.stack([T.render(SHAPE, field(k) if k else None, seed=4) for k in range(6)])


def _max_err(ds):
    out = []
    for k in range(ds.sizes["frame"]):
        ut, vt = T.truth_at(ds, field(int(ds.frame[k])))
        e = np.hypot(ds.u[k].values - ut, ds.v[k].values - vt)
        out.append(np.nanmax(e))
    return np.array(out)


@pytest.mark.parametrize("every", [0, 2])
def test_sequence_accuracy(frames, every):
    ds = correlate_sequence(frames, step=10, reference_update_every=every, progress=False)
    assert ds.u.dims == ("frame", "y", "x") and ds.sizes["frame"] == 6
    assert np.all(ds.u[0].values[ds.status[0].values == Status.OK] == 0.0)
    assert np.all(_max_err(ds) < 0.003)
    interior = (ds.status.values == Status.OK).sum(axis=(1, 2))
    assert interior.min() > 0.6 * ds.status[0].size
    ok = ds.status.values == Status.OK
    assert np.all(np.isnan(ds.u.values[~ok])) and np.all(np.isfinite(ds.u.values[ok]))


def test_chunks_identical_to_unchunked(frames):
    full = correlate_sequence(frames, step=10, restart_every=3, progress=False)
    part = correlate_sequence(frames, step=10, restart_every=3, frames=(3, 6), progress=False)
    assert list(part.frame.values) == [3, 4, 5]
    for name in ("u", "v", "ux", "zncc", "status"):
        assert np.array_equal(part[name].values, full[name].values[3:], equal_nan=True), name


def _ingest_file(frames, tmp_path):
    """16-bit TIFF frames and a minimal ingest file (the contract fields the DIC stage reads)."""
    paths = []
    for k, f in enumerate(frames):
        p = tmp_path / f"f{k:02d}.tif"
        tifffile.imwrite(p, np.round(f * 65535).astype(np.uint16))
        paths.append(str(p))
    ing = xr.Dataset({"frame_path": ("frame", np.array(paths, dtype=object)),
                      "frame_time_s": ("frame", np.arange(float(len(paths))), {"units": "s"}),
                      "frame_sha256": ("frame", np.array(["x"] * len(paths), dtype=object))},
                     attrs={"ingest_status": "ok", "roi_px_json": json.dumps({"x_min_px": 20, "x_max_px": 200,
                                                       "y_min_px": 20, "y_max_px": 130}),
                            "pixel_size_mm": 0.051, "origin_x_px": 110.0, "origin_y_px": 75.0})
    ing_nc = tmp_path / "ingest.nc"
    ing.to_netcdf(ing_nc, engine="h5netcdf", invalid_netcdf=True)
    return ing_nc


def test_stage_writes_contract(frames, tmp_path):
    """The streamed file carries the in-memory result exactly, with units and attributes."""
    from vppdic.stages.dic import run_dic

    ing_nc = _ingest_file(frames, tmp_path)
    out = run_dic(ing_nc, tmp_path / "dic.nc", config=DicConfig.from_mapping({"step_px": 12}),
                  threads=1)
    ds = xr.open_dataset(out, engine="h5netcdf")
    for key in ("subset_px", "step_px", "shape_function", "interpolation", "presmoothing",
                "criterion", "reference_update_every", "pixel_size_mm", "origin_x_px",
                "origin_y_px", "config_json", "input_sha256_json"):
        assert key in ds.attrs, key
    assert ds.u.dims == ("frame", "y", "x") and ds.status.dtype == np.uint8
    assert ds.frame_time_s.attrs["units"] == "s" and ds.u.attrs["units"] == "px"
    assert np.all(_max_err(ds) < 0.01)
    quantised = np.round(frames * 65535).astype(np.uint16)  # what the TIFF files hold
    mem = correlate_sequence(quantised, step=12, roi=json.loads(
        xr.open_dataset(ing_nc, engine="h5netcdf").attrs["roi_px_json"]), progress=False)
    for name in ("u", "v", "ux", "uy", "vx", "vy", "zncc", "status", "iterations"):
        assert np.array_equal(ds[name].values, mem[name].values, equal_nan=True), name
    assert list(ds.status.attrs["flag_values"]) == list(mem.status.attrs["flag_values"])
    ds.close()


def test_stage_chunks_merge_to_the_single_job_result(frames, tmp_path):
    """Workflow frame chunks (dic_chunk + dic_merge): identical to one job of the same config."""
    from vppdic.campaign import frame_chunks
    from vppdic.stages.dic import merge_dic_chunks, run_dic

    ing_nc = _ingest_file(frames, tmp_path)
    cfg = DicConfig.from_mapping({"step_px": 12, "restart_every_frames": 4, "frames_per_chunk": 4})
    whole = xr.open_dataset(run_dic(ing_nc, tmp_path / "whole.nc", config=cfg, threads=1),
                            engine="h5netcdf")
    chunks = [run_dic(ing_nc, tmp_path / f"c{a}.nc", config=cfg, threads=1, frames=(a, b))
              for a, b in frame_chunks(6, 4)]
    assert frame_chunks(6, 4) == [(0, 4), (4, 6)]
    merged = xr.open_dataset(merge_dic_chunks(chunks[::-1], tmp_path / "merged.nc"),
                             engine="h5netcdf")
    assert list(merged.frame.values) == list(range(6))
    for name in ("u", "v", "ux", "uy", "vx", "vy", "zncc", "status", "iterations", "frame_time_s"):
        assert np.array_equal(merged[name].values, whole[name].values, equal_nan=True), name
        assert merged[name].attrs.get("units") == whole[name].attrs.get("units"), name
    with pytest.raises(ValueError, match="do not tile"):
        merge_dic_chunks(chunks[1:], tmp_path / "bad.nc")


@pytest.mark.parametrize("every", [0, 2])
def test_blocks_of_frames_hold_the_in_memory_result(frames, every):
    """The DIC stage writes blocks of frames: together they are the in-memory result."""
    from vppdic.dic.sequence import SequenceRun

    run = SequenceRun(frames, step=12, reference_update_every=every, progress=False)
    parts = list(run.datasets(block=4))
    assert [p.sizes["frame"] for p in parts] == [4, 2]
    got = xr.concat(parts, dim="frame")
    mem = correlate_sequence(frames, step=12, reference_update_every=every, progress=False)
    assert got.frame.values.tolist() == list(range(6))
    for name in ("u", "v", "ux", "uy", "vx", "vy", "zncc", "status", "iterations",
                 "sigma_u_px", "sigma_v_px"):
        assert np.array_equal(got[name].values, mem[name].values, equal_nan=True), name
    with pytest.raises(ValueError, match="block"):
        next(run.datasets(block=0))
