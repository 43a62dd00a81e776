# Simulations: preparations, thin Couette ramps per pressure, the relaxation
# experiment, one deep run per Table 1 row. Each job resumes from its own
# checkpoint when rerun after a kill (--rerun-incomplete).


rule warm_numba_cache:
    """Compile every engine kernel once, so parallel jobs never compile into one cache."""
    output:
        f"{RES}/engine/numba_cache.json",
    log:
        f"{RES}/logs/warm_numba_cache.log",
    params:
        code=code_of("warm"),
    priority: PRIORITY["deep"]  # every simulation waits for it
    threads: 1
    resources:
        runtime=15,
        mem_mb=2000,
    conda:
        ENV
    shell:
        "grainflow warm-cache --out {output} 2> {log}"


rule simulate_thin_prep:
    """Compact the thin layer between its plates under the load P (shared by ramp and relaxation)."""
    input:
        rules.warm_numba_cache.output,
    output:
        f"{RES}/sim/thin/{{ramp}}_prep.npz",
    log:
        f"{RES}/logs/sim/thin/{{ramp}}_prep.log",
    params:
        scene=thin_prep_scene,
        code=code_of("simulate"),
    priority: PRIORITY["thin"]
    threads: THREADS
    resources:
        runtime=RUNTIME["prep"],
        mem_mb=1000,
    conda:
        ENV
    shell:
        "grainflow simulate thin-prep --scene {params.scene:q} --threads {threads} "
        "--out {output} 2> {log}"


rule simulate_thin_ramp:
    """Ramp delta = F/(L_x P) up through yield and down until the layer jams (Sec. V)."""
    input:
        prep=f"{RES}/sim/thin/{{ramp}}_prep.npz",
    output:
        f"{RES}/sim/thin/{{ramp}}_ramp.nc",
    log:
        f"{RES}/logs/sim/thin/{{ramp}}_ramp.log",
    params:
        scene=thin_ramp_scene,
        code=code_of("simulate"),
    priority: PRIORITY["thin"]
    threads: THREADS
    resources:
        runtime=RUNTIME["thin_ramp"],
        mem_mb=2000,
    conda:
        ENV
    shell:
        "grainflow simulate thin-ramp --scene {params.scene:q} --threads {threads} "
        "--prep {input.prep} --out {output} 2> {log}"


rule simulate_relaxation:
    """Kick a jammed layer held at sigma_yx below yield and record rho(t) (Sec. V.B)."""
    input:
        prep=f"{RES}/sim/thin/P{{P}}_prep.npz",
    output:
        f"{RES}/sim/thin/P{{P}}_relax.nc",
    log:
        f"{RES}/logs/sim/thin/P{{P}}_relax.log",
    params:
        scene=relax_scene,
        code=code_of("simulate"),
    threads: THREADS
    resources:
        runtime=RUNTIME["relax"],
        mem_mb=2000,
    conda:
        ENV
    shell:
        "grainflow simulate relax --scene {params.scene:q} --threads {threads} "
        "--prep {input.prep} --out {output} 2> {log}"


rule simulate_deep_prep:
    """Settle a deep layer under gravity and the plate load (Table 1 geometry)."""
    input:
        rules.warm_numba_cache.output,
    output:
        f"{RES}/sim/deep/{{run}}_prep.npz",
    log:
        f"{RES}/logs/sim/deep/{{run}}_prep.log",
    params:
        scene=deep_prep_scene,
        code=code_of("simulate"),
    priority: PRIORITY["deep"]
    threads: THREADS
    resources:
        runtime=RUNTIME["prep"],
        mem_mb=2000,
    conda:
        ENV
    shell:
        "grainflow simulate deep-prep --scene {params.scene:q} --threads {threads} "
        "--out {output} 2> {log}"


rule simulate_deep:
    """Shear a deep layer by its plate to a detected steady state, then sample it (Sec. VI)."""
    input:
        prep=f"{RES}/sim/deep/{{run}}_prep.npz",
    output:
        f"{RES}/sim/deep/{{run}}.nc",
    log:
        f"{RES}/logs/sim/deep/{{run}}.log",
    params:
        scene=deep_run_scene,
        code=code_of("simulate"),
    priority: PRIORITY["deep"]
    threads: THREADS
    resources:
        runtime=RUNTIME["deep"],
        mem_mb=4000,
    conda:
        ENV
    shell:
        "grainflow simulate deep --scene {params.scene:q} --threads {threads} "
        "--prep {input.prep} --out {output} 2> {log}"


rule amber_trajectory:
    """A trajectory rewritten in the netCDF-3 AMBER form that MDAnalysis reads (same data)."""
    input:
        f"{RES}/sim/{{layer}}/{{name}}.nc",
    output:
        f"{RES}/amber/{{layer}}/{{name}}.nc",
    log:
        f"{RES}/logs/amber/{{layer}}/{{name}}.log",
    message:
        "netCDF-3 AMBER copy of {input} for MDAnalysis"
    wildcard_constraints:
        layer="thin|deep",
        name=r"[A-Za-z0-9_.]+",
    params:
        code=code_of("convert"),
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    conda:
        ENV
    shell:
        "grainflow convert --format amber {input} {output} 2> {log}"
