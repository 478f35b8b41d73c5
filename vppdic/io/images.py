"""Image sequences: listing in natural order, header checks, truncation checks, hashing.

Frames are ordered by *natural sort*: the file name is split into text and digit runs and the
digit runs compare as integers, so ``img_2.tif`` comes before ``img_10.tif`` (plain
lexicographic order would not). Supported: single-page grayscale TIFF (8- or 16-bit, via
tifffile), PNG (8- or 16-bit, via OpenCV) and LaVision DaVis ``.im7`` / ``.imx`` frames (via
:mod:`vppdic.io.davis`, optional extra ``davis``). Images are referenced by path, never copied.

Checks (each error names the file): unreadable file, truncated file (TIFF strips past the end
of the file; PNG without its IEND chunk), multi-page / colour / float images, frames of mixed
size or bit depth, frame count against the manifest. Headers are read without decoding the
pixels; ``decode="first"`` (default) also decodes frame 0, ``decode="all"`` every frame.
"""
from __future__ import annotations

import hashlib
import os
import re
import struct
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vppdic.io.naming import natural_key  # noqa: F401  (part of this module's interface)

_HASH_CHUNK = 1 << 24  # 16 MiB reads: hashing runs at disk / sha256 speed
_PNG_SIG = b"\x89PNG\r\n\x1a\n"
_PNG_IEND = b"\x00\x00\x00\x00IEND\xaeB`\x82"
_PNG_BITS = {0: 1}  # colour type 0 = grayscale, 1 channel


class ImageError(ValueError):
    """An image file is missing, unreadable, truncated or inconsistent with the sequence."""


@dataclass(frozen=True)
class FrameInfo:
    path: Path
    shape: tuple[int, int]  #: (rows, cols)
    bit_depth: int  #: 8 or 16


