"""The paper's published numbers, in one place: what we compare against.

Volfson, Tsimring & Aranson, PRE 68, 021301 (2003); the list of what it reports
is docs/physics.md section 8.  The claims (:mod:`grainflow.report.claims`), the
figures' reference lines, the theory's default constants and the default
calibration of the continuum solve all read these names.  Table 1 is data, not
code: it lives in ``config/table1.tsv`` and is read through
:func:`grainflow.config.read_table1`.

Units as in docs/physics.md section 1: stresses in m g/d, rates in sqrt(g/d).
"""

from pathlib import Path

# --- the materials (Sec. V and Table 1): restitution coefficients of a head-on collision
E_THIN = 0.92  #: thin layer
E_DEEP = 0.82  #: deep layer (the paper's gamma_n = 16.7 gives 0.92 instead: docs/physics.md section 3)

# --- the order-parameter model [GL1], [FF] as calibrated on the thin layer (Sec. V)
RHO_STAR = 0.6  #: rho_* of F(rho, delta)
A = 25.0  #: A of E(delta) = exp(-A (delta^2 - delta_*^2))
DELTA_STAR = 0.26  #: delta_*: below it only the solid exists

# --- the constitutive relation [constit1a]: sigma^f_ab = q_a(rho) sigma_ab
Q_EXPONENT = 2.5  #: q = (1 - rho)^2.5 (shear, sigma_yx and sigma_xy)
QX_EXPONENT = 1.9  #: q_x = (1 - rho)^1.9 (sigma_xx, thin layer)
QY_EXPONENT = 1.9  #: alpha of q_y = (1 - rho^beta)^alpha (sigma_yy)
QY_BETA = 1.2  #: beta of q_y
MU_F = 12.0  #: fluid viscosity: -sigma^f_yx = mu_f gamma_dot at small gamma_dot

# --- kinetic theory: the correlation functions G(nu) the paper compares with
NU_C = 0.82  #: random close packing, the pole of the free-volume G_FV
NU_0 = 0.7  #: centre of Luding's sigmoid between G_CS and G_FV
M_0 = 0.01  #: width of Luding's sigmoid
NU_CS_MAX = 0.67  #: G follows Carnahan-Starling below this area fraction

# --- thin Couette layer (Sec. V)
THRESHOLD_P = 40.0  #: the pressure at which the paper states the thresholds below
SIGMA_1 = 12.6  #: |sigma_yx| at which flow starts on the way up
SIGMA_2 = 9.4  #: |sigma_yx| at which flow stops on the way down
GAMMA_DOT_JUMP = 0.35  #: gamma_dot just above yield
RHO_JUMP = 0.15  #: rho just above yield
MU_F_PRESSURES = (20.0, 30.0, 40.0)  #: pressures at which the paper reads mu_f off the ramp
#: |sigma_yx|/P where the flow stops: the full stress stays finite as gamma_dot -> 0
FULL_STRESS_AT_STOP = SIGMA_2 / THRESHOLD_P
RELAX_P = 40.0  #: pressure of the relaxation experiment (Sec. V.B)
RELAX_SIGMA_YX = -12.0  #: the jammed state the kicks start from

# --- deep layer (Sec. VI)
#: the diffusion constant D of [GL1] the paper used for each run's continuum solution
D_FIT = {"P10V5": 1.0, "P10V50": 1.0, "P50V5": 5.0, "P50V50": 10.0}
BAGNOLD_EXPONENT = 2.0  #: sigma^R_yx ~ gamma_dot^2
SAVAGE_EXPONENT = 1.0  #: T^(1/2) ~ gamma_dot

#: the continuum solve's constants as the paper calibrated them (keys of the solve's params);
#: ``theory`` in config/config.yaml overrides them one by one (see :func:`calibration`)
CALIBRATION = {"rho_star": RHO_STAR, "A": A, "delta_star": DELTA_STAR,
               "q_exponent": Q_EXPONENT, "mu_f": MU_F}


def calibration(overrides=None):
    """The continuum solve's constants: the paper's (``CALIBRATION``) with ``overrides`` applied.

    overrides: dict of some CALIBRATION keys (config.yaml ``theory``) or None.
    An unknown key is an error naming it and the allowed ones; the values are
    checked by the solver (:func:`grainflow.theory.continuum.check_continuum_params`).
    """
    overrides = dict(overrides or {})
    unknown = sorted(set(overrides) - set(CALIBRATION))
    if unknown:
        raise ValueError(f"theory: unknown key(s) {unknown}; allowed: {', '.join(CALIBRATION)}")
    return {**CALIBRATION, **{k: float(v) for k, v in overrides.items()}}


#: Table 1 of this checkout (the default of config.yaml ``deep.table``)
TABLE1_PATH = Path(__file__).resolve().parents[2] / "config" / "table1.tsv"


def table1_sigma_yx(path=TABLE1_PATH):
    """Table 1's -sigma_yx [m g/d] per run id, read from ``path`` (config/table1.tsv)."""
    from grainflow.config import read_table1

    return {str(row["run"]): float(row["minus_sigma_yx"]) for row in read_table1(path)}
