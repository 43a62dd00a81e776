# Continuum solve of the order-parameter model [GL1] for each deep run, with D fitted.


rule solve_continuum:
    """Stationary rho(y) of [GL1] and u(y) from the constitutive relation; D fitted to MD."""
    input:
        reduced=f"{RES}/reduced/deep/{{run}}.nc",
    output:
        f"{RES}/continuum/{{run}}.nc",
    log:
        f"{RES}/logs/continuum/{{run}}.log",
    params:
        solver=continuum_params,
        code=code_of("continuum"),
    threads: 1
    resources:
        runtime=RUNTIME["fit"],
        mem_mb=1000,
    conda:
        ENV
    shell:
        "grainflow continuum solve --params {params.solver:q} --reduced {input.reduced} "
        "--out {output} 2> {log}"
