# Figures: one rule per figure of the paper, PNG + PDF, drawn by `grainflow plot NAME`.
# Each figure draws what the preset produced and says in its notes what is missing.
# The rules are made from FIGURE_TABLE (common.smk): name, report category, inputs.

for _name, (_category, _inputs) in FIGURE_TABLE.items():

    rule:
        name:
            f"plot_{_name}"
        input:
            **_inputs,
        output:
            png=report(f"{RES}/figures/{_name}.png", caption=f"../report/{_name}.rst", category=_category),
            pdf=f"{RES}/figures/{_name}.pdf",
        log:
            f"{RES}/logs/figures/{_name}.log",
        params:
            code=code_of("plot"),
            figure=FIGURE_PARAMS,
            # plain values and default arguments bind this figure's name and input keys now: the
            # shell command is formatted when the job runs, after the loop has moved on
            name=_name,
            files=figure_options(tuple(_inputs)),
        threads: 1
        resources:
            runtime=RUNTIME["plot"],
            mem_mb=2000,
        conda:
            ENV
        message:
            "Plotting {params.name}"
        shell:
            "grainflow plot {params.name} {params.files} --params {params.figure:q} --code {params.code} "
            "--out {output.png} 2> {log}"
