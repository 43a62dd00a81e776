# The speed-accuracy and extremes study (results/{fid}/study/): cost against
# error for each knob, one CSV (+ its column description) and one Pareto plot
# per knob, and the settings they support per preset.


rule study_knob:
    """Measure cost (CPU s, particle-steps) against error of the observables for one knob."""
    output:
        csv=f"{RES}/study/{{knob}}.csv",
        png=f"{RES}/study/{{knob}}.png",
        meta=f"{RES}/study/{{knob}}.json",
    log:
        f"{RES}/logs/study/{{knob}}.log",
    params:
        study=study_params,
        code=code_of("study"),
    threads: study_threads
    resources:
        runtime=RUNTIME["deep"],
        mem_mb=4000,
    conda:
        ENV
    message:
        "Speed-accuracy study of {wildcards.knob}"
    shell:
        "grainflow study {wildcards.knob} --params {params.study:q} --workers {threads} --out {output.csv} "
        "--plot {output.png} 2> {log}"


rule recommend_study_settings:
    """Settings (dt, integrator, windows, skin, L_x, deep window) each preset's error budget supports."""
    input:
        STUDY_FILES,
    output:
        f"{RES}/study/recommendation.json",
    log:
        f"{RES}/logs/study/recommendation.log",
    params:
        preset=gfconfig.to_json({"preset": FID}),
        code=code_of("recommend"),
    threads: 1
    resources:
        runtime=RUNTIME["fit"],
        mem_mb=1000,
    conda:
        ENV
    message:
        "Recommended settings from the speed-accuracy study"
    shell:
        "grainflow study recommend --inputs {input} --params {params.preset:q} --out {output} 2> {log}"
