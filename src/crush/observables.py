"""The observables, one place each: the pressure tensor and the elastic energies of a
simulation's state, the kinetic energy relative to a shear profile, fragment statistics
(sizes; masses, moments and the shattering degree of a collision's fragments; the
largest piece left of each body), the macroscopic restitution coefficients of a
collision, and the block average with its error. Units are reduced (d = m = k_n = 1);
each function states its own.
"""

import numpy as np

from .engine import pair_indices
from .kernels.forces import INTACT, spring_energies
from .kernels.fragments import mean_fragment_sizes
from .kernels.geometry import KIND, LEES_EDWARDS, min_image_array
from .stats import BLOCKS


def elastic_state(sim, group=None):
    """Elastic energy and contact census of the current state.

    Returns a dict: ``bond_energy`` and ``contact_energy`` [k_n d^2] (normal and tangential
    springs, ``kernels.forces.spring_energy``: ``k_n (L0 - r)^2 / 2 + k_t xi^2 / 2`` per
    intact bond, ``k_n delta^2 / 2 + k_t xi^2 / 2`` per touching unbonded pair), ``n_bond``,
    ``contacts_between_bodies`` (touching unbonded pairs whose discs belong to different
    bodies) and, if ``group`` is given (an int per disc, -1 for none),
    ``contacts_between_groups`` (touching unbonded pairs whose discs lie in two different
    groups, e.g. the bodies' largest fragments: see ``largest_fragment_groups``).
    """
    p, s, law = sim.pairs, sim.discs, sim.law
    i, j = pair_indices(p), p.pair_j
    dx, dy = s.x[i] - s.x[j], s.y[i] - s.y[j]
    if sim.box[KIND] == LEES_EDWARDS:
        dx, dy = min_image_array(dx, dy, sim.box)
    r = np.hypot(dx, dy)
    bonded = p.bond == INTACT
    delta = sim.rad[i] + sim.rad[j] - r
    touching = ~bonded & (delta > 0)
    energy = spring_energies(law.k_n, law.k_t, np.where(bonded, p.L0 - r, delta), p.xi)
    bond_e, contact_e = np.sum(energy[bonded]), np.sum(energy[touching])
    between = touching & (s.body[i] != s.body[j])
    out = {"bond_energy": float(bond_e), "contact_energy": float(contact_e),
           "n_bond": int(bonded.sum()), "contacts_between_bodies": int(between.sum())}
    if group is not None:
        gi, gj = group[i], group[j]
        out["contacts_between_groups"] = int(np.sum(touching & (gi >= 0) & (gj >= 0)
                                                    & (gi != gj)))
    return out


def stress_tensor(sim, area, shear_rate=0.0, y_mid=0.0):
    """Pressure tensor of the system [k_n] (2D stress: force per length), shape (2, 2):

    ``P_ab = (sum_i m_i u_ia u_ib + sum_pairs r_ij,a f_ij,b) / A``

    with ``u`` the velocity relative to the streaming profile ``v_x = shear_rate (y -
    y_mid)`` [d sqrt(k_n/m)], ``r_ij = r_i - r_j`` and ``f_ij`` the force on i from j
    (the virial of the last force evaluation, ``sim.virial``), ``A`` the area [d^2].
    Sign convention: compression is positive (``P = (P_xx + P_yy)/2 > 0`` for a confined
    granular system); under shear ``v_x = shear_rate y`` with shear_rate > 0, ``P_xy`` is
    negative and the shear stress is ``-P_xy``.
    """
    s = sim.discs
    ux = s.vx - shear_rate * (s.y - y_mid)
    uy = s.vy
    kin = np.array([[np.sum(s.m * ux * ux), np.sum(s.m * ux * uy)],
                    [np.sum(s.m * uy * ux), np.sum(s.m * uy * uy)]])
    return (kin + sim.virial.reshape(2, 2)) / area


