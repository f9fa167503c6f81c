"""Physical parameters of the model, with the paper's values as defaults.

Reduced units: small-disc diameter d = 1, small-disc mass m = 1, k_n = 1; time in
sqrt(m/k_n), force in k_n d (``docs/model.md``).
"""

from dataclasses import asdict, dataclass

import numpy as np

from .kernels.state import Law

D_SMALL = 1.0  #: small-disc diameter d [d]
SIZE_RATIO = 1.4  #: large/small diameter ratio [1]
#: production time step [sqrt(m/k_n)]: about half the stable limit of the paper's law, with
#: head-on restitution errors below 0.3 % (docs/model.md, "Time discretisation")
PRODUCTION_DT = 0.04


@dataclass(frozen=True)
class ContactLaw:
    """Contact and bond law (paper section 2).

    Attributes: ``k_n``, ``k_t`` spring constants [k_n]; ``eta_n``, ``eta_t`` dashpot
    coefficients [sqrt(m k_n)]; ``mu`` Coulomb friction coefficient [1]; ``F0_n``, ``F0_t``
    bond strengths in tension and shear [k_n d]; ``spring_only``: test eq. 1 on the spring
    forces alone instead of spring + dashpot (the paper's reading is the default);
    ``bond_dashpots``: intact bonds carry the dashpots ``eta_n, eta_t`` as contacts do
    (the default: the paper gives one set of coefficients) or springs alone.
    """

    k_n: float = 1.0
    k_t: float = 1.0
    eta_n: float = 1.0
    eta_t: float = 1.0
    mu: float = 0.3
    F0_n: float = 5.0e-3
    F0_t: float = 5.0e-3
    spring_only: bool = False
    bond_dashpots: bool = True

    def __post_init__(self):
        for name in ("k_n", "k_t", "eta_n", "eta_t", "mu", "F0_n", "F0_t"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"ContactLaw.{name} must be finite and >= 0, got {value}")
        if self.k_n <= 0 or self.F0_n <= 0 or self.F0_t <= 0:
            raise ValueError("ContactLaw: k_n, F0_n and F0_t must be > 0")

    def as_dict(self):
        return asdict(self)

    def kernel_law(self):
        """The law as the kernels take it, ``kernels.state.Law`` (one layout, read by
        field name): the thresholds inverted, the bond dashpots the contact's or zero
        (``bond_dashpots``), ``spring_only`` as 0 or 1."""
        bond = 1.0 if self.bond_dashpots else 0.0
        return Law(k_n=float(self.k_n), k_t=float(self.k_t), eta_n=float(self.eta_n),
                   eta_t=float(self.eta_t), mu=float(self.mu), inv_F0_n=1.0 / self.F0_n,
                   inv_F0_t=1.0 / self.F0_t, eta_n_bond=float(self.eta_n) * bond,
                   eta_t_bond=float(self.eta_t) * bond, spring_only=int(self.spring_only))

    def restitution(self, m_i, m_j):
        """Analytic normal restitution coefficient of a head-on contact between discs of
        masses ``m_i``, ``m_j`` [m]: ``exp(-pi eta / sqrt(4 m_eff k - eta^2))`` with the
        reduced mass ``m_eff`` (paper eq. 2 for two small discs: exp(-pi))."""
        m_eff = m_i * m_j / (m_i + m_j)
        disc = 4.0 * m_eff * self.k_n - self.eta_n**2
        if disc <= 0:
            return 0.0
        return float(np.exp(-np.pi * self.eta_n / np.sqrt(disc)))

    def contact_duration(self, m_i, m_j):
        """Duration [sqrt(m/k_n)] of a head-on contact: pi / omega_d."""
        m_eff = m_i * m_j / (m_i + m_j)
        omega2 = self.k_n / m_eff - (self.eta_n / (2 * m_eff)) ** 2
        return float(np.pi / np.sqrt(omega2)) if omega2 > 0 else float("inf")


def disc_mass(d):
    """Mass of a disc of diameter ``d`` [d], proportional to its area: m = d^2 [m]."""
    return np.asarray(d, dtype=np.float64) ** 2


def disc_inertia(m, d):
    """Moment of inertia of a uniform disc, I = m d^2 / 8 [m d^2]."""
    return np.asarray(m, dtype=np.float64) * np.asarray(d, dtype=np.float64) ** 2 / 8.0


def stable_dt_limit(law: ContactLaw):
    """Largest stable time step [sqrt(m/k_n)] of the engine's scheme for ``law``.

    The binding modes are those of a small disc (m = 1, d = 1) with the largest possible
    number of bonded neighbours, z = 6 (the scheme is in ``kernels/forces.py``):

    * spring: velocity Verlet needs ``omega dt < 2``, ``omega^2 = 2 z k_n / m``
      (both discs of each pair move), so ``dt < 2 / sqrt(12 k_n)``;
    * normal dashpot, fed the predicted velocity: a disc moving against z neighbours
      decays at ``g = z eta_n / m`` and the predictor needs ``g dt < 1``:
      ``dt < 1 / (6 eta_n)``;
    * spin mode of the tangential dashpot, fed the mid-step spin: rate
      ``4 z eta_t`` needs rate * dt < 2, so ``dt < 1 / (12 eta_t)``.

    With the paper's law (all 1) the spin mode binds: dt < 0.083.
    """
    limits = [2.0 / np.sqrt(12.0 * law.k_n),
              2.0 / np.sqrt(12.0 * law.k_t) if law.k_t > 0 else np.inf]
    if law.eta_n > 0:
        limits.append(1.0 / (6.0 * law.eta_n))
    if law.eta_t > 0:
        limits.append(1.0 / (12.0 * law.eta_t))
    return float(min(limits))


def check_time_step(dt, law: ContactLaw):
    """Raise ``ValueError`` unless ``0 < dt < stable_dt_limit(law)`` [sqrt(m/k_n)]: beyond
    the limit the scheme is unstable, and a run would print numbers that mean nothing."""
    limit = stable_dt_limit(law)
    if not (np.isfinite(dt) and 0 < dt < limit):
        raise ValueError(f"time step dt = {dt:g} must lie in (0, {limit:.4g}) sqrt(m/k_n), "
                         "the engine's stable limit for this law (crush.params.stable_dt_limit)")
