# SLURM profile (snakemake-executor-plugin-slurm): pip install "grainflow[slurm]", then
#   snakemake --workflow-profile workflow/profiles/slurm --config fidelity=paper
# Threads, runtime (minutes) and mem_mb of every rule come from the rules and the
# preset (config/fidelity/*.yaml: threads, runtime); set your account/partition below.
executor: slurm
jobs: 64
latency-wait: 60
rerun-incomplete: true
retries: 1
show-failed-logs: true
default-resources:
  slurm_account: ""
  slurm_partition: ""
  runtime: 60
  mem_mb: 2000
