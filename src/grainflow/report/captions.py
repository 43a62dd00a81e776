"""What the paper found, per figure, and the decisions docs/physics.md asks the report to list.

Text only: our numbers are inserted at report time from the claims table and
the figure files, never written here.
"""

#: figure name -> (title, what the paper reports for it)
PAPER_FINDINGS = {
    "geometry_thin": ("Thin Couette layer (Fig. 1)",
                      "500 grains in a 50 x 10 layer between two rough plates under pressure P, sheared by "
                      "opposite forces on the plates, no gravity."),
    "geometry_deep": ("Deep layer under gravity (Fig. 12)",
                      "Up to 20,000 grains under gravity below a heavy rough plate driven at constant speed "
                      "or force; periodic in x."),
    "hysteresis": ("Hysteresis of the transition, P = 40 (Fig. 2)",
                   "gamma_dot = 0 and rho = 1 up to sigma_1 ~ 12.6; above yield gamma_dot jumps to ~0.35 and rho "
                   "drops to ~0.15; on the way down flow persists to sigma_2 ~ 9.4, where the layer jams."),
    "rho_vs_delta": ("Order parameter vs delta = sigma/P (Fig. 3)",
                     "Flowing states at all P collapse onto F(rho, delta) = 0 with rho_* = 0.6, A = 25, "
                     "delta_* = 0.26."),
    "nu_T_vs_rho": ("Density and temperature vs rho (Fig. 4)",
                    "nu is almost constant for rho > 0.1; T/P is a single function of rho for all P."),
    "relaxation": ("Relaxation after a kick, P = 40, sigma_yx = -12 (Fig. 5)",
                   "From the same jammed state, a small kick relaxes back to jammed quickly; a larger one goes "
                   "to flow much more slowly."),
    "shear_vs_delta": ("Fluid and static shear stress, P = 30 (Fig. 6)",
                       "At large delta the fluid part dominates; as rho -> 1 it vanishes and the total equals the "
                       "static part; q(rho) = (1 - rho)^2.5 splits the total accordingly."),
    "q_thin": ("Stress ratios vs rho, thin layer (Fig. 7)",
               "sigma^f_yx/sigma_yx and sigma^f_xy/sigma_xy collapse onto q = (1 - rho)^2.5; the normal ratios "
               "follow q_x = (1 - rho)^1.9 and q_y = (1 - rho^1.2)^1.9."),
    "diagonal_stress": ("Normal stresses, P = 30 (Fig. 8)",
                        "The fluid parts of sigma_xx and sigma_yy are nearly equal; their difference is in the "
                        "solid part."),
    "viscosity_thin": ("Stress vs strain rate, thin layer (Fig. 9)",
                       "-sigma^f_yx ~ 12 gamma_dot at small gamma_dot for P = 20, 30, 40; scaled by the kinetic "
                       "viscosity (G_L) the curves collapse onto gamma_dot; the full stress stays finite as "
                       "gamma_dot -> 0."),
    "gnu_thin": ("Correlation function G(nu), thin layer (Fig. 10)",
                 "G follows Carnahan-Starling below nu ~ 0.67, the free-volume form at high nu, and Luding's "
                 "interpolation overall."),
    "temperature": ("Temperature vs strain rate (Fig. 11)",
                    "Consistent with Savage's T^1/2 = A gamma_dot, small deviations at small gamma_dot."),
    "deep_profiles": ("Deep-layer profiles (Fig. 13)",
                      "nu near random close packing except a thin top layer (most for P10V50); u decays roughly "
                      "exponentially with depth; rho goes from fluid at the top to solid below, saturating "
                      "slightly below 1; the interface widens with P."),
    "deep_stress": ("Stress profiles of P20F10 (Fig. 14)",
                    "sigma_yx is constant across the layer; sigma_xx fluctuates strongly, mostly in its static "
                    "part."),
    "q_deep": ("Stress ratios vs rho, deep layer (Fig. 15)",
               "The same q = (1 - rho)^2.5 holds; sigma_xx ~ sigma_yy, both described by q_y."),
    "deep_rates": ("Fluid and Reynolds shear stress vs local strain rate (Fig. 16)",
                   "mu_f ~ 12 at small gamma_dot, shear thinning above; the Reynolds stress follows Bagnold's "
                   "gamma_dot^2."),
    "deep_viscosity": ("Full and fluid viscosity (Fig. 17)",
                       "The full viscosity diverges as nu -> nu_c and rho -> 1; mu_f stays near 12."),
    "gnu_deep": ("Correlation function G(nu), deep layer (Fig. 18)",
                 "Agrees with the kinetic-theory forms as in the thin layer."),
    "continuum_profiles": ("Continuum theory vs MD (Fig. 19)",
                           "With D = 1, 1, 5, 10 for P10V5, P10V50, P50V5, P50V50 the continuum rho and u match "
                           "MD; u is worse near the top for the low-pressure runs."),
}

