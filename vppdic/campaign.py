"""Discovery of the tests a workflow run processes: lab folders under raw/ and synthetic scenes.

A lab test is a folder ``<raw_dir>/<campaign>/<test_id>/`` holding a ``manifest.yaml``; a
synthetic test is a scene ``workflow/scenes/<scene>.yaml`` rendered into
``results/synthetic/<scene>/`` (the same layout). Test ids must be unique across both.
"""
from __future__ import annotations

import fnmatch
from dataclasses import dataclass
from pathlib import Path

SYNTHETIC_ROOT = "results/synthetic"
SCENES_DIR = "workflow/scenes"


@dataclass(frozen=True)
class TestSource:
    """Where one test's raw-layout folder is, and whether a scene renders it."""

    test_id: str
    folder: str
    scene: str | None = None  #: scene name when synthetic

    @property
    def synthetic(self) -> bool:
        return self.scene is not None


def discover_tests(raw_dir: str, campaigns: tuple[str, ...] | list[str],
                   scenes: tuple[str, ...] | list[str], *, root: str | Path = ".") -> dict[str, TestSource]:
    """Map test id -> :class:`TestSource`, sorted by id.

    ``campaigns`` are glob patterns of campaign folder names under ``raw_dir`` ("*" = all).
    Raises ValueError when a scene file is missing or two tests share an id.
    """
    root = Path(root)
    found: dict[str, TestSource] = {}

    def add(src: TestSource) -> None:
        if src.test_id in found:
            raise ValueError(f"test id {src.test_id!r} appears twice: {found[src.test_id].folder} "
                             f"and {src.folder}; rename one test folder")
        found[src.test_id] = src

    raw = root / raw_dir
    if campaigns and raw.is_dir():
        for camp in sorted(p for p in raw.iterdir() if p.is_dir()):
            if not any(fnmatch.fnmatch(camp.name, pat) for pat in campaigns):
                continue
            for test in sorted(p for p in camp.iterdir() if (p / "manifest.yaml").is_file()):
                add(TestSource(test.name, str(Path(raw_dir) / camp.name / test.name)))
    for scene in scenes:
        if not (root / SCENES_DIR / f"{scene}.yaml").is_file():
            raise ValueError(f"config campaign.synthetic_scenes: no scene file "
                             f"{SCENES_DIR}/{scene}.yaml")
        add(TestSource(scene, f"{SYNTHETIC_ROOT}/{scene}", scene=scene))
    return dict(sorted(found.items()))
