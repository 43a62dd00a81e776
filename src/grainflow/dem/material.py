"""Contact material: Hookean spring-dashpot normal law with Coulomb friction.

Parameters follow docs/physics.md section 2: ``F_n = k_n delta_n - 2 gamma_n m_e v_n``
(clamped at 0 when ``clamp_fn``), tangential spring ``k_t = kt_over_kn k_n``
with Coulomb limit ``mu F_n``.  For a pair of effective mass ``m_e`` the
undamped-oscillator solution gives
``t_c = pi / sqrt(k_n/m_e - gamma_n^2)`` and ``e = exp(-gamma_n t_c)``.
"""

import math
from dataclasses import asdict, dataclass

#: effective mass of the mean pair (two grains of diameter 1, m = 1)
MEAN_PAIR_ME = 0.5
#: the engine refuses a dt above t_c / STEPS_PER_COLLISION of the lightest pair
#: (fewer steps per collision do not integrate the contact stably)
STEPS_PER_COLLISION = 10


@dataclass(frozen=True)
class Material:
    """Contact parameters (dimensionless, docs/physics.md units).

    k_n: normal stiffness (force per overlap); kt_over_kn: k_t / k_n;
    gamma_n: normal damping rate (1/time); mu: Coulomb friction coefficient;
    clamp_fn: clamp the normal force at 0 (no attraction at the end of a
    collision).  Construction refuses contacts overdamped for the mean pair.
    """

    k_n: float = 2e5
    kt_over_kn: float = 1.0 / 3.0
    gamma_n: float = 16.7
    mu: float = 0.5
    clamp_fn: bool = True

    def __post_init__(self):
        _check_positive("k_n", self.k_n)
        if not (math.isfinite(self.kt_over_kn) and self.kt_over_kn >= 0):
            raise ValueError(f"kt_over_kn = {self.kt_over_kn} out of range: allowed >= 0")
        if not (math.isfinite(self.gamma_n) and self.gamma_n >= 0):
            raise ValueError(f"gamma_n = {self.gamma_n} out of range: allowed >= 0")
        if not (math.isfinite(self.mu) and self.mu >= 0):
            raise ValueError(f"mu = {self.mu} out of range: allowed >= 0")
        if not isinstance(self.clamp_fn, (bool, int)):
            raise ValueError(f"clamp_fn = {self.clamp_fn!r} must be a bool")
        self.check_underdamped(MEAN_PAIR_ME)

    @property
    def k_t(self):
        """Tangential stiffness k_t = kt_over_kn * k_n."""
        return self.kt_over_kn * self.k_n

    def check_underdamped(self, m_e):
        """Raise ValueError if a pair of effective mass m_e is overdamped
        (gamma_n^2 >= k_n / m_e, no collision time)."""
        limit = self.k_n / m_e
        if self.gamma_n ** 2 >= limit:
            raise ValueError(
                f"gamma_n = {self.gamma_n} is overdamped for a pair of effective mass "
                f"m_e = {m_e}: gamma_n^2 = {self.gamma_n ** 2:.6g} >= k_n/m_e = {limit:.6g} "
                f"(allowed gamma_n < {math.sqrt(limit):.6g})")

    def collision_time(self, m_e=MEAN_PAIR_ME):
        """Duration of a head-on collision, t_c = pi / sqrt(k_n/m_e - gamma_n^2)."""
        _check_positive("m_e", m_e)
        self.check_underdamped(m_e)
        return math.pi / math.sqrt(self.k_n / m_e - self.gamma_n ** 2)

    def restitution(self, m_e=MEAN_PAIR_ME):
        """Normal restitution coefficient of the unclamped law, e = exp(-gamma_n t_c)."""
        return math.exp(-self.gamma_n * self.collision_time(m_e))

    @classmethod
    def from_restitution(cls, e, mu, k_n=2e5, kt_over_kn=1.0 / 3.0, m_e=MEAN_PAIR_ME,
                         clamp_fn=True):
        """Material whose pair of effective mass m_e has restitution e (0 < e <= 1):
        gamma_n^2 = ln(e)^2 (k_n/m_e) / (pi^2 + ln(e)^2)."""
        if not (math.isfinite(e) and 0 < e <= 1):
            raise ValueError(f"e = {e} out of range: allowed 0 < e <= 1")
        _check_positive("k_n", k_n)
        _check_positive("m_e", m_e)
        le = math.log(e)
        gamma_n = math.sqrt(le * le * (k_n / m_e) / (math.pi ** 2 + le * le))
        return cls(k_n=k_n, kt_over_kn=kt_over_kn, gamma_n=gamma_n, mu=mu, clamp_fn=bool(clamp_fn))

    def to_dict(self):
        """Plain-dict form (JSON-serialisable), accepted by :func:`material_from_config`."""
        return asdict(self)


_CONFIG_KEYS = {"mu", "e", "gamma_n", "k_n", "kt_over_kn", "clamp_fn"}


def material_from_config(cfg):
    """Material from a config dict ``{mu, e | gamma_n, k_n, kt_over_kn, clamp_fn}``.

    Exactly one of ``e`` (gamma_n derived for the mean pair, m_e = 1/2) and
    ``gamma_n`` must be given; unknown keys are an error.
    """
    if not isinstance(cfg, dict):
        raise ValueError(f"material config must be a dict, got {type(cfg).__name__}")
    unknown = set(cfg) - _CONFIG_KEYS
    if unknown:
        raise ValueError(f"material config has unknown keys {sorted(unknown)}: "
                         f"allowed {sorted(_CONFIG_KEYS)}")
    if "mu" not in cfg:
        raise ValueError("material config needs 'mu'")
    has_e, has_g = "e" in cfg, "gamma_n" in cfg
    if has_e == has_g:
        raise ValueError("material config needs exactly one of 'e' and 'gamma_n' "
                         f"(got e={cfg.get('e')!r}, gamma_n={cfg.get('gamma_n')!r})")
    common = {"k_n": float(cfg.get("k_n", 2e5)), "kt_over_kn": float(cfg.get("kt_over_kn", 1.0 / 3.0)),
              "clamp_fn": bool(cfg.get("clamp_fn", True))}
    if has_e:
        return Material.from_restitution(float(cfg["e"]), float(cfg["mu"]), **common)
    return Material(gamma_n=float(cfg["gamma_n"]), mu=float(cfg["mu"]), **common)


def max_time_step(material, m_e_min):
    """Largest dt the engine accepts for a layer whose lightest pair has effective
    mass ``m_e_min``: t_c / STEPS_PER_COLLISION of that pair (sqrt(d/g))."""
    return material.collision_time(m_e_min) / STEPS_PER_COLLISION


def check_time_step(material, dt, m_e_min, m_e_max):
    """The engine's stability limits: refuse contacts overdamped for the heaviest
    pair (effective mass ``m_e_max``) and a ``dt`` above :func:`max_time_step` of
    the lightest (``m_e_min``).  Returns t_c of the lightest pair."""
    material.check_underdamped(m_e_max)
    t_c = material.collision_time(m_e_min)
    if dt > t_c / STEPS_PER_COLLISION:
        raise ValueError(f"dt = {dt} too large: the shortest collision time is t_c = {t_c:.6g} "
                         f"(pair m_e = {m_e_min:.4g}); allowed dt <= t_c/{STEPS_PER_COLLISION} = "
                         f"{t_c / STEPS_PER_COLLISION:.6g}")
    return t_c


def _check_positive(name, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} = {value} out of range: allowed > 0 (finite)")
