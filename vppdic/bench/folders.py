"""Shortened raw-layout test folders for the benchmarks (the first N frames of a test)."""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import yaml


def _link_or_copy(src: Path, dst: Path) -> None:
    """A hard link (no space, and inside the folder as ingest requires), else a copy."""
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def subset_folder(full: Path, dest: Path, n_frames: int) -> Path:
    """A raw-layout test folder ``dest`` with the first ``n_frames`` images of ``full``.

    Frames are hard links where the file system allows (copies otherwise) and the logs are
    copied: ingest accepts only files inside the test folder, never symbolic links leading out
    of it. The test id is the folder name, as ingest requires."""
    manifest = yaml.safe_load((full / "manifest.yaml").read_text())
    images = manifest["images"]
    from vppdic.io.images import list_frames

    frames = list_frames(full / images["folder"], images["pattern"], images["count"])
    if n_frames > len(frames):
        raise ValueError(f"--frames {n_frames}: the scene has only {len(frames)} frames")
    if dest.exists():
        shutil.rmtree(dest)
    (dest / images["folder"]).mkdir(parents=True)
    for src in frames[:n_frames]:
        _link_or_copy(src.resolve(), dest / images["folder"] / src.name)
    for item in full.iterdir():
        if item.name not in {"manifest.yaml", images["folder"]} and item.is_file():
            shutil.copy2(item.resolve(), dest / item.name)
    manifest["images"] = {**images, "count": n_frames}
    manifest["test_id"] = dest.name
    (dest / "manifest.yaml").write_text(yaml.safe_dump(manifest, sort_keys=False))
    return dest
