# Figures: one rule per figure of the paper, PNG + PDF, drawn by `grainflow plot NAME`.
# Each figure draws what the preset produced and says in its notes what is missing.

FIGURE_PARAMS = gfconfig.to_json({"pressures": PRESSURES, "runs": RUNS, "preset": FID})


rule plot_geometry_thin:
    """Snapshot of the thin layer: grains by speed and by solid contacts, plates drawn."""
    input:
        trajectories=THIN_TRAJ,
    output:
        png=report(f"{RES}/figures/geometry_thin.png", caption="../report/geometry_thin.rst", category="Geometry"),
        pdf=f"{RES}/figures/geometry_thin.pdf",
    log:
        f"{RES}/logs/figures/geometry_thin.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting geometry_thin"
    shell:
        "grainflow plot geometry_thin --trajectories {input.trajectories} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_geometry_deep:
    """Snapshot of a deep layer: grains by speed and by solid contacts, plates drawn."""
    input:
        trajectories=DEEP_TRAJ,
    output:
        png=report(f"{RES}/figures/geometry_deep.png", caption="../report/geometry_deep.rst", category="Geometry"),
        pdf=f"{RES}/figures/geometry_deep.pdf",
    log:
        f"{RES}/logs/figures/geometry_deep.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting geometry_deep"
    shell:
        "grainflow plot geometry_deep --trajectories {input.trajectories} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_hysteresis:
    """gamma_dot and rho vs sigma_yx at P = 40, ramp up and down."""
    input:
        reduced=THIN_REDUCED,
        fits=[FITS["thin_thresholds"]],
    output:
        png=report(f"{RES}/figures/hysteresis.png", caption="../report/hysteresis.rst", category="Thin layer"),
        pdf=f"{RES}/figures/hysteresis.pdf",
    log:
        f"{RES}/logs/figures/hysteresis.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting hysteresis"
    shell:
        "grainflow plot hysteresis --reduced {input.reduced} --fits {input.fits} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_rho_vs_delta:
    """rho vs delta for every P with the F(rho, delta) = 0 branches."""
    input:
        reduced=THIN_REDUCED,
        fits=[FITS["order_parameter"]],
    output:
        png=report(f"{RES}/figures/rho_vs_delta.png", caption="../report/rho_vs_delta.rst", category="Thin layer"),
        pdf=f"{RES}/figures/rho_vs_delta.pdf",
    log:
        f"{RES}/logs/figures/rho_vs_delta.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting rho_vs_delta"
    shell:
        "grainflow plot rho_vs_delta --reduced {input.reduced} --fits {input.fits} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_nu_T_vs_rho:
    """nu and T/P vs rho on the ramp down."""
    input:
        reduced=THIN_REDUCED,
    output:
        png=report(f"{RES}/figures/nu_T_vs_rho.png", caption="../report/nu_T_vs_rho.rst", category="Thin layer"),
        pdf=f"{RES}/figures/nu_T_vs_rho.pdf",
    log:
        f"{RES}/logs/figures/nu_T_vs_rho.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting nu_T_vs_rho"
    shell:
        "grainflow plot nu_T_vs_rho --reduced {input.reduced} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_relaxation:
    """rho(t) after the two kicks at P = 40."""
    input:
        reduced=RELAX_REDUCED,
    output:
        png=report(f"{RES}/figures/relaxation.png", caption="../report/relaxation.rst", category="Thin layer"),
        pdf=f"{RES}/figures/relaxation.pdf",
    log:
        f"{RES}/logs/figures/relaxation.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting relaxation"
    shell:
        "grainflow plot relaxation --reduced {input.reduced} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_shear_vs_delta:
    """Fluid and static shear stress vs delta at P = 30 with the q(rho) split."""
    input:
        reduced=THIN_REDUCED,
    output:
        png=report(f"{RES}/figures/shear_vs_delta.png", caption="../report/shear_vs_delta.rst", category="Thin layer"),
        pdf=f"{RES}/figures/shear_vs_delta.pdf",
    log:
        f"{RES}/logs/figures/shear_vs_delta.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting shear_vs_delta"
    shell:
        "grainflow plot shear_vs_delta --reduced {input.reduced} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_q_thin:
    """sigma^f/sigma vs rho (yx, xy, xx, yy) with the q fits and the paper's curves."""
    input:
        reduced=THIN_REDUCED,
        fits=[FITS["q_exponents"]],
    output:
        png=report(f"{RES}/figures/q_thin.png", caption="../report/q_thin.rst", category="Thin layer"),
        pdf=f"{RES}/figures/q_thin.pdf",
    log:
        f"{RES}/logs/figures/q_thin.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting q_thin"
    shell:
        "grainflow plot q_thin --reduced {input.reduced} --fits {input.fits} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_diagonal_stress:
    """sigma_xx, sigma_yy: fluid, solid, total vs delta at P = 30."""
    input:
        reduced=THIN_REDUCED,
    output:
        png=report(f"{RES}/figures/diagonal_stress.png", caption="../report/diagonal_stress.rst", category="Thin layer"),
        pdf=f"{RES}/figures/diagonal_stress.pdf",
    log:
        f"{RES}/logs/figures/diagonal_stress.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting diagonal_stress"
    shell:
        "grainflow plot diagonal_stress --reduced {input.reduced} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_viscosity_thin:
    """sigma^f_yx and sigma_yx vs gamma_dot, mu_f line, kinetic-viscosity inset."""
    input:
        reduced=THIN_REDUCED,
        fits=[FITS["viscosity"]],
    output:
        png=report(f"{RES}/figures/viscosity_thin.png", caption="../report/viscosity_thin.rst", category="Thin layer"),
        pdf=f"{RES}/figures/viscosity_thin.pdf",
    log:
        f"{RES}/logs/figures/viscosity_thin.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting viscosity_thin"
    shell:
        "grainflow plot viscosity_thin --reduced {input.reduced} --fits {input.fits} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_gnu_thin:
    """Measured G(nu) with Carnahan-Starling, free volume and Luding."""
    input:
        reduced=THIN_REDUCED,
        fits=[FITS["gnu"]],
    output:
        png=report(f"{RES}/figures/gnu_thin.png", caption="../report/gnu_thin.rst", category="Thin layer"),
        pdf=f"{RES}/figures/gnu_thin.pdf",
    log:
        f"{RES}/logs/figures/gnu_thin.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting gnu_thin"
    shell:
        "grainflow plot gnu_thin --reduced {input.reduced} --fits {input.fits} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_temperature:
    """T vs gamma_dot with T^1/2 = A_T gamma_dot."""
    input:
        reduced=THIN_REDUCED,
        fits=[FITS["temperature"]],
    output:
        png=report(f"{RES}/figures/temperature.png", caption="../report/temperature.rst", category="Thin layer"),
        pdf=f"{RES}/figures/temperature.pdf",
    log:
        f"{RES}/logs/figures/temperature.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting temperature"
    shell:
        "grainflow plot temperature --reduced {input.reduced} --fits {input.fits} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_deep_profiles:
    """nu, u, T, rho profiles of P10V5, P10V50, P50V5, P50V50."""
    input:
        reduced=DEEP_REDUCED,
    output:
        png=report(f"{RES}/figures/deep_profiles.png", caption="../report/deep_profiles.rst", category="Deep layer"),
        pdf=f"{RES}/figures/deep_profiles.pdf",
    log:
        f"{RES}/logs/figures/deep_profiles.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting deep_profiles"
    shell:
        "grainflow plot deep_profiles --reduced {input.reduced} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_deep_stress:
    """Fluid, solid and total stress profiles of P20F10."""
    input:
        reduced=DEEP_REDUCED,
    output:
        png=report(f"{RES}/figures/deep_stress.png", caption="../report/deep_stress.rst", category="Deep layer"),
        pdf=f"{RES}/figures/deep_stress.pdf",
    log:
        f"{RES}/logs/figures/deep_stress.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting deep_stress"
    shell:
        "grainflow plot deep_stress --reduced {input.reduced} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_q_deep:
    """sigma^f/sigma vs rho along the deep profiles."""
    input:
        reduced=DEEP_REDUCED,
        fits=[FITS["q_exponents"]],
    output:
        png=report(f"{RES}/figures/q_deep.png", caption="../report/q_deep.rst", category="Deep layer"),
        pdf=f"{RES}/figures/q_deep.pdf",
    log:
        f"{RES}/logs/figures/q_deep.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting q_deep"
    shell:
        "grainflow plot q_deep --reduced {input.reduced} --fits {input.fits} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_deep_rates:
    """Fluid and Reynolds shear stress vs local gamma_dot, Bagnold line."""
    input:
        reduced=DEEP_REDUCED,
        fits=[FITS["viscosity"], FITS["deep_stress"]],
    output:
        png=report(f"{RES}/figures/deep_rates.png", caption="../report/deep_rates.rst", category="Deep layer"),
        pdf=f"{RES}/figures/deep_rates.pdf",
    log:
        f"{RES}/logs/figures/deep_rates.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting deep_rates"
    shell:
        "grainflow plot deep_rates --reduced {input.reduced} --fits {input.fits} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_deep_viscosity:
    """Full and fluid viscosity vs nu and rho."""
    input:
        reduced=DEEP_REDUCED,
    output:
        png=report(f"{RES}/figures/deep_viscosity.png", caption="../report/deep_viscosity.rst", category="Deep layer"),
        pdf=f"{RES}/figures/deep_viscosity.pdf",
    log:
        f"{RES}/logs/figures/deep_viscosity.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting deep_viscosity"
    shell:
        "grainflow plot deep_viscosity --reduced {input.reduced} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_gnu_deep:
    """Measured G(nu) along the deep profiles."""
    input:
        reduced=DEEP_REDUCED,
        fits=[FITS["gnu"]],
    output:
        png=report(f"{RES}/figures/gnu_deep.png", caption="../report/gnu_deep.rst", category="Deep layer"),
        pdf=f"{RES}/figures/gnu_deep.pdf",
    log:
        f"{RES}/logs/figures/gnu_deep.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting gnu_deep"
    shell:
        "grainflow plot gnu_deep --reduced {input.reduced} --fits {input.fits} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"

rule plot_continuum_profiles:
    """Continuum vs MD rho and u, fitted and paper D."""
    input:
        continuum=CONTINUUM,
    output:
        png=report(f"{RES}/figures/continuum_profiles.png", caption="../report/continuum_profiles.rst", category="Continuum"),
        pdf=f"{RES}/figures/continuum_profiles.pdf",
    log:
        f"{RES}/logs/figures/continuum_profiles.log",
    params:
        code=code_hash("plots"),
        figure=FIGURE_PARAMS,
    threads: 1
    resources:
        runtime=RUNTIME["plot"],
        mem_mb=2000,
    conda:
        ENV
    message:
        "Plotting continuum_profiles"
    shell:
        "grainflow plot continuum_profiles --continuum {input.continuum} --params {params.figure:q} --code {params.code} "
        "--out {output.png} 2> {log}"
