# softcoevo: the whole study as one Snakemake DAG.
#
#   snakemake --cores 2                                   # default (small) study, config/config.yaml
#   snakemake --cores 2 --configfile config/paper.yaml    # the paper's numbers (see docs/workflow.md)
#   snakemake --cores 2 -R figures                        # rebuild the figures from existing results
#
# This file only includes the rule files and names the final targets; every rule is a thin call of
# the `softcoevo` command line (workflow/rules/*.smk), and config handling lives in common.smk.

from snakemake.utils import min_version

min_version("9.0")


include: "workflow/rules/common.smk"
include: "workflow/rules/coevolution.smk"
include: "workflow/rules/afpo.smk"
include: "workflow/rules/robustness.smk"
include: "workflow/rules/methods_robustness.smk"
include: "workflow/rules/stats.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/viewer.smk"
include: "workflow/rules/environments.smk"


rule all:
    """The finished study: statistics, the claims table, every figure and the viewer pages."""
    input:
        STATS_OUTPUTS,
        FIGURE_OUTPUTS,
        VIEWER_OUTPUTS,
        ENV_OUTPUTS,
    default_target: True
