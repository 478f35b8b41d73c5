"""The demo campaign in two sizes, for CI and the workflow tests.

``full``: every shipped ``demo-*`` scene as it is. ``short``: the 23 and 91 kPa scenes with 7
frames over the same loading (same camera, speckle, beam and logs), so that a run that only
has to prove the workflow (an install, a scheduler) stays within the CI time budget.
"""
from __future__ import annotations

from pathlib import Path

import yaml

from vppdic import resources

MODES = ("full", "short")
SHORT_VACUA = ("23kPa", "91kPa")
SHORT_FRAMES = 7


def write_demo_campaign(scenes_dir: str | Path, config_yaml: str | Path,
                        mode: str = "short", vacua: tuple[str, ...] = SHORT_VACUA) -> list[str]:
    """Copy the demo scenes (shortened for ``mode="short"``: the scenes ending in one of
    ``vacua``, e.g. ``("91kPa",)``) to ``scenes_dir`` and write a config overlay
    ``config_yaml`` that runs exactly them (``campaign.scenes_dir``); returns the scene
    names."""
    if mode not in MODES:
        raise ValueError(f"mode {mode!r}: use one of {MODES}")
    out = Path(scenes_dir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    names = sorted(p.stem for p in resources.scenes_dir().glob("demo-*.yaml"))
    if mode == "short":
        names = [n for n in names if n.endswith(tuple(vacua))]
        if not names:
            raise ValueError(f"vacua={vacua!r}: no demo scene ends with any of them")
    for name in names:
        scene = yaml.safe_load(resources.scene_path(name).read_text(encoding="utf-8"))
        if mode == "short":
            test = scene.get("test", {})
            loading_s = 60.0 * test["max_crosshead_mm"] / test["crosshead_rate_mm_per_min"]
            scene["camera"]["n_frames"] = SHORT_FRAMES
            scene["camera"]["frame_rate_Hz"] = (SHORT_FRAMES - 1) / loading_s
        (out / f"{name}.yaml").write_text(yaml.safe_dump(scene, sort_keys=False))
    Path(config_yaml).write_text(yaml.safe_dump(
        {"campaign": {"campaigns": [], "synthetic_scenes": names, "scenes_dir": str(out)}}))
    return names
