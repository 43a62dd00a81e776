# Reductions: trajectories to coarse-grained, time-averaged fields with standard errors.


rule reduce_thin_ramp:
    """Layer averages of every ramp step (stresses split fluid/solid, rho, nu, T, gamma_dot)."""
    input:
        f"{RES}/sim/thin/{{ramp}}_ramp.nc",
    output:
        f"{RES}/reduced/thin/{{ramp}}_ramp.nc",
    log:
        f"{RES}/logs/reduced/thin/{{ramp}}_ramp.log",
    params:
        reduce=REDUCE_PARAMS,
        code=code_of("reduce"),
    threads: 1
    resources:
        runtime=RUNTIME["reduce"],
        mem_mb=2000,
    conda:
        ENV
    shell:
        "grainflow reduce thin --params {params.reduce:q} --traj {input} --out {output} 2> {log}"


rule reduce_relaxation:
    """rho(t) and gamma_dot(t) after each kick of the relaxation experiment."""
    input:
        f"{RES}/sim/thin/P{{P}}_relax.nc",
    output:
        f"{RES}/reduced/thin/P{{P}}_relax.nc",
    log:
        f"{RES}/logs/reduced/thin/P{{P}}_relax.log",
    params:
        reduce=REDUCE_PARAMS,
        code=code_of("reduce"),
    threads: 1
    resources:
        runtime=RUNTIME["reduce"],
        mem_mb=2000,
    conda:
        ENV
    shell:
        "grainflow reduce relax --params {params.reduce:q} --traj {input} --out {output} 2> {log}"


rule reduce_deep_profiles:
    """Vertical profiles over the steady window of one deep run."""
    input:
        f"{RES}/sim/deep/{{run}}.nc",
    output:
        f"{RES}/reduced/deep/{{run}}.nc",
    log:
        f"{RES}/logs/reduced/deep/{{run}}.log",
    params:
        reduce=REDUCE_PARAMS,
        code=code_of("reduce"),
    threads: 1
    resources:
        runtime=RUNTIME["reduce"],
        mem_mb=4000,
    conda:
        ENV
    shell:
        "grainflow reduce deep --params {params.reduce:q} --traj {input} --out {output} 2> {log}"
