"""Box changes of a Lees-Edwards box: rigid rescaling by fragment and a Berendsen-type
pressure control (docs/model.md, section 7).

A box change moves every fragment (connected component of intact bonds; a disc without
bonds is its own fragment) rigidly with its centre of mass, which is scaled with the box:
the bonds inside a fragment are never strained by the box, only by the forces. A disc that
the move takes across the sheared boundary (y = 0 or L_y) is wrapped as the integrator
wraps it: x shifted by the image offset, v_x by the velocity jump.

Pressure control follows the measured normal stress: every ``every`` steps the box strain
rate is ``(1/L) dL/dt = (P_meas - P_target) / (K tau_p)``, capped at ``rate_max``, with
``K`` a stiffness scale of the packing (``shear.barostat_modulus``; the pressure relaxes
over ``tau_p`` times the ratio of K to the packing's response dP/d(ln A), docs/model.md
section 7) and ``P_meas`` (``measured_pressure``) from the pressure tensor of
``observables.stress_tensor``: P_yy with only L_y moving (plane shear at constant normal
stress, as in da Cruz et al., PRE 72, 021309, 2005, and LAMMPS ``fix press/berendsen`` on
y), or (P_xx + P_yy)/2 with both sides scaled (isotropic, the setup).
"""

from dataclasses import dataclass

import numpy as np

from .kernels.fragments import label_fragments
from .kernels.geometry import JUMP, LX, LY, OFFSET, min_image_array
from .observables import stress_tensor

#: how the box follows the pressure: only L_y on P_yy, or both sides on (P_xx + P_yy)/2
COMPONENTS = ("yy", "isotropic")


class FragmentLabels:
    """Fragment labels of a simulation's intact bonds, recomputed only for another
    simulation or when a bond has broken since the last call (bonds only break, so the
    count tells)."""

    def __init__(self):
        self._key = None
        self._labels = None

    def __call__(self, sim):
        key = (id(sim), sim.pairs.n_intact())
        if key != self._key:
            bi, bj, _ = sim.pairs.bonds()
            self._labels, _ = label_fragments(sim.discs.n, bi, bj)
            self._key = key
        return self._labels


def _fragment_frames(sim, labels):
    """Each fragment (``labels``) unwrapped around its first disc: the discs' positions
    ``ux, uy`` [d] in that frame, the image of each stored position in it (``uy = y +
    image L_y``), and the fragment's centre of mass ``cx, cy`` [d] per disc."""
    s, box = sim.discs, sim.box
    n_frag = int(labels.max()) + 1
    first = np.zeros(n_frag, np.int64)
    first[labels[::-1]] = np.arange(labels.size)[::-1]
    ref = first[labels]
    dx, dy = min_image_array(s.x - s.x[ref], s.y - s.y[ref], box)
    ux, uy = s.x[ref] + dx, s.y[ref] + dy
    image = np.round((uy - s.y) / box[LY])
    mass = np.bincount(labels, weights=s.m, minlength=n_frag)
    cx = (np.bincount(labels, weights=s.m * ux, minlength=n_frag) / mass)[labels]
    cy = (np.bincount(labels, weights=s.m * uy, minlength=n_frag) / mass)[labels]
    return ux, uy, image, cx, cy


def accelerate_profile(sim, labels, d_rate):
    """Raise the streaming profile by ``d_rate`` [sqrt(k_n/m)]: every fragment
    (``labels``) gains, rigidly, the x velocity ``d_rate (y_c - L_y/2)`` of the profile
    at its centre of mass y_c, and the box's velocity jump gains ``d_rate L_y``. A disc
    on the far side of the sheared boundary from its fragment's centre takes the centre's
    image next to it, so the fragment stays rigid across the boundary."""
    box = sim.box
    _, _, image, _, cy = _fragment_frames(sim, labels)
    sim.discs.vx += d_rate * (cy - image * box[LY] - 0.5 * box[LY])
    box[JUMP] += d_rate * box[LY]


