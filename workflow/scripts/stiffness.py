"""Snakemake script: EI_i, EI_p of one test (vppdic.stages.stiffness.run_stiffness)."""
import json
import logging

from vppdic.config import StiffnessConfig
from vppdic.stages.stiffness import run_stiffness

sm = snakemake  # noqa: F821  (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO,
                    format="%(asctime)s %(name)s %(levelname)s: %(message)s")
run_stiffness(sm.input.ingest, sm.input.profiles, sm.output.nc,
              config=StiffnessConfig.from_mapping(json.loads(sm.params.cfg)))
