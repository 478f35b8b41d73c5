# Local profile for this 2-core machine. Snakemake loads `profiles/default` beside the Snakefile
# by itself; the repository-root link `profiles -> workflow/profiles` makes plain
# `snakemake --cores 2` pick this file up ("Using workflow specific profile profiles/default").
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
