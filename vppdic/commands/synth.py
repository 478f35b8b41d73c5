"""``vppdic synth SCENE.yaml --out DIR``: render a synthetic scene into a raw-layout test folder."""
from __future__ import annotations

from pathlib import Path

from vppdic import resources
from vppdic.commands import positive_int


def _run(args) -> int:
    from vppdic.stages.synth import render_scene

    scene = Path(args.scene)
    if not scene.is_file() and scene.suffix == "" and resources.scene_path(args.scene).is_file():
        scene = resources.scene_path(args.scene)  # a shipped scene, by name
    if not scene.is_file():
        shipped = sorted(p.stem for p in Path(resources.scenes_dir()).glob("*.yaml"))
        raise ValueError(f"{scene}: scene file not found; expected a scene YAML "
                         f"(docs/design.md, 4.1) or the name of a shipped scene: "
                         f"{', '.join(shipped)}")
    out = args.out or str(Path("results/synthetic") / scene.stem)
    path = render_scene(scene, out, threads=args.threads)
    print(path)
    return 0


def register(sub) -> None:
    p = sub.add_parser("synth", help="render a synthetic scene (images, load/pressure logs, "
                                     "manifest, truth.nc) into a raw-layout folder")
    p.add_argument("scene", help="scene YAML, or the name of a shipped scene (vppdic/scenes), "
                                  "e.g. demo-S50-91kPa")
    p.add_argument("--out", help="output folder (default results/synthetic/<scene>); name it "
                                 "after the scene's test_id (the scene name for the shipped "
                                 "ones), as vppdic ingest requires a folder named after its "
                                 "test")
    p.add_argument("--threads", type=positive_int, default=1, help="render threads (numba) [1]")
    p.set_defaults(func=_run)
