"""Pair contact law, as small swappable pieces (Numba device functions).

The force kernel (``kernels.py``) and the plates use exactly these functions:
a normal piece ``normal_force`` and a tangential piece ``tangential_force``.
Hookean/Coulomb now; another law (e.g. Hertz) is a new pair of functions with
the same arguments, bound in :data:`NORMAL` / :data:`TANGENTIAL`.

Conventions (docs/physics.md section 2): n points from j to i, t = (n_y, -n_x);
v_n = (v_i - v_j).n, v_t = (v_i - v_j).t + R_i w_i + R_j w_j; force on i is
F_n n + F_t t, torque on i is R_i F_t and on j is R_j F_t.
"""

from grainflow._numba import jit

#: contact states stored per pair
NO_CONTACT, STUCK, SLIDING = 0, 1, 2


@jit
def hooke_normal(delta_n, v_n, m_e, k_n, gamma_n, clamp):
    """Hookean spring-dashpot normal force on i (positive = repulsive).

    delta_n: overlap (d); v_n: normal relative velocity; m_e: effective mass;
    F_n = k_n delta_n - 2 gamma_n m_e v_n, clamped at 0 when ``clamp``.
    """
    f = k_n * delta_n - 2.0 * gamma_n * m_e * v_n
    if clamp and f < 0.0:
        f = 0.0
    return f


@jit
def coulomb_tangential(delta_t, v_t, h, k_t, mu, f_n):
    """Cundall-Strack tangential spring with Coulomb limit.

    delta_t: stored tangential displacement; v_t: tangential relative velocity;
    h: time increment of the history (dt, or 0 to evaluate without advancing);
    returns (new delta_t, F_t, sliding).  Trial F_t = -k_t (delta_t + v_t h);
    if |F_t| > mu F_n it slides: F_t = -sign(delta_t) mu F_n and delta_t is reset
    to sign(delta_t) mu F_n / k_t (so F_t = -k_t delta_t always holds).
    """
    d = delta_t + v_t * h
    ft = -k_t * d
    limit = mu * f_n if f_n > 0.0 else 0.0
    # selects, not branches: whether a contact slides is unpredictable
    sliding = abs(ft) > limit
    ft_slide = -limit if d > 0.0 else limit
    d_slide = -ft_slide / k_t if k_t > 0.0 else 0.0
    return (d_slide if sliding else d), (ft_slide if sliding else ft), sliding


#: the pieces the kernels call (rebind here to swap the law)
normal_force = hooke_normal
tangential_force = coulomb_tangential
NORMAL = {"hooke": hooke_normal}
TANGENTIAL = {"coulomb": coulomb_tangential}
