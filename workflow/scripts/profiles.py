"""Snakemake script: midspan kinematics + figures of one test (run_profiles)."""
import json
import logging
from pathlib import Path

from vppdic.config import StrainConfig
from vppdic.stages.strain import run_profiles

sm = snakemake  # noqa: F821  (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO,
                    format="%(asctime)s %(name)s %(levelname)s: %(message)s")
run_profiles(sm.input.strain, sm.input.dic, sm.input.ingest, sm.output.nc,
             config=StrainConfig.from_mapping(json.loads(sm.params.cfg)),
             figures_dir=Path(sm.output.maps).parent, test_id=sm.wildcards.test)
