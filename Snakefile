# vppdic workflow: raw/ (and synthetic scenes) -> ingest -> dic -> strain -> profiles
#   -> stiffness -> models -> report.  Run: snakemake --cores 2
# The config is found beside this Snakefile, so `--snakefile` from another working directory
# works too; results/, raw/ and the logs are relative to the working directory.
import os

from snakemake.utils import min_version, validate

import yaml

from vppdic.io.config_file import check_config_numbers, exponent_numbers
from vppdic.resources import schema_path

min_version("9.0")


configfile: os.path.join(workflow.basedir, "workflow", "config", "config.yaml")


# Snakemake reads the config as YAML 1.1: '025' as 21 (refused here, naming the file and
# line) and '1e-4' as text (made the number it is, where the schema wants a number)
check_config_numbers(workflow.configfiles)
with open(schema_path("config"), encoding="utf-8") as fh:
    exponent_numbers(config, yaml.safe_load(fh))
validate(config, str(schema_path("config")))


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/synth.smk"
include: "workflow/rules/ingest.smk"
include: "workflow/rules/dic.smk"
include: "workflow/rules/strain.smk"
include: "workflow/rules/stiffness.smk"
include: "workflow/rules/models.smk"
include: "workflow/rules/compare.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/bench.smk"


onstart:
    remove_leftovers()


rule all:
    default_target: True
    input:
        all_targets,
