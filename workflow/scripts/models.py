"""Snakemake script: VPPB and JC-p curves of one test (vppdic.stages.models.run_models)."""
import json
import logging
from pathlib import Path

from vppdic.config import ModelsConfig
from vppdic.stages.models import run_models

sm = snakemake  # noqa: F821  (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO,
                    format="%(asctime)s %(name)s %(levelname)s: %(message)s")
run_models(sm.input.ingest, sm.output.nc,
           config=ModelsConfig.from_mapping(json.loads(sm.params.cfg)),
           cards_dir=Path(sm.input.cards[0]).parent)
