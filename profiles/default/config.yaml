# Workflow profile, picked up automatically by `snakemake` run in this directory (Snakemake uses
# profiles/default next to the Snakefile unless --workflow-profile none is given). Command-line
# options override these.

# Rerun a job when its inputs are newer, its input set changed, or its params changed (params carry
# the config sections that affect the job, see workflow/rules/common.smk). `code` is left out on
# purpose: editing the softcoevo package or a rule's text does not silently rerun hours of
# evolution. Force a rerun with `-R RULE` (e.g. `-R figures`) or `--forcerun TARGET`.
rerun-triggers: [mtime, input, params, software-env]

# A run killed midway leaves incomplete outputs: rerun those jobs (the commands resume from the
# checkpoint.json they keep in the run directory) instead of stopping with an error.
rerun-incomplete: true

# Keep going with independent jobs when one fails, and show the failing command and its log.
keep-going: true
printshellcmds: true
show-failed-logs: true

# Filesystem latency before declaring an output missing (seconds); shared filesystems need more.
latency-wait: 10
