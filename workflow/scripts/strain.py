"""Snakemake script: strain field of one test (vppdic.stages.strain.run_strain)."""
import json
import logging

from vppdic.config import StrainConfig
from vppdic.stages.strain import run_strain

sm = snakemake  # noqa: F821  (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO,
                    format="%(asctime)s %(name)s %(levelname)s: %(message)s")
run_strain(sm.input.dic, sm.output.nc, ingest_nc=sm.input.ingest,
           config=StrainConfig.from_mapping(json.loads(sm.params.cfg)))
