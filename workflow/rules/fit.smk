# Fits: the constants of the theory, each with its uncertainty, as JSON.


rule fit_thin_thresholds:
    """Yield (sigma_1) and stop (sigma_2) stresses per pressure, jumps at yield."""
    input:
        thin=THIN_REDUCED,
    output:
        FITS["thin_thresholds"],
    log:
        f"{RES}/logs/fits/thin_thresholds.log",
    params:
        code=code_of("fit"),
    threads: 1
    resources:
        runtime=RUNTIME["fit"],
        mem_mb=2000,
    conda:
        ENV
    shell:
        "grainflow fit thresholds --thin {input.thin} --out {output} 2> {log}"


rule fit_order_parameter:
    """Collapse of rho vs delta and the fit of rho_*, A, delta_* (every seed of every pressure:
    the spread of the ramps fitted alone is the constants' error)."""
    input:
        thin=THIN_REDUCED + THIN_SEEDS_REDUCED,
    output:
        FITS["order_parameter"],
    log:
        f"{RES}/logs/fits/order_parameter.log",
    params:
        code=code_of("fit"),
    threads: 1
    resources:
        runtime=RUNTIME["fit"],
        mem_mb=2000,
    conda:
        ENV
    shell:
        "grainflow fit order-parameter --thin {input.thin} --out {output} 2> {log}"


rule fit_q_exponents:
    """Exponents of q, q_x, q_y from sigma^f/sigma vs rho (thin: every seed of every pressure, and deep)."""
    input:
        thin=THIN_REDUCED + THIN_SEEDS_REDUCED,
        deep=DEEP_REDUCED,
    output:
        FITS["q_exponents"],
    log:
        f"{RES}/logs/fits/q_exponents.log",
    params:
        code=code_of("fit"),
    threads: 1
    resources:
        runtime=RUNTIME["fit"],
        mem_mb=2000,
    conda:
        ENV
    shell:
        "grainflow fit q-exponents --thin {input.thin} --deep {input.deep} --out {output} 2> {log}"


rule fit_viscosity:
    """mu_f, the kinetic-viscosity collapse, full vs fluid viscosity."""
    input:
        thin=THIN_REDUCED,
        deep=DEEP_REDUCED,
    output:
        FITS["viscosity"],
    log:
        f"{RES}/logs/fits/viscosity.log",
    params:
        code=code_of("fit"),
        viscosity=VISCOSITY_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["fit"],
        mem_mb=2000,
    conda:
        ENV
    shell:
        "grainflow fit viscosity --thin {input.thin} --deep {input.deep} --params {params.viscosity:q} "
        "--out {output} 2> {log}"


rule fit_gnu:
    """Measured G(nu) against Carnahan-Starling, free volume and Luding."""
    input:
        thin=THIN_REDUCED,
        deep=DEEP_REDUCED,
    output:
        FITS["gnu"],
    log:
        f"{RES}/logs/fits/gnu.log",
    params:
        code=code_of("fit"),
        gnu=GNU_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["fit"],
        mem_mb=2000,
    conda:
        ENV
    shell:
        "grainflow fit gnu --thin {input.thin} --deep {input.deep} --params {params.gnu:q} --out {output} 2> {log}"


rule fit_temperature:
    """A_T in T^1/2 = A_T gamma_dot."""
    input:
        thin=THIN_REDUCED,
        deep=DEEP_REDUCED,
    output:
        FITS["temperature"],
    log:
        f"{RES}/logs/fits/temperature.log",
    params:
        code=code_of("fit"),
    threads: 1
    resources:
        runtime=RUNTIME["fit"],
        mem_mb=2000,
    conda:
        ENV
    shell:
        "grainflow fit temperature --thin {input.thin} --deep {input.deep} --out {output} 2> {log}"


rule fit_deep_stress:
    """-sigma_yx per deep run against Table 1; Bagnold exponent."""
    input:
        deep=DEEP_REDUCED,
    output:
        FITS["deep_stress"],
    log:
        f"{RES}/logs/fits/deep_stress.log",
    params:
        code=code_of("fit"),
        table=TABLE1,
        expected=TABLE_SIGMA,
    threads: 1
    resources:
        runtime=RUNTIME["fit"],
        mem_mb=2000,
    conda:
        ENV
    shell:
        "grainflow fit deep-stress --deep {input.deep} --table {params.table} --out {output} 2> {log}"