def disc_stresses(sim, ux, uy):
    """Stress of every disc [k_n] (2D: force per length), shape (N, 2, 2), compression
    positive like ``stress_tensor``, and each disc's bond load [1]:

    ``P_i = (m_i u_i (x) u_i - sum_j b_ij (x) f_ij) / A_i``,   ``A_i = pi d_i^2 / 4``

    with ``u_i = (ux, uy)`` the disc's velocity relative to the motion it takes part in
    [d sqrt(k_n/m)] (the shear profile, or its body's centre of mass in a collision),
    ``b_ij`` the branch vector to the contact point and ``f_ij`` the force on i of the
    last force evaluation (``kernels.stress.disc_moments``, which also gives the load: the
    largest eq. 1 sum over the disc's intact bonds, 1 at breaking). The area-weighted sum
    over all discs is ``A_discs`` times the stress of the discs' material; over the
    whole box, ``sum_i A_i P_i = A stress_tensor``."""
    from .kernels.stress import disc_moments

    state = sim.kernel_state()
    moment = np.zeros((sim.discs.n, 4))
    load = np.zeros(sim.discs.n)
    disc_moments(state.discs, state.pairs, state.law, state.box, sim.dt, sim.kick_dt, moment,
                 load)
    m = sim.discs.m
    kin = np.stack([m * ux * ux, m * ux * uy, m * uy * ux, m * uy * uy], axis=1)
    area = disc_area(sim.discs.d)
    return ((kin - moment) / area[:, None]).reshape(-1, 2, 2), load


def disc_area(d):
    """Area of discs of diameter ``d`` [d^2]: pi d^2 / 4."""
    return 0.25 * np.pi * np.asarray(d, dtype=float) ** 2