def list_frames(folder: str | Path, pattern: str, count: int | None = None) -> list[Path]:
    """Files of ``folder`` matching ``pattern`` in natural order; check ``count`` if given."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ImageError(f"{folder}: image folder missing; expected the folder named in "
                         f"manifest images.folder")
    files = sorted((p for p in folder.glob(pattern) if p.is_file() and not p.name.startswith(".")),
                   key=lambda p: natural_key(p.name))
    if count is not None and len(files) != count:
        nums = [int(m[-1]) for m in (re.findall(r"\d+", p.name) for p in files) if m]
        gap = ""
        if nums and len(files) < count:
            missing = sorted(set(range(min(nums), min(nums) + count)) - set(nums))[:10]
            gap = f" (missing frame numbers: {', '.join(map(str, missing))})" if missing else ""
        elif len(files) > count:
            gap = _extra_frames(files, count)
        hidden = hidden_matches(folder, pattern)
        also = (f"; hidden files are not frames and were left out: {', '.join(hidden[:5])}"
                if hidden else "")
        raise ImageError(f"{folder}: found {len(files)} files matching {pattern!r}; expected "
                         f"{count} (manifest images.count){gap}{also}")
    if not files:
        raise ImageError(f"{folder}: no files match {pattern!r}; expected the image sequence")
    return files


def _extra_frames(files: list[Path], count: int) -> str:
    """Which of too many matching files are the likely extras: names not shaped like the
    others (``frame_0003 - Copy.tif``), then numbers past the first ``count``."""
    shapes = [re.sub(r"\d+", "#", p.name) for p in files]
    common = max(set(shapes), key=shapes.count)
    odd = [p.name for p, s in zip(files, shapes) if s != common]
    regular = [p for p, s in zip(files, shapes) if s == common]
    past = [p.name for p in regular[count:]] if len(regular) > count else []
    parts = []
    if odd:
        parts.append(f"named unlike the others: {', '.join(odd[:5])}")
    if past:
        parts.append(f"past the first {count} in order: {', '.join(past[:5])}")
    return f" ({'; '.join(parts)})" if parts else ""


def hidden_matches(folder: str | Path, pattern: str) -> list[str]:
    """Names of hidden files (``.`` first, e.g. macOS ``._frame_0.tif``) matching ``pattern``:
    they are never frames, and the ingest names them in a warning."""
    return sorted((p.name for p in Path(folder).glob(pattern) if p.name.startswith(".")),
                  key=natural_key)


def frame_number(path: Path) -> int | None:
    """The frame number of a file name: its last run of digits (``frame_0012.tif`` -> 12)."""
    runs = re.findall(r"\d+", Path(path).stem)
    return int(runs[-1]) if runs else None


def check_numbering(files: list[Path], *, allow_gaps: bool = False, field: str = "images.pattern") -> list[int]:
    """Frame numbers of a naturally sorted sequence; gaps are errors unless ``allow_gaps``.

    Every frame must carry a number, numbers must be unique and (without ``allow_gaps``)
    consecutive: a missing frame would otherwise shift every later frame's time and load,
    whatever ``images.count`` says. Returns the numbers.
    """
    nums: list[int] = []
    seen: dict[int, Path] = {}
    for f in files:
        n = frame_number(f)
        if n is None:
            raise ImageError(f"{f}: no frame number in the file name; expected names like "
                             f"frame_0.tif, frame_1.tif, ... (or narrow manifest {field})")
        if n in seen:
            raise ImageError(f"{f}: frame number {n} again (also {seen[n].name}); expected each "
                             f"frame number once")
        seen[n] = f
        nums.append(n)
    if not allow_gaps and nums:
        missing = sorted(set(range(nums[0], nums[-1] + 1)) - set(nums))
        if missing:
            shown = ", ".join(map(str, missing[:10])) + (" ..." if len(missing) > 10 else "")
            raise ImageError(f"{files[0].parent}: frame numbers {nums[0]}..{nums[-1]} have "
                             f"{len(missing)} gap(s): missing {shown}; expected consecutive "
                             f"frames (a missing frame shifts the time and load of every later "
                             f"frame). If frames were really dropped, set images.allow_gaps: true "
                             f"and give camera.timestamps_file with each frame's time")
    return nums


def _tiff_info(path: Path) -> FrameInfo:
    import tifffile

    try:
        with tifffile.TiffFile(path) as tif:
            if len(tif.pages) != 1:
                raise ImageError(f"{path}: {len(tif.pages)} pages; expected one frame per file")
            page = tif.pages[0]
            shape, dtype = tuple(page.shape), np.dtype(page.dtype)
            ends = [o + n for o, n in zip(page.dataoffsets, page.databytecounts)]
    except ImageError:
        raise
    except Exception as exc:  # tifffile raises many types on damaged files
        raise ImageError(f"{path}: unreadable TIFF ({type(exc).__name__}: {exc}); expected a "
                         f"valid TIFF - re-copy the file from the camera PC") from None
    size = path.stat().st_size
    if not ends or max(ends) > size:
        raise ImageError(f"{path}: truncated: the image data ends at byte {max(ends or [0])} but "
                         f"the file has {size} bytes; re-copy the file from the camera PC")
    return _check_kind(path, shape, dtype)


def _png_info(path: Path) -> FrameInfo:
    size = path.stat().st_size
    with open(path, "rb") as fh:
        head = fh.read(33)
        fh.seek(max(size - 12, 0))
        tail = fh.read(12)
    if len(head) < 33 or head[:8] != _PNG_SIG or head[12:16] != b"IHDR":
        raise ImageError(f"{path}: unreadable PNG (no PNG signature/header); expected a PNG image")
    width, height, bits, colour = struct.unpack(">IIBB", head[16:26])
    if tail != _PNG_IEND:
        raise ImageError(f"{path}: truncated: no PNG end chunk (IEND) at the end of its {size} "
                         f"bytes; re-copy the file from the camera PC")
    if colour not in _PNG_BITS:
        raise ImageError(f"{path}: PNG colour type {colour} (colour/alpha); expected a "
                         f"single-channel grayscale image")
    dtype = np.dtype(np.uint16 if bits == 16 else np.uint8)
    if bits not in (8, 16):
        raise ImageError(f"{path}: {bits}-bit PNG; expected 8 or 16 bits per pixel")
    return FrameInfo(path, (height, width), 8 * dtype.itemsize)


def _check_kind(path: Path, shape: tuple, dtype: np.dtype) -> FrameInfo:
    if len(shape) != 2:
        raise ImageError(f"{path}: image of shape {shape}; expected a single-channel "
                         f"grayscale frame (rows, cols)")
    if dtype not in (np.dtype(np.uint8), np.dtype(np.uint16)):
        raise ImageError(f"{path}: pixel type {dtype}; expected 8- or 16-bit unsigned integers")
    return FrameInfo(path, (int(shape[0]), int(shape[1])), 8 * dtype.itemsize)


def frame_info(path: str | Path) -> FrameInfo:
    """Shape and bit depth of one frame from its header (pixels are not decoded)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".tif", ".tiff"):
        return _tiff_info(path)
    if suffix == ".png":
        return _png_info(path)
    if suffix in (".im7", ".imx"):
        from vppdic.io import davis

        img = davis.read_image(path)
        return FrameInfo(path, img.shape, img.bit_depth)
    raise ImageError(f"{path}: unsupported image type {suffix!r}; expected .tif, .tiff, .png, "
                     f"or DaVis .im7 / .imx")


