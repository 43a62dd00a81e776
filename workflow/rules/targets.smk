# Named targets: `snakemake --cores 2 NAME` builds that and only what it needs.


rule thin:
    """Every thin-layer trajectory: the ramps at each pressure and the relaxation run."""
    input:
        THIN_TRAJ,
        RELAX_TRAJ,


rule deep:
    """Every deep-layer trajectory of the preset's Table 1 runs."""
    input:
        DEEP_TRAJ,


rule reduced:
    """Every reduced file (layer averages, relaxation curves, deep profiles)."""
    input:
        THIN_REDUCED,
        RELAX_REDUCED,
        DEEP_REDUCED,


rule hysteresis:
    """The hysteresis diagram at P = 40 and the yield/stop thresholds."""
    input:
        f"{RES}/figures/hysteresis.png",
        FITS["thin_thresholds"],


rule qfits:
    """The q, q_x, q_y exponent fits (thin and deep) and their figures."""
    input:
        FITS["q_exponents"],
        f"{RES}/figures/q_thin.png",
        f"{RES}/figures/q_deep.png",


rule viscosity:
    """mu_f, the kinetic-viscosity collapse, full vs fluid viscosity, and their figures."""
    input:
        FITS["viscosity"],
        f"{RES}/figures/viscosity_thin.png",
        f"{RES}/figures/deep_viscosity.png",
        f"{RES}/figures/deep_rates.png",


rule gnu:
    """Measured G(nu) against kinetic theory, thin and deep."""
    input:
        FITS["gnu"],
        f"{RES}/figures/gnu_thin.png",
        f"{RES}/figures/gnu_deep.png",


rule continuum:
    """The continuum solve of every deep run and the comparison figure."""
    input:
        CONTINUUM,
        f"{RES}/figures/continuum_profiles.png",


rule sensitivity:
    """The sensitivity set of the deep layer: each variant's and its base's reduced
    profiles and continuum solve (what the interface width and D depend on)."""
    input:
        SENS_REDUCED,
        SENS_CONTINUUM,


rule fits:
    """Every fit JSON."""
    input:
        list(dict.fromkeys(FITS.values())),


rule figures:
    """Every figure of the paper, from our data (PNG + PDF)."""
    input:
        FIGURE_FILES,


rule report:
    """The report and the claims table."""
    input:
        f"{RES}/report/report.html",
        f"{RES}/report/claims.csv",


rule study:
    """The speed-accuracy and extremes study and the settings it recommends per preset."""
    input:
        STUDY_FILES,
        STUDY_RECOMMENDATION,


rule amber:
    """Every trajectory in the netCDF-3 AMBER form MDAnalysis reads: amber/{thin,deep}/*.nc."""
    input:
        [p.replace(f"{RES}/sim/", f"{RES}/amber/", 1) for p in THIN_TRAJ + [RELAX_TRAJ] + DEEP_TRAJ],
