# The report: the claims table (paper vs ours) first, then every figure with its
# caption, the deviations and decisions, the speed-accuracy study with its
# recommended settings, and the provenance of every run.


rule render_report:
    """Claims table (claims.csv) and one self-contained HTML report with the figures embedded."""
    input:
        figures=FIGURE_FILES,
        fits=list(dict.fromkeys(FITS.values())),
        continuum=CONTINUUM,
        thin=THIN_REDUCED,
        relax=RELAX_REDUCED,
        deep=DEEP_REDUCED,
        thin_traj=THIN_TRAJ,
        relax_traj=RELAX_TRAJ,
        deep_traj=DEEP_TRAJ,
        study=STUDY_FILES,
        study_plots=expand(f"{RES}/study/{{knob}}.png", knob=STUDY_KNOBS),
        recommendation=f"{RES}/study/recommendation.json",
        sens_reduced=SENS_REDUCED,
        sens_continuum=SENS_CONTINUUM,
        lammps=LAMMPS_REFERENCE,
        causes=CLAIM_CAUSES,
    output:
        html=report(f"{RES}/report/report.html", caption="../report/report.rst", category="Report"),
        claims=report(f"{RES}/report/claims.csv", caption="../report/claims.rst", category="Report"),
    log:
        f"{RES}/logs/report/report.log",
    params:
        code=code_of("report"),
        preset=preset_json(),
        figure=REPORT_PARAMS,
        references=REFERENCE_PARAMS,
        reference_root=REFERENCE_ROOT,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Rendering the report and the claims table"
    shell:
        "grainflow report --figures {input.figures} --fits {input.fits} --continuum {input.continuum} "
        "--reduced {input.thin} {input.relax} {input.deep} "
        "--trajectories {input.thin_traj} {input.relax_traj} {input.deep_traj} "
        "--study {input.recommendation} {input.study} {input.study_plots} "
        "--sensitivity-reduced {input.sens_reduced} --sensitivity-continuum {input.sens_continuum} "
        "--lammps {input.lammps} --causes {input.causes} --references {params.reference_root} "
        "--reference-config {params.references:q} "
        "--preset {params.preset:q} --params {params.figure:q} --code {params.code} "
        "--out {output.html} --claims {output.claims} 2> {log}"


rule reference:
    """Keep this preset's verdicts in the repository: reference/PRESET/ (claims.csv, the fit
    JSONs, the figure PNGs, summary.json/.md with the counts, the cost, the commit and the
    hashes), written whole; run it after a finished run, then commit the folder."""
    input:
        claims=f"{RES}/report/claims.csv",
        html=f"{RES}/report/report.html",
        fits=list(dict.fromkeys(FITS.values())),
        figures=FIGURE_FILES,
    output:
        f"{RES}/report/reference_summary.json",
    log:
        f"{RES}/logs/report/reference.log",
    params:
        code=code_of("report"),
        name=FID,
        config_hash=study_config_hash(FID),
        root=REFERENCE_ROOT,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=1000,
    conda:
        ENV
    message:
        "Keeping the {params.name} preset's results in {params.root}/{params.name}/"
    shell:
        "grainflow reference --preset-name {params.name} --claims {input.claims} --fits {input.fits} "
        "--figures {input.figures} "
        "--config-hash {params.config_hash} --out {params.root}/{params.name} --stamp {output} 2> {log}"
