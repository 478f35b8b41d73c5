"""Snakemake script: render one synthetic scene (vppdic.stages.synth.render_scene)."""
import logging
from pathlib import Path

from vppdic.stages.synth import render_scene

sm = snakemake  # noqa: F821  (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO,
                    format="%(asctime)s %(name)s %(levelname)s: %(message)s")
# results/synthetic/<scene> is the workflow's own folder: what a killed or older render left
# there (Snakemake removes only the declared outputs) is replaced
render_scene(sm.input.scene, Path(sm.output.manifest).parent, threads=sm.threads, owned=True)