def rescale_box(sim, labels, lx_new, ly_new, rate=0.0):
    """Change ``sim``'s Lees-Edwards box to ``lx_new x ly_new`` [d], moving each fragment
    (``labels``) rigidly with its scaled centre of mass (module docstring); the velocity
    jump becomes ``rate ly_new`` [d sqrt(k_n/m)], the image offset is kept. A fragment's
    discs keep their velocities relative to each other (the jump counted for a fragment
    across the sheared boundary), and those in the image of its centre of mass keep
    theirs: a disc on the far side of the boundary from its fragment's centre changes v_x
    by the change of the jump. The neighbour list is kept: the engine rebuilds it once a
    disc has moved half its skin since the last build, and the moves count in that test."""
    s, box = sim.discs, sim.box
    if not (lx_new > 0 and ly_new > 0):
        raise ValueError(f"box sides must be > 0, got {lx_new} x {ly_new}")
    lx, ly, offset = box[LX], box[LY], box[OFFSET]
    ux, uy, image, cx, cy = _fragment_frames(sim, labels)
    # move each fragment to the image of the box that holds its centre of mass, whose
    # coordinates and velocities are the ones the box scales
    centre = np.floor(cy / ly)
    ux, uy, cx, cy = ux - centre * offset, uy - centre * ly, cx - centre * offset, cy - centre * ly
    vx = s.vx + (image - centre) * box[JUMP]
    ux = ux + (lx_new / lx - 1.0) * (cx - np.floor(cx / lx) * lx)
    uy = uy + (ly_new / ly - 1.0) * cy
    box[LX], box[LY], box[JUMP] = lx_new, ly_new, rate * ly_new
    wrap = np.floor(uy / ly_new)
    s.y[:] = uy - wrap * ly_new
    x = ux - wrap * offset
    s.x[:] = x - np.floor(x / lx_new) * lx_new
    s.vx[:] = vx - wrap * box[JUMP]


def measured_pressure(sim, component, rate=0.0):
    """The pressure a barostat of ``component`` controls, now [k_n]: P_yy (``"yy"``) or
    (P_xx + P_yy)/2 (``"isotropic"``), kinetic part relative to the streaming profile of
    ``rate`` [sqrt(k_n/m)] in ``sim``'s box."""
    box = sim.box
    p = stress_tensor(sim, box[LX] * box[LY], rate, box[LY] / 2)
    return p[1, 1] if component == "yy" else 0.5 * (p[0, 0] + p[1, 1])


def box_strain_rate(P, P_target, modulus, tau, rate_max):
    """Berendsen box strain rate (1/L) dL/dt [sqrt(k_n/m)] for the measured pressure ``P``
    and its target ``P_target`` [k_n], stiffness scale ``modulus`` [k_n], relaxation time
    ``tau`` [sqrt(m/k_n)], capped at +-``rate_max``: the box grows while the pressure
    is above its target."""
    return float(np.clip((P - P_target) / (modulus * tau), -rate_max, rate_max))


@dataclass
class Barostat:
    """Pressure control of a Lees-Edwards box (module docstring).

    ``P_target`` [k_n]; ``tau`` [sqrt(m/k_n)]; ``rate_max`` [sqrt(k_n/m)]: largest box
    strain rate; ``component``: ``"yy"`` or ``"isotropic"``; ``every``: steps between
    two updates; ``modulus`` [k_n]: the stiffness scale K."""

    P_target: float
    tau: float
    rate_max: float
    modulus: float
    every: int
    component: str = "yy"

    def __post_init__(self):
        if not self.P_target > 0:
            raise ValueError(f"target pressure must be > 0 k_n, got {self.P_target}")
        if not self.tau > 0:
            raise ValueError(f"barostat relaxation time must be > 0, got {self.tau}")
        if not self.rate_max > 0:
            raise ValueError(f"largest box strain rate must be > 0, got {self.rate_max}")
        if self.component not in COMPONENTS:
            raise ValueError(f"barostat component must be one of {COMPONENTS}, "
                             f"got {self.component!r}")
        if not self.modulus > 0:
            raise ValueError(f"barostat modulus must be > 0 k_n, got {self.modulus}")
        if self.every < 1:
            raise ValueError(f"barostat interval must be >= 1 step, got {self.every}")
        self.labels = FragmentLabels()

    @classmethod
    def for_run(cls, P_target, tau, rate_max, modulus, dt, component="yy", updates_per_tau=50):
        """A barostat updated ``updates_per_tau`` times per relaxation time (at least once
        per step) for the time step ``dt``."""
        every = max(1, int(round(tau / (updates_per_tau * dt))))
        return cls(float(P_target), float(tau), float(rate_max), float(modulus), every,
                   component)

    def update(self, sim, rate=0.0):
        """Move the box by one update interval toward the target; returns the pressure
        measured before the move [k_n]."""
        P = measured_pressure(sim, self.component, rate)
        eps = box_strain_rate(P, self.P_target, self.modulus, self.tau, self.rate_max)
        scale = 1.0 + eps * self.every * sim.dt
        lx = sim.box[LX] * (scale if self.component == "isotropic" else 1.0)
        rescale_box(sim, self.labels(sim), lx, sim.box[LY] * scale, rate)
        return P
