# Local profile for this 2-core machine. Snakemake loads a workflow's profiles/default by itself
# only when it sits beside the Snakefile's folder (workflow/Snakefile layout); with the
# Snakefile at the repository root, name it: `snakemake --workflow-profile workflow/profiles/default`
# (plain `snakemake --cores 2` gives the same jobs, only without the settings below).
# Units: mem_mb [MB], runtime [min], threads [CPUs].
cores: 2
scheduler: greedy              # the ILP scheduler costs more than it saves on 2 cores
printshellcmds: false
rerun-incomplete: false
keep-going: false
resources:
  mem_mb: 16000                # total memory the running jobs may claim together [MB]
default-resources:
  mem_mb: 2000
  runtime: 60
# DIC is the only stage that uses both cores in one job; the others run side by side.
set-threads:
  dic: 2
  dic_chunk: 2
  synth: 2
set-resources:
  dic:
    mem_mb: 6000
  dic_chunk:
    mem_mb: 6000
  synth:
    mem_mb: 4000
