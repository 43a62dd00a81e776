# Auto-loaded by `snakemake` run from the project root (Snakemake looks in
# profiles/default next to the Snakefile). Local execution on all cores.
cores: all
# A job killed midway is rerun; simulations resume from their checkpoint.
rerun-incomplete: true
show-failed-logs: true
