# grainflow: Volfson, Tsimring & Aranson, PRE 68, 021301 (2003), reproduced.
# Table of contents only; the rules live in workflow/rules/, the physics in src/grainflow.
from snakemake.utils import min_version

min_version("9.11")


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/reduce.smk"
include: "workflow/rules/fit.smk"
include: "workflow/rules/continuum.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/study.smk"
include: "workflow/rules/targets.smk"


rule all:
    """The whole study of the chosen preset, ending in the report."""
    input:
        f"{RES}/report/report.html",
        f"{RES}/report/claims.csv",
    default_target: True
