# Profile for running the study on a SLURM cluster with snakemake-executor-plugin-slurm
# (pip install snakemake-executor-plugin-slurm; see docs/workflow.md). Use it from a login node:
#
#   snakemake --profile profiles/slurm --configfile config/paper.yaml
#
# Each rule becomes one sbatch job requesting the rule's declared threads (cpus_per_task), mem_mb
# and runtime (minutes). Coevolution, AFPO and robustness runtimes are derived from the number of
# simulations of each job (config key `resources`, see config/README.md); override any of them here
# under set-resources. Set the account and partition of your site below if it has no defaults.
executor: slurm
jobs: 100                      # at most this many SLURM jobs queued or running at once
default-resources:
  # Uncomment where your site has no default account or partition:
  # slurm_account: "my_account"      # sacctmgr show associations user=$USER
  # slurm_partition: "my_partition"  # sinfo -s
  mem_mb: 1000
  runtime: 30
# Per-rule overrides, e.g. when the runtime estimate is too tight on your nodes:
# set-resources:
#   coevolution:
#     runtime: 240
#   figures:
#     mem_mb: 4000
# Run each evolution job on 4 cores (bit-identical results whatever the thread count):
# set-threads:
#   coevolution: 4
#   afpo: 4
#   robustness: 8
rerun-triggers: [mtime, input, params, software-env]
rerun-incomplete: true
keep-going: true
printshellcmds: true
latency-wait: 60               # shared filesystems may show new files late
retries: 1                     # a job killed by the node (preemption, timeout) is retried once
# Keep the SLURM logs of successful jobs too (they are small), in .snakemake/slurm_logs:
slurm-keep-successful-logs: true
