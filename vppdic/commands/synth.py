"""``vppdic synth SCENE.yaml --out DIR``: render a synthetic scene into a raw-layout test folder."""
from __future__ import annotations

from pathlib import Path


def _run(args) -> int:
    from vppdic.stages.synth import render_scene

    out = args.out or str(Path("results/synthetic") / Path(args.scene).stem)
    path = render_scene(args.scene, out, threads=args.threads)
    print(path)
    return 0


def register(sub) -> None:
    p = sub.add_parser("synth", help="render a synthetic scene (images, load/pressure logs, "
                                     "manifest, truth.nc) into a raw-layout folder")
    p.add_argument("scene", help="scene YAML, e.g. workflow/scenes/demo-S50-91kPa.yaml")
    p.add_argument("--out", help="output folder (default results/synthetic/<scene>)")
    p.add_argument("--threads", type=int, default=1, help="render threads (numba) [1]")
    p.set_defaults(func=_run)
