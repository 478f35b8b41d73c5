"""Snakemake script: render one synthetic scene (vppdic.stages.synth.render_scene)."""
import logging
from pathlib import Path

from vppdic.stages.synth import render_scene

sm = snakemake  # noqa: F821  (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO,
                    format="%(asctime)s %(name)s %(levelname)s: %(message)s")
render_scene(sm.input.scene, Path(sm.output.manifest).parent, threads=sm.threads)