def read_frame(path: str | Path) -> np.ndarray:
    """Decode one frame to a 2-D uint8/uint16 array ``[row, col]``."""
    path = Path(path)
    if path.suffix.lower() in (".im7", ".imx"):
        from vppdic.io import davis

        return davis.read_frame(path)
    try:
        if path.suffix.lower() == ".png":
            import cv2

            img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
            if img is None:
                raise ValueError("OpenCV could not decode it")
        else:
            import tifffile

            img = tifffile.imread(path)
    except Exception as exc:
        raise ImageError(f"{path}: cannot decode the image ({exc}); re-copy the file") from None
    _check_kind(path, img.shape, img.dtype)
    return img


def check_sequence(files: list[Path], *, decode: str = "first") -> FrameInfo:
    """Check every frame's header; all must share frame 0's shape and bit depth.

    Returns the info of frame 0. ``decode``: "none", "first" or "all" frames fully decoded.
    """
    if decode not in ("none", "first", "all"):
        raise ValueError(f"decode={decode!r}: expected 'none', 'first' or 'all'")
    first = frame_info(files[0])
    for i, f in enumerate(files):
        info = first if i == 0 else frame_info(f)
        if info.shape != first.shape:
            raise ImageError(f"{f}: {info.shape[0]} x {info.shape[1]} px; expected "
                             f"{first.shape[0]} x {first.shape[1]} px like {files[0].name} "
                             f"(images of mixed size)")
        if info.bit_depth != first.bit_depth:
            raise ImageError(f"{f}: {info.bit_depth}-bit; expected {first.bit_depth}-bit like "
                             f"{files[0].name} (images of mixed bit depth)")
        if decode == "all" or (decode == "first" and i == 0):
            img = read_frame(f)
            if img.shape != info.shape:
                raise ImageError(f"{f}: decodes to {img.shape}; its header says {info.shape}")
    return first


def sha256_large(path: str | Path) -> str:
    """sha256 of a file read in 16 MiB chunks into one reused buffer (GIL released)."""
    digest = hashlib.sha256()
    buf = bytearray(_HASH_CHUNK)
    view = memoryview(buf)
    with open(path, "rb", buffering=0) as fh:
        while n := fh.readinto(buf):
            digest.update(view[:n])
    return digest.hexdigest()


def hash_files(paths: list[Path], *, workers: int = 0, progress: bool = False) -> list[str]:
    """sha256 of each path, in order, computed in a thread pool (hashlib releases the GIL)."""
    workers = workers or min(4, (os.cpu_count() or 1) + 1)
    with ThreadPoolExecutor(max_workers=workers) as pool:
        it = pool.map(sha256_large, paths)
        if progress:
            from tqdm import tqdm

            it = tqdm(it, total=len(paths), desc="sha256", unit="frame", leave=False)
        return list(it)
