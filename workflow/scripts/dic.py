"""Snakemake script: DIC of one test, or of one frame chunk (vppdic.stages.dic.run_dic)."""
import json
import logging

from vppdic.config import DicConfig
from vppdic.stages.dic import run_dic

sm = snakemake  # noqa: F821  (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO,
                    format="%(asctime)s %(name)s %(levelname)s: %(message)s")
frames = None
if "start" in sm.wildcards.keys():
    frames = (int(sm.wildcards.start), int(sm.wildcards.stop))
run_dic(sm.input.ingest, sm.output.nc, threads=sm.threads, frames=frames,
        config=DicConfig.from_mapping(json.loads(sm.params.cfg)))