def group_stresses(P, area, group, n_groups):
    """Stress [k_n] of each group of discs (``group``: an int per disc in [0,
    ``n_groups``), -1 for none), shape (n_groups, 2, 2): ``sum A_i P_i / sum A_i`` over
    its discs (the Love-Weber average over the discs' area); NaN for an empty group."""
    P = np.asarray(P, dtype=float).reshape(-1, 4)
    group = np.asarray(group)
    inside = group >= 0
    w = np.bincount(group[inside], weights=area[inside], minlength=n_groups)
    out = np.stack([np.bincount(group[inside], weights=area[inside] * P[inside, c],
                                minlength=n_groups) for c in range(4)], axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return (out / w[:, None]).reshape(-1, 2, 2)


def principal_stresses(P):
    """Of stress tensors ``P`` (..., 2, 2) [k_n], compression positive: ``(p, tau, s1,
    s2)``, the pressure (trace / 2), the largest shear stress and the principal stresses
    s1 >= s2 of the symmetric part (a disc's tensor is not symmetric while torques act on
    it)."""
    P = np.asarray(P, dtype=float)
    xx, yy = P[..., 0, 0], P[..., 1, 1]
    xy = 0.5 * (P[..., 0, 1] + P[..., 1, 0])
    p = 0.5 * (xx + yy)
    tau = np.sqrt((0.5 * (xx - yy)) ** 2 + xy**2)
    return p, tau, p + tau, p - tau


#: the stress of each particle's largest piece in a run's series: name, unit, long name
PIECE_STRESS = (
    ("piece_P", "k_n", "pressure (s1 + s2)/2 of the particle's largest piece (Love-Weber "
     "average over its discs' area; kinetic part relative to the motion it takes part in)"),
    ("piece_tau", "k_n", "largest shear stress (s1 - s2)/2 of the particle's largest piece"),
    ("piece_s1", "k_n", "larger principal stress of the particle's largest piece "
     "(compression positive)"),
    ("piece_s2", "k_n", "smaller principal stress of the particle's largest piece"),
    ("piece_load", "1", "largest eq. 1 load -F_n/F0_n + |F_t|/F0_t over the intact bonds of "
     "the particle's largest piece (1: breaking)"),
)


def piece_stresses(sim, ux, uy, group, n_groups):
    """The stress of every disc and of each particle's largest piece: ``(P_disc, pieces)``
    with ``P_disc`` (N, 2, 2) [k_n] (``disc_stresses``; ``ux, uy`` the velocities relative
    to the motion the discs take part in) and ``pieces`` a dict of ``PIECE_STRESS``'s
    names, one value per group (``group``: the particle of each disc in its particle's
    largest piece, -1 for the other discs; ``largest_fragment_groups``)."""
    P, load = disc_stresses(sim, ux, uy)
    p, tau, s1, s2 = principal_stresses(group_stresses(P, disc_area(sim.discs.d), group,
                                                       n_groups))
    inside = group >= 0
    top = np.zeros(n_groups)
    np.maximum.at(top, group[inside], load[inside])
    return P, {"piece_P": p, "piece_tau": tau, "piece_s1": s1, "piece_s2": s2,
               "piece_load": top}


def profile_kinetic_energy(discs, rate, y_mid):
    """Kinetic energy [k_n d^2] relative to the streaming profile ``v_x = rate (y -
    y_mid)``: translation relative to the profile plus all of the spin."""
    ux = discs.vx - rate * (discs.y - y_mid)
    return 0.5 * float(np.sum(discs.m * (ux**2 + discs.vy**2))
                       + np.sum(discs.inertia * discs.w**2))


def fragment_stats(labels, m):
    """``(<k>, <k>_m, sizes)`` of a fragment labelling: number mean and mass-weighted mean
    fragment size [discs] (``kernels.fragments.mean_fragment_sizes``) and the sizes."""
    sizes = np.bincount(labels)
    k_mean, k_mass = mean_fragment_sizes(sizes, np.bincount(labels, weights=m))
    return k_mean, k_mass, sizes


def bonded_mean_size(n_discs, n_fragments, n_unbonded):
    """``<k>`` of Fig. 6 [discs]: the number mean size over the fragments of the discs that
    had a bond at the start, ``(n_discs - n_unbonded) / (n_fragments - n_unbonded)``, where
    the ``n_unbonded`` never-bonded discs are fragments of their own from the start
    (docs/model.md section 7); NaN where no such fragment is left."""
    if n_fragments <= n_unbonded:
        return np.nan
    return (n_discs - n_unbonded) / (n_fragments - n_unbonded)


#: fragment-mass bins [m]: edges 10^(k/5 - 1/10), five per decade from just below one
#: small disc (m = 1) upwards, the same for every run so that runs pool bin by bin
MASS_BINS_PER_DECADE = 5


def mass_bin_edges(m_max):
    """Edges [m] of the fragment-mass bins up to at least ``m_max`` [m]."""
    k = int(np.ceil((np.log10(m_max) + 0.1) * MASS_BINS_PER_DECADE)) + 1
    return 10.0 ** (np.arange(k + 1) / MASS_BINS_PER_DECADE - 0.1)


def fragments_by_body(labels, m, body):
    """The fragments of each body of a collision: for every fragment (a connected
    component of intact bonds; bonds never join two bodies, so each fragment is in one),
    its mass [m], number of discs, body and whether it is its body's largest. Returns
    ``(mass, size, body, largest)`` arrays over fragments, in label order."""
    mass = np.bincount(labels, weights=m)
    size = np.bincount(labels)
    first = np.zeros(mass.size, np.int64)
    first[labels[::-1]] = np.arange(labels.size)[::-1]  # a disc of each fragment
    frag_body = np.asarray(body)[first]
    largest = np.zeros(mass.size, bool)
    for k in np.unique(frag_body):
        mine = np.flatnonzero(frag_body == k)
        largest[mine[np.argmax(mass[mine])]] = True
    return mass, size, frag_body, largest


def largest_piece_by_body(labels, m, body):
    """Mass fraction [1] of each body's largest fragment (1 for a body still whole, 1/N_k
    for one ground to single discs), one value per body in body order; ``labels`` the
    fragment of each disc, ``m`` its mass [m], ``body`` the body it was built into."""
    mass, _, frag_body, largest = fragments_by_body(labels, m, body)
    body_mass = np.bincount(body, weights=m)
    out = np.zeros(body_mass.size)
    out[frag_body[largest]] = mass[largest] / body_mass[frag_body[largest]]
    return out


def fragment_moments(mass, size, frag_body, largest, body_mass):
    """Fragment statistics of a collision, each the mean over the bodies of the body's
    value (``body_mass[k]`` its mass [m]; masses as fractions of it):

    * ``largest_fraction`` and ``second_fraction``: the largest and second-largest
      fragment's mass fraction (0 if there is only one);
    * ``M2``: the second moment of the fragment masses without the largest,
      ``sum_{f != largest} (m_f / M)^2`` [1]: zero for a whole body and for dust, largest
      where big pieces break off, which marks the fragmentation transition (Kun &
      Herrmann, Phys. Rev. E 59, 2623, 1999);
    * ``shattering``: the mass fraction of single discs (fragments of one constituent).
    """
    out = {"largest_fraction": [], "second_fraction": [], "M2": [], "shattering": []}
    for k, total in enumerate(body_mass):
        mine = frag_body == k
        frac = np.sort(mass[mine] / total)[::-1]
        out["largest_fraction"].append(frac[0])
        out["second_fraction"].append(frac[1] if frac.size > 1 else 0.0)
        rest = mass[mine & ~largest] / total
        out["M2"].append(float(np.sum(rest**2)))
        out["shattering"].append(float(np.sum(mass[mine & (size == 1)]) / total))
    return {k: float(np.mean(v)) for k, v in out.items()}


def largest_fragment_groups(labels, m, body):
    """The group of each disc for the contact census of a collision: its body's index if
    the disc lies in its body's largest fragment, -1 otherwise (debris, and the factory's
    never-bonded discs, which are fragments of one disc). ``labels`` the fragment of each
    disc, ``m`` its mass [m], ``body`` the body it was built into."""
    _, _, frag_body, largest = fragments_by_body(labels, m, body)
    group = np.full(labels.size, -1, np.int32)
    keep = largest[labels]
    group[keep] = frag_body[labels[keep]]
    return group


def group_com(x, y, vx, vy, m, group, n_groups=2):
    """Centres of mass [d] and their velocities [d sqrt(k_n/m)] of groups 0 .. n_groups-1
    (``group`` an int per disc, -1 for none): two arrays of shape (n_groups, 2)."""
    out_x, out_v = np.zeros((n_groups, 2)), np.zeros((n_groups, 2))
    for k in range(n_groups):
        sel = group == k
        mk = m[sel]
        out_x[k] = np.sum(mk * x[sel]) / mk.sum(), np.sum(mk * y[sel]) / mk.sum()
        out_v[k] = np.sum(mk * vx[sel]) / mk.sum(), np.sum(mk * vy[sel]) / mk.sum()
    return out_x, out_v


#: how a collision ended: its largest fragments apart for the window and moving apart;
#: resting on each other with a steady relative normal velocity over the window; or
#: neither by t_max
SEPARATED, SETTLED, T_MAX = "separated", "settled", "t_max"
#: why e and e~ are NaN for a run that reached t_max
NOT_ENDED = "neither separated nor settled by t_max: no end t_c"


def normal_velocity(rel_x, rel_v):
    """Relative velocity along the line of centres, ``V.n`` with ``n = rel_x / |rel_x|``
    [d sqrt(k_n/m)], per sample (positive when the centres move apart); ``rel_x`` and
    ``rel_v`` arrays (samples, 2): A's centre of mass less B's, and its velocity."""
    return np.sum(rel_x * rel_v, axis=1) / np.linalg.norm(rel_x, axis=1)


def end_state(time, touching, v_n, n_bond, window, tol_v):
    """How a collision that has begun stands at its last sample: ``SEPARATED``,
    ``SETTLED`` or "" (not ended). Arrays over samples: ``time`` [sqrt(m/k_n)],
    ``touching`` the contacts between the bodies' largest fragments, ``v_n`` their
    relative normal velocity (``normal_velocity``) [d sqrt(k_n/m)], ``n_bond``.

    It has ended if over the last ``window`` [sqrt(m/k_n)] no bond broke and either the
    largest fragments did not touch and now move apart (separated), or ``v_n`` stayed
    within ``tol_v`` [d sqrt(k_n/m)] of its mean and the fragments touch now or are at
    rest along n (``|v_n| <= tol_v``: resting on each other through a layer of debris)
    (settled). A gap that has not lasted the window, or across which the fragments still
    approach, ends nothing: they meet again. Fewer than ``window`` of samples: not ended."""
    t = time[-1]
    if t - time[0] < window:
        return ""
    k = int(np.searchsorted(time, t - window, side="left"))
    if n_bond[max(k - 1, 0)] != n_bond[-1]:
        return ""
    if not np.any(touching[k:]) and v_n[-1] > 0:
        return SEPARATED
    steady = np.max(np.abs(v_n[k:] - np.mean(v_n[k:]))) <= tol_v
    if steady and (touching[-1] > 0 or abs(v_n[-1]) <= tol_v):
        return SETTLED
    return ""


def collision_end(time, touching, v_n, n_bond, window, tol_v):
    """The first sample at which a collision has ended (``end_state``) and how:
    ``(index, reason)``, or ``(last index, T_MAX)`` if it never ended. The collision
    begins at the first contact of the largest fragments; before that nothing ends it
    (``(last index, T_MAX)`` if they never touched)."""
    start = np.flatnonzero(touching > 0)
    if start.size:
        for k in range(start[0] + 1, time.size):
            reason = end_state(time[start[0]:k + 1], touching[start[0]:k + 1],
                               v_n[start[0]:k + 1], n_bond[start[0]:k + 1], window, tol_v)
            if reason:
                return k, reason
    return time.size - 1, T_MAX


def restitution(time, touching, com_x, com_v, end_reason):
    """``(e, e~, V_n, t_start, t_end, note)`` of a collision (see ``crush.collision``)
    from its time series up to its end: ``touching`` the contacts between the bodies'
    largest fragments, ``com_x`` and ``com_v`` (samples, body, xy) their centres of mass
    and velocities, ``end_reason`` how the run ended (its last sample is the end).

    All NaN if the largest fragments never touched; e, e~ and t_end NaN if the run
    reached t_max without ending. ``note`` says why a value is NaN ("" if none is)."""
    first = np.flatnonzero(touching > 0)
    if first.size == 0:
        return (np.nan,) * 5 + ("bodies never touched",)
    k0 = first[0]
    rel_x = com_x[:, 0] - com_x[:, 1]
    rel_v = com_v[:, 0] - com_v[:, 1]
    n0 = rel_x[k0] / np.linalg.norm(rel_x[k0])
    v0n = rel_v[0] @ n0  # free flight before contact: V(0) is the initial velocity
    if end_reason == T_MAX:
        return np.nan, np.nan, float(-v0n), float(time[k0]), np.nan, NOT_ENDED
    n1 = rel_x[-1] / np.linalg.norm(rel_x[-1])
    return (float(-(rel_v[-1] @ n0) / v0n), float(-(rel_v[-1] @ n1) / v0n), float(-v0n),
            float(time[k0]), float(time[-1]), "")


def break_modes(normal, tangential):
    """How the bonds of a break log broke (eq. 1, ``docs/model.md``): ``normal`` the tensile
    term -F_n/F0_n and ``tangential`` the shear term |F_t|/F0_t of each break. Returns
    ``(n_breaks, tension_share)``, the share of breaks whose tensile term is the larger
    (NaN without breaks)."""
    normal, tangential = np.asarray(normal, float), np.asarray(tangential, float)
    if normal.shape != tangential.shape:
        raise ValueError("break_modes: one tensile and one shear term per break")
    n = normal.size
    return n, float(np.count_nonzero(normal >= tangential)) / n if n else float("nan")


def bursts(times, window):
    """Breaks grouped into bursts: in time order, a burst goes on while the next break
    follows the last within ``window`` (same units as ``times``). Returns ``(sizes,
    waits)``: breaks per burst, and the time from each burst's last break to the next
    burst's first."""
    if not window > 0:
        raise ValueError(f"bursts: window must be > 0, got {window}")
    t = np.sort(np.asarray(times, float))
    if t.size == 0:
        return np.zeros(0, np.int64), np.zeros(0)
    gaps = np.diff(t)
    split = np.flatnonzero(gaps > window)  # a burst ends after these breaks
    ends = np.append(split, t.size - 1)
    sizes = np.diff(np.concatenate([[-1], ends]))
    return sizes.astype(np.int64), gaps[split]


def block_mean(x, blocks=BLOCKS):
    """Mean of a time series and its standard error from ``blocks`` block means (the
    samples are correlated; blocks much longer than the correlation time are not)."""
    x = np.asarray(x, dtype=np.float64)
    if x.size < blocks:
        raise ValueError(f"block_mean: {blocks} blocks need at least {blocks} samples, "
                         f"got {x.size}")
    parts = np.array_split(x, blocks)
    means = np.array([p.mean() for p in parts if p.size])
    return float(x.mean()), float(means.std(ddof=1) / np.sqrt(means.size))


def window_mean(ds, name, lo, hi):
    """Block mean and error of ``ds[name]`` over lo <= strain <= hi."""
    s = ds.strain.values
    return block_mean(ds[name].values[(s >= lo) & (s <= hi)])


def sample_mean(pairs):
    """Mean of (value, error) pairs over independent samples, with the error of the mean
    of the per-sample means: their own errors combined, or their scatter if larger."""
    v, e = np.array(pairs, dtype=np.float64).T
    own = np.sqrt(np.sum(e**2)) / v.size
    scatter = np.std(v, ddof=1) / np.sqrt(v.size) if v.size > 1 else 0.0
    return float(v.mean()), float(max(own, scatter))
