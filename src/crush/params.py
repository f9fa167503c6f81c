"""Physical parameters of the model, with the paper's values as defaults (the schema's).

Reduced units: small-disc diameter d = 1, small-disc mass m = 1, k_n = 1; time in
sqrt(m/k_n), force in k_n d (``docs/model.md``).
"""

import math
from dataclasses import asdict, dataclass

import numpy as np

from .kernels.state import Law
from .schema import schema_default

D_SMALL = 1.0  #: small-disc diameter d [d]
SIZE_RATIO = 1.4  #: large/small diameter ratio [1]
#: production time step [sqrt(m/k_n)]: about half the stable limit of the paper's law, with
#: head-on restitution errors below 0.3 % (docs/model.md, "Time discretisation")
PRODUCTION_DT = 0.04


@dataclass(frozen=True)
class ContactLaw:
    """Contact and bond law (paper section 2), with the schema's defaults (the paper's
    values: ``config.schema.yaml``'s section ``physics``).

    Attributes: ``k_n``, ``k_t`` spring constants [k_n]; ``eta_n``, ``eta_t`` dashpot
    coefficients [sqrt(m k_n)]; ``mu`` Coulomb friction coefficient [1]; ``F0_n``, ``F0_t``
    bond strengths in tension and shear [k_n d]; ``spring_only``: test eq. 1 on the spring
    forces alone instead of spring + dashpot (the paper's reading is the default);
    ``bond_dashpots``: intact bonds carry the dashpots ``eta_n, eta_t`` as contacts do
    (the default: the paper gives one set of coefficients) or springs alone.
    """

    k_n: float = schema_default("physics", "k_n")
    k_t: float = schema_default("physics", "k_t")
    eta_n: float = schema_default("physics", "eta_n")
    eta_t: float = schema_default("physics", "eta_t")
    mu: float = schema_default("physics", "mu")
    F0_n: float = schema_default("physics", "F0_n")
    F0_t: float = schema_default("physics", "F0_t")
    spring_only: bool = schema_default("physics", "spring_only")
    bond_dashpots: bool = schema_default("physics", "bond_dashpots")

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


#: overlap [d] beyond which a run is a blow-up, unless the caller sets its own
OVERLAP_LIMIT = 0.1
#: largest displacement [d] of a disc in one step (a faster disc is a blow-up): the default
#: speed limit is ``STEP_LIMIT / dt``
STEP_LIMIT = 0.05


def head_on_max_overlap(law: ContactLaw, d1, d2, V):
    """Largest overlap [d] of a head-on contact of discs ``d1``, ``d2`` [d] at relative
    speed ``V`` [d sqrt(k_n/m)] under the linear spring-dashpot of ``law``, exactly:
    ``m_eff delta'' = -k_n delta - eta_n delta'`` from ``delta = 0``, ``delta' = V`` gives
    ``delta_max = (V / omega_0) exp(-zeta / s * atan(s / zeta))``, ``s = sqrt(1 - zeta^2)``,
    with ``omega_0 = sqrt(k_n / m_eff)`` and ``zeta = eta_n / (2 sqrt(m_eff k_n))``
    (overdamped, ``zeta > 1``: ``s = sqrt(zeta^2 - 1)`` and atanh for atan; critically
    damped: ``exp(-1)``). Oblique contacts press less: their normal speed is lower."""
    m = disc_mass([d1, d2])
    m_eff = float(m[0] * m[1] / (m[0] + m[1]))
    omega_0 = math.sqrt(law.k_n / m_eff)
    zeta = law.eta_n / (2.0 * math.sqrt(m_eff * law.k_n))
    if abs(zeta - 1.0) < 1e-9:
        decay = -1.0
    elif zeta < 1.0:
        s = math.sqrt(1.0 - zeta * zeta)
        decay = -zeta / s * math.atan2(s, zeta)
    else:
        s = math.sqrt(zeta * zeta - 1.0)
        decay = -zeta / s * math.atanh(s / zeta)
    return V / omega_0 * math.exp(decay)


def max_speed(law: ContactLaw, d1, d2, dt):
    """Largest relative speed [d sqrt(k_n/m)] at which a collision of discs ``d1``, ``d2``
    [d] with time step ``dt`` [sqrt(m/k_n)] means anything; beyond it the discs pass
    through each other and the observables describe a blow-up. The smaller of

    * the speed whose head-on overlap (``head_on_max_overlap``, the deepest of any impact
      angle) reaches the engine's blow-up overlap ``OVERLAP_LIMIT`` (0.1 d): with the
      paper's law 0.310 for two discs of d = 1 (0.322 V sqrt(m/k_n) deep), 0.250 for
      d = 1 and 1.4, 0.186 for two of d = 1.4;
    * ``STEP_LIMIT / dt``: a disc moving more than 0.05 d per step (1.25 at the production
      dt) crosses a contact in a few steps.
    """
    per_speed = head_on_max_overlap(law, d1, d2, 1.0)
    return min(OVERLAP_LIMIT / per_speed, STEP_LIMIT / dt)


def particle_max_speed(law: ContactLaw, dt):
    """The fastest collision of two particles [d sqrt(k_n/m)] the contact law resolves at
    ``dt``: that of two large discs (d = 1.4, the pair that overlaps deepest per unit
    speed) by ``max_speed`` (0.186 for the paper's law at dt = 0.04). A particle's discs
    meet at no more than the bodies' relative speed plus what the crushing adds, so a
    faster impact is no collision of this model (docs/model.md section 6)."""
    return max_speed(law, SIZE_RATIO * D_SMALL, SIZE_RATIO * D_SMALL, dt)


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
