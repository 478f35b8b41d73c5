"""Helpers that run the real Snakefile in a throw-away copy of the repository."""
from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import yaml

from vppdic import kernel_cache

REPO = Path(__file__).resolve().parents[2]


def copy_repo(dest: Path, skip: tuple[str, ...] = ()) -> Path:
    """Copy the tracked (and untracked, not ignored) files of the checkout into ``dest``, less
    those whose path starts with one of ``skip`` (e.g. ``"results/"``), with the checkout's
    compiled kernels (:func:`copy_kernel_cache`)."""
    files = subprocess.run(["git", "-C", str(REPO), "ls-files", "-co", "--exclude-standard",
                            "-z"], capture_output=True, text=True, check=True).stdout.split("\0")
    for rel in filter(None, files):
        if rel.startswith(skip):
            continue
        src = REPO / rel
        if src.is_symlink():  # e.g. profiles -> workflow/profiles
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            os.symlink(os.readlink(src), dest / rel)
        elif src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)
    copy_kernel_cache(dest)
    return dest


def copy_kernel_cache(dest: Path) -> int:
    """Copy the checkout's numba cache (``vppdic/**/__pycache__/*.nbi, *.nbc``) into the copy
    ``dest``; returns the number of files copied.

    The workflow's scripts import ``vppdic`` from the copy (Snakemake puts the Snakefile's
    folder on their path, and an editable install's finder is asked only after the path), and
    numba keys its cache on the source file's folder, so every throw-away copy would compile
    the kernels again: 100-150 s per copy on a slow day, most of a workflow test's time, and
    it measures numba, not the workflow. The index of each cache entry holds
    the source file's modification time and size, which ``shutil.copy2`` keeps, so the copied
    entries are valid exactly when the copied source is the one they were compiled from (an
    edited source file recompiles as usual). Compiling from nothing is what the main job on a
    fresh clone does. The stamp of :mod:`vppdic.kernel_cache` goes with them: without it the
    copy would discard the entries on its first import.
    """
    n = 0
    files = list(REPO.glob("vppdic/**/__pycache__/*.nb[ic]"))
    stamp = REPO / "vppdic" / "__pycache__" / kernel_cache.STAMP  # vouches for the entries
    if stamp.is_file():
        files.append(stamp)
    for src in files:
        target = dest / src.relative_to(REPO)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, target)
        n += 1
    return n


def shrink_scene(path: Path, *, frames: int) -> None:
    """Make a demo scene cheaper for tests: fewer frames over the same loading (same physics
    and camera)."""
    scene = yaml.safe_load(path.read_text())
    test = scene.get("test", {})
    loading_s = 60.0 * test.get("max_crosshead_mm", 90.0) / test.get("crosshead_rate_mm_per_min", 10.0)
    scene["camera"]["n_frames"] = frames
    scene["camera"]["frame_rate_Hz"] = (frames - 1) / loading_s
    path.write_text(yaml.safe_dump(scene, sort_keys=False))


def set_campaign(repo: Path, scenes: list[str], campaigns: list[str] | None = None,
                 scenes_dir: str | None = None) -> None:
    """Point the workflow config at the given synthetic scenes (and raw campaigns, and a scene
    folder relative to the workspace, e.g. the copy's ``vppdic/scenes`` after editing it)."""
    path = repo / "workflow/config/config.yaml"
    cfg = yaml.safe_load(path.read_text())
    cfg["campaign"]["synthetic_scenes"] = scenes
    if scenes_dir is not None:
        cfg["campaign"]["scenes_dir"] = scenes_dir
    if campaigns is not None:
        cfg["campaign"]["campaigns"] = campaigns
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))


def snakemake(workdir: Path, *args: str, check: bool = True, timeout: float = 900):
    cmd = ["snakemake", "--cores", "2", *args]
    res = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=timeout)
    if check and res.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed ({res.returncode}):\n{res.stdout[-4000:]}\n"
                             f"{res.stderr[-6000:]}")
    return res

