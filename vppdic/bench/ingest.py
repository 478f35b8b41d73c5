"""``vppdic bench ingest``: ingest time of a camera-scale test folder, hashing included.

Generates a raw-layout folder of ``--frames`` 16-bit TIFF frames of ``--rows x --cols`` px
(default 600 x 2448 x 2048, ~6 GB) in a temporary directory, runs the ingest stage on it, and
prints the wall time split into checks, hashing and writing, against a baseline measured in the
same process: reading every image byte once (the I/O floor any hashing ingest must pay). The
temporary data is deleted afterwards. If the disk lacks room, fewer frames are generated and
the time is extrapolated linearly to the requested count (and the output says so).
Target (docs/design.md §8): 600 frames of 2448 x 2048 16-bit in under 30 s.
"""
from __future__ import annotations

import argparse
import logging
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import tifffile

from vppdic.config import IngestConfig
from vppdic.testing.raw_folder import write_example_folder
from vppdic.stages.ingest import ingest_test

TARGET_S = 30.0


def _make_folder(root: Path, n: int, rows: int, cols: int) -> Path:
    folder = write_example_folder(root / "bench-test", n_frames=1, shape=(8, 8),
                                  log_duration_s=float(n), manifest_overrides={
                                      "test_id": "bench-test",
                                      "images": {"count": n},
                                      "roi": {"x_min_px": 16, "x_max_px": cols - 17,
                                              "y_min_px": 16, "y_max_px": rows - 17},
                                      "specimen_origin_px": {"x_px": cols / 2, "y_px": rows / 2}})
    (folder / "images" / "frame_0.tif").unlink()
    base = np.random.default_rng(0).integers(0, 65535, size=(rows, cols), dtype=np.uint16)
    t0 = time.perf_counter()
    for i in range(n):
        base[0, :8] = np.frombuffer(np.int64(i).tobytes(), np.uint16).repeat(2)  # unique frames
        tifffile.imwrite(folder / "images" / f"frame_{i}.tif", base)
    print(f"generated {n} frames in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return folder


def _read_all(files: list[Path]) -> float:
    buf = bytearray(1 << 24)
    t0 = time.perf_counter()
    for f in files:
        with open(f, "rb", buffering=0) as fh:
            while fh.readinto(buf):
                pass
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=600)
    ap.add_argument("--rows", type=int, default=2048)
    ap.add_argument("--cols", type=int, default=2448)
    ap.add_argument("--workers", type=int, default=2, help="hashing threads")
    ap.add_argument("--dir", default=None, help="where to put the temporary data (default: TMPDIR)")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, stream=sys.stderr, format="%(name)s: %(message)s")
    frame_bytes = args.rows * args.cols * 2
    parent = Path(args.dir or tempfile.gettempdir())
    free = shutil.disk_usage(parent).free
    room = int((free - 5e9) // frame_bytes)  # keep 5 GB free for everybody else
    n = max(1, min(args.frames, room))
    if n < args.frames:
        print(f"disk: {free / 1e9:.1f} GB free in {parent}: measuring {n} frames and extrapolating "
              f"to {args.frames}")
    root = Path(tempfile.mkdtemp(prefix="vppdic-bench-ingest-", dir=parent))
    try:
        folder = _make_folder(root, n, args.rows, args.cols)
        files = sorted((folder / "images").glob("*.tif"))
        t_read = _read_all(files)
        t0 = time.perf_counter()
        ingest_test(folder, root / "out.nc", config=IngestConfig(), hash_workers=args.workers)
        t_ingest = time.perf_counter() - t0
    finally:
        shutil.rmtree(root, ignore_errors=True)
    gb = n * frame_bytes / 1e9
    scale = args.frames / n
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"files in the page cache (just written)")
    print(f"frames: {n} x {args.rows} x {args.cols} 16-bit TIFF = {gb:.2f} GB")
    print(f"baseline, read every byte once: {t_read:.2f} s ({gb / t_read:.2f} GB/s)")
    print(f"ingest (checks + sha256 with {args.workers} threads + write): {t_ingest:.2f} s "
          f"({gb / t_ingest:.2f} GB/s), ratio to baseline {t_ingest / t_read:.2f}")
    est = t_ingest * scale
    label = "extrapolated" if scale > 1 else "measured"
    print(f"{label} for {args.frames} frames: {est:.1f} s (target < {TARGET_S:.0f} s): "
          f"{'PASS' if est < TARGET_S else 'FAIL'}")
    return 0 if est < TARGET_S else 1


if __name__ == "__main__":
    sys.exit(main())
