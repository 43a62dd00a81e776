# The speed-accuracy and extremes study (results/{fid}/study/): cost against
# error for each knob, one CSV and one Pareto plot per study.


rule study_knob:
    """Measure cost (CPU s, particle-steps) against error of the observables for one knob."""
    output:
        csv=f"{RES}/study/{{knob}}.csv",
        png=f"{RES}/study/{{knob}}.png",
    log:
        f"{RES}/logs/study/{{knob}}.log",
    params:
        study=STUDY_PARAMS,
        code=code_hash("dem", "scenes", "reduce", "fit"),
    threads: THREADS
    resources:
        runtime=RUNTIME["deep"],
        mem_mb=4000,
    conda:
        ENV
    shell:
        "grainflow study {wildcards.knob} --params {params.study:q} --out {output.csv} "
        "--plot {output.png} 2> {log}"
