# A stand-in cluster for testing the workflow's cluster readiness on one machine: every job goes
# through snakemake-executor-plugin-cluster-generic to submit.sh, which runs it as a separate
# detached process with its declared threads, memory and runtime (enforced with `timeout`), and logs
# each submission to .cluster-generic-test/submissions.tsv. Used by tests/test_workflow.py:
#   snakemake --profile profiles/cluster-generic-test --configfile config/smoke.yaml
# Paths are relative to the working directory (the repository root).
executor: cluster-generic
cluster-generic-submit-cmd: "profiles/cluster-generic-test/submit.sh {rule} {threads} {resources.mem_mb} {resources.runtime}"
cluster-generic-status-cmd: "profiles/cluster-generic-test/status.sh"
cluster-generic-cancel-cmd: "profiles/cluster-generic-test/cancel.sh"
jobs: 2
latency-wait: 5
max-status-checks-per-second: 5
# a local stand-in answers at once: look every second, not every 10 s (the default, right for a real scheduler)
seconds-between-status-checks: 1
rerun-triggers: [mtime, input, params, software-env]
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
