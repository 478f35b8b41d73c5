"""Snakemake script: compose frame-chunk DIC files of one test (vppdic.stages.dic.merge_dic_chunks)."""
import logging

from vppdic.stages.dic import merge_dic_chunks

sm = snakemake  # noqa: F821  (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO,
                    format="%(asctime)s %(name)s %(levelname)s: %(message)s")
merge_dic_chunks(list(sm.input.chunks), sm.output.nc)