#: the decisions and deviations docs/physics.md requires the report to state
DECISIONS = (
    ("Tangential velocity", "The paper's expression for v_t has n where t belongs; we use "
     "v_t = (v_i - v_j).t + R_i w_i + R_j w_j (docs/physics.md section 2)."),
    ("Deep-layer restitution", "Table 1 prints gamma_n = 16.7 together with e = 0.82, but gamma_n = 16.7 gives "
     "e = 0.92 at m_e = 1/2 (e = 0.82 needs gamma_n ~ 39.8). By default the deep material is configured by "
     "e = 0.82 (gamma_n derived), since e also enters the kinetic-theory checks (docs/physics.md section 3)."),
    ("Force-driven runs", "Table 1's force column F_t/(P_e L_x) is ambiguous; in steady state the plate's force "
     "balance gives -sigma_yx = F_t/L_x, and Table 1 lists -sigma_yx = 20 for both force-driven runs, so they "
     "are driven with F_t = 20 L_x (docs/physics.md section 5)."),
    ("Normal-force clamp", "F_n is clamped at 0 (no attraction at the end of a collision); the clamp is an option "
     "so its effect can be measured."),
    ("Shear stress axis", "The hysteresis and the thin-layer figures use the applied F/L_x (as the paper does) "
     "for sigma; fits may use the measured layer stress."),
    ("Deep-layer stress", "Table 1's -sigma_yx is the better determined of two readings of the same stress: the "
     "top plate's x force averaged over every step of the window, and the bed average of sigma_yx(y) (force "
     "balance makes sigma_yx uniform in y in a steady state). Both are in the reduced file with their "
     "difference in combined standard errors; the continuum solve uses the same value (docs/deep-layer.md)."),
    ("Steady deep runs", "A deep run is steady only when the two halves of its last transient window and of its "
     "averaging window agree, within errors from each observable's own correlation time, in plate stress, "
     "plate height, mean bed velocity, fluid-layer thickness and interface height (and plate velocity for a "
     "force drive), each at the resolution that matters to the claims (a bin for positions, a quarter grain "
     "for the plate, 1-2 % for stresses and velocities), and when the bed is in force balance: the momentum "
     "it takes up (the sum of both plates' averaged x forces) is zero within its error over each window, "
     "and the plate and bed readings of sigma_yx agree within the same tolerance. A claim that rests on a "
     "run that is not steady is not judged."),
    ("The diffusion constant D", "D is fitted to rho_MD / rho_inf (the MD order parameter saturates near 0.95 at "
     "depth, the model's solid at 1), scanned on a log grid first; a best D next to the value where the model's "
     "fluid layer vanishes, or at a bound, is reported as undetermined. The rho-only fit gives D_fit; the spread "
     "of the u-only and rho+u fits about it is its systematic error. D sets the width of the model's "
     "interface: our MD interfaces (and an independent LAMMPS run of P10V5, 10.7 d) are about 2.5 times "
     "wider than D = 1 makes them, so our D exceeds the paper's (docs/deep-layer.md)."),
)

#: how the verdict is defined (shown above the claims table)
VERDICT_RULE = (
    "A claim agrees when |ours - paper| <= tolerance + 2 x (our standard error) and 2 standard errors do not "
    "exceed the tolerance; it disagrees when |ours - paper| exceeds tolerance + 2 se; it is inconclusive when 2 se "
    "exceed the tolerance without a disagreement (too uncertain to tell the paper's value from one a tolerance "
    "away: the row says how much more averaging would settle it). A bound claim (tolerance '>= p' or '<= p') "
    "agrees when ours is on the stated side by at least 2 se, disagrees when it is on the other side by more "
    "than 2 se, and is inconclusive in between. A claim without a judged number (not computed in this preset, "
    "a run marked not steady, or qualitative in the paper) is 'not-run', never 'agree'. Tolerances are ours: "
    "about the run-to-run spread the paper itself mentions (e.g. 1 in sigma_1), 0.3 in exponents, 15 % in "
    "Table 1 stresses, a factor 1.5 in D. A threshold read off a ramp (sigma_1, sigma_2 and the jumps at yield) "
    "depends on the protocol and the realisation: its row states the protocol and the spread over seeds the "
    "study measured for that protocol, and its uncertainty is that of one realisation, sqrt(se^2 + sd_seeds^2)."
)
