"""Fixtures that run the real Snakefile in a throw-away copy of the repository."""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]


def copy_repo(dest: Path) -> Path:
    """Copy the tracked (and untracked, not ignored) files of the checkout into ``dest``."""
    files = subprocess.run(["git", "-C", str(REPO), "ls-files", "-co", "--exclude-standard"],
                           capture_output=True, text=True, check=True).stdout.split()
    for rel in files:
        src = REPO / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)
    return dest


def shrink_scene(path: Path, *, frames: int) -> None:
    """Make a demo scene cheaper for tests: fewer frames (same physics and camera)."""
    scene = yaml.safe_load(path.read_text())
    scene.setdefault("test", {})["n_frames"] = frames
    path.write_text(yaml.safe_dump(scene, sort_keys=False))


def snakemake(workdir: Path, *args: str, check: bool = True, timeout: float = 900):
    cmd = ["snakemake", "--cores", "2", *args]
    res = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=timeout)
    if check and res.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed ({res.returncode}):\n{res.stdout[-4000:]}\n"
                             f"{res.stderr[-6000:]}")
    return res


@pytest.fixture
def workspace(tmp_path):
    return copy_repo(tmp_path / "repo")
