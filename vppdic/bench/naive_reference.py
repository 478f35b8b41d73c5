"""Machine-speed reference for the full-scale benchmark: the naive matcher on the test's frames.

A whole-stage wall time depends on how fast the (shared, virtual) machine runs that day; on
the development machine the same naive matcher took from 0.6 to 2.6 s on the same frame in
different sessions. :func:`naive_seconds_per_frame` times the naive matcher of
:mod:`vppdic.bench.dic_speed` (one ``cv2.matchTemplate`` of each 25 x 25 reference subset over
a +-4 px window, integer peak, one thread) on a few frames of the test itself, on the DIC
result's point grid, so that the DIC stage's time can also be stated as a ratio to a baseline
measured on the same machine at the same time. Only the time is used: with displacements of
hundreds of pixels the +-4 px window does not find the true match.
"""
from __future__ import annotations

import os
import time
from pathlib import Path

import cv2
import numpy as np
import xarray as xr

from vppdic.bench.dic_speed import H, SEARCH, naive
from vppdic.io.images import list_frames, read_frame
from vppdic.io.manifest import load_manifest


def _frame_paths(test_dir: Path) -> list[Path]:
    """Image files of a raw-layout test in frame order (the manifest's ``images`` folder and
    pattern, natural order as at ingest)."""
    spec = load_manifest(test_dir)["images"]
    return list_frames(test_dir / str(spec["folder"]), str(spec["pattern"]))


def _grid(dic_nc: Path, shape: tuple[int, int], half: int) -> tuple[np.ndarray, np.ndarray]:
    """The DIC result's point centres [px] whose search window fits in the frame."""
    with xr.open_dataset(dic_nc) as ds:
        xs, ys = ds["x"].values.astype(int), ds["y"].values.astype(int)
    reach = half + SEARCH
    xs = xs[(xs - reach >= 0) & (xs + reach < shape[1])]
    ys = ys[(ys - reach >= 0) & (ys + reach < shape[0])]
    return xs, ys


def naive_seconds_per_frame(test_dir, dic_nc, n_frames: int, samples: int = 6) -> dict:
    """Median wall time [s] of the naive matcher per frame, over ``samples`` frames spread
    evenly over frames 1 ... n_frames - 1 against frame 0, with the points [count], the
    spread (min, max) [s] and the 1-minute load average before and after."""
    test_dir, dic_nc = Path(test_dir), Path(dic_nc)
    paths = _frame_paths(test_dir)[:n_frames]
    ref = read_frame(paths[0])
    xs, ys = _grid(dic_nc, ref.shape, H)
    picks = np.unique(np.linspace(1, len(paths) - 1, max(1, samples)).round().astype(int))
    cv2.setNumThreads(1)
    load0, times = os.getloadavg()[0], []
    for k in picks:
        cur = read_frame(paths[int(k)])
        t0 = time.perf_counter()
        naive(ref, cur, xs, ys)
        times.append(time.perf_counter() - t0)
    return {"naive_s_per_frame": float(np.median(times)), "naive_s_min": float(min(times)),
            "naive_s_max": float(max(times)), "points": int(xs.size * ys.size),
            "frames_sampled": [int(k) for k in picks],
            "load_avg_1min_before": load0, "load_avg_1min_after": os.getloadavg()[0]}


def ratio_line(reference: dict, dic_seconds: float, n_frames: int) -> str:
    """One printed line: the naive matcher's time for ``n_frames`` frames and the DIC stage's
    speed as a multiple of it."""
    naive_total = reference["naive_s_per_frame"] * n_frames
    return (f"  reference  naive matcher (1 thread, +-{SEARCH} px, {reference['points']} points) "
            f"{reference['naive_s_per_frame']:.3f} s/frame [{reference['naive_s_min']:.3f}-"
            f"{reference['naive_s_max']:.3f}] on frames {reference['frames_sampled']}: "
            f"{naive_total:.0f} s for {n_frames} frames; DIC stage x naive "
            f"{naive_total / dic_seconds:.2f}  load {reference['load_avg_1min_before']:.1f}-"
            f"{reference['load_avg_1min_after']:.1f}")


def machine_reference(results: list, out_root: Path, samples: int) -> dict | None:
    """For :mod:`vppdic.bench.fullscale`: time the naive matcher on ``samples`` frames of the
    largest frame count whose DIC stage ran (``results``: its stage results, with ``stage``,
    ``status``, ``frames`` and ``seconds``; folders ``out_root/tests/f<N>`` and
    ``out_root/dic/f<N>.nc``) and print the DIC stage's time as a multiple of it; None when
    not asked for or no DIC result exists."""
    dic = [r for r in results if r.stage == "dic" and r.status == "ok"]
    if samples <= 0 or not dic:
        return None
    best = max(dic, key=lambda r: r.frames)
    try:
        ref = naive_seconds_per_frame(out_root / "tests" / f"f{best.frames}",
                                      out_root / "dic" / f"f{best.frames}.nc", best.frames,
                                      samples)
    except (OSError, ValueError) as exc:
        print(f"  reference  not measured: {exc}")
        return None
    ref["dic_frames"], ref["dic_seconds"] = best.frames, best.seconds
    ref["dic_x_naive"] = ref["naive_s_per_frame"] * best.frames / best.seconds
    print(ratio_line(ref, best.seconds, best.frames), flush=True)
    return ref
