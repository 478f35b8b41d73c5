# Local default profile: picked up automatically by `snakemake` from workflow/profiles/default.
cores: 2
scheduler: greedy
printshellcmds: false
rerun-incomplete: false
keep-going: false
default-resources:
  mem_mb: 4000
  runtime: 60
