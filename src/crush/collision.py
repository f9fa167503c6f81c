"""Two-body collision of crushable particles (paper section 3.1).

Particles A and B (bonded packings from the factory) start a small ``gap`` apart along x,
their centres of mass offset in y by the impact parameter ``b`` (in units of D), with
relative speed ``V`` along x in their centre-of-mass frame and no spin. The run records
time series (bond count, centres of mass and velocities of A and B by their original
constituents and of each body's largest fragment, contacts between the bodies and between
their largest fragments, energies), snapshots, the broken-bond log, and the derived
scalars:

* broken fraction ``(N_bond_ini - N_bond_fin) / N_bond_ini``;
* ``e = -V(t_c).n(0) / V(0).n(0)`` and ``e~ = -V(t_c).n(t_c) / V(0).n(0)`` (Saitoh et al.
  2010), V the relative velocity of the centres of mass of the bodies' largest fragments,
  n the unit vector from B's to A's, t = 0 the first contact between the largest
  fragments and t_c the end of the collision; both undefined (NaN, the reason in their
  ``comment``) if the run reached t_max without ending;
* ``V_n = -V(0).n(0)`` (positive on approach).

Contact between the bodies means contact between their largest fragments: debris and the
factory's never-bonded discs touching the other body do not hold a collision open. The
collision ends (``end_reason``, ``observables.end_state``) once, over the end window
``quiet``, no bond has broken and either the largest fragments have not touched and move
apart (``separated``) or their relative normal velocity stayed constant to ``settle_tol``
V while they touch or rest on each other through debris (``settled``), every snapshot
being taken; otherwise at ``t_max``
(``t_max``). The window and the tolerance are chosen in docs/model.md.
"""

import numpy as np

from .datasets import collision_dataset, snapshot_state
from .driver import drive
from .engine import Discs, Simulation, overlap_limit
from .kernels.fragments import label_fragments
from .observables import (
    PIECE_STRESS,
    T_MAX,
    disc_stresses,
    elastic_state,
    end_state,
    group_com,
    largest_fragment_groups,
    largest_piece_by_body,
    normal_velocity,
    piece_stresses,
)
from .packing import Packing
from .params import ContactLaw, disc_mass, particle_max_speed
from .schema import schema_default

#: tolerance [V] on the relative normal velocity of the largest fragments over the end
#: window for a contact to count as settled: e of a settled run is then known to +-0.02,
#: a tenth of the spread of e between samples at one speed
SETTLE_TOLERANCE = schema_default("collision", "settle_tolerance")


def _about_com(p: Packing):
    """Disc centres of ``p`` relative to its centre of mass [d], and the largest reach of
    a rim from it [d]."""
    m = disc_mass(p.d)
    x = p.x - np.sum(m * p.x) / m.sum()
    y = p.y - np.sum(m * p.y) / m.sum()
    return x, y, float(np.max(np.hypot(x, y) + p.d / 2))


def assemble(pa: Packing, bonds_a, pb: Packing, bonds_b, V, b, gap=2.0):
    """Discs and bonds of A (body 0, moving +x) and B (body 1, moving -x).

    ``b`` [D] the offset in y of the two centres of mass, ``V`` [d sqrt(k_n/m)], ``gap``
    [d] between the particles' rims along x (measured from the centres of mass).
    Returns ``(discs, (bi, bj, L0))``.
    """
    if not np.isfinite(V) or V <= 0:
        raise ValueError(f"relative speed V must be > 0, got {V}")
    if not 0 <= b < 1:
        raise ValueError(f"impact parameter b must lie in [0, 1) (units of D), got {b}")
    big_d = 0.5 * (pa.D + pb.D)
    xa, ya, ra = _about_com(pa)
    xb, yb, rb = _about_com(pb)
    sep = np.sqrt(max((ra + rb) ** 2 - (b * big_d) ** 2, 0.0)) + gap
    ma, mb = np.sum(disc_mass(pa.d)), np.sum(disc_mass(pb.d))
    na = pa.n
    x = np.concatenate([xa - sep * mb / (ma + mb), xb + sep * ma / (ma + mb)])
    y = np.concatenate([ya + 0.5 * b * big_d, yb - 0.5 * b * big_d])
    vx = np.concatenate([np.full(na, V * mb / (ma + mb)), np.full(pb.n, -V * ma / (ma + mb))])
    discs = Discs.make(x, y, np.concatenate([pa.d, pb.d]), vx=vx,
                       body=np.concatenate([np.zeros(na, np.int32), np.ones(pb.n, np.int32)]))
    bi = np.concatenate([bonds_a[0], bonds_b[0] + na])
    bj = np.concatenate([bonds_a[1], bonds_b[1] + na])
    return discs, (bi, bj, np.concatenate([bonds_a[2], bonds_b[2]]))


def run_times(D, V, t_max_D_over_V, quiet_D_over_V, quiet_min, snapshots_d_over_V=()):
    """The times [sqrt(m/k_n)] of a collision of particles of mean diameter ``D`` [d] at
    ``V`` [d sqrt(k_n/m)] from the configuration's units (t = x D/V, or x d/V with d = 1 for
    the snapshots): ``(t_max, quiet, snapshot_times)``; t_max reaches the last snapshot, the
    end window ``quiet`` is at least ``quiet_min``."""
    snapshot_times = [x / V for x in snapshots_d_over_V]
    t_max = max([t_max_D_over_V * D / V, *snapshot_times])
    return t_max, max(quiet_D_over_V * D / V, quiet_min), snapshot_times


def run_collision(pa, bonds_a, pb, bonds_b, V, b, law=ContactLaw(),
                  dt=schema_default("collision", "dt"), t_max=None,
                  sample_dt=schema_default("collision", "sample_dt"), snapshot_times=(),
                  quiet=None, settle_tol=SETTLE_TOLERANCE,
                  gap=schema_default("collision", "gap"), progress=None, restart=None,
                  checkpoint=None, checkpoint_every_s=600.0, at_end=None):
    """Collide A and B; return an ``xr.Dataset`` with the time series and scalars.

    ``t_max`` [sqrt(m/k_n)] (default ``run_times`` of the schema's collision section: 3
    D/V), ``sample_dt`` [sqrt(m/k_n)] cadence of the time series, ``snapshot_times``
    [sqrt(m/k_n)], ``quiet`` [sqrt(m/k_n)] the end window (default 0.1 D/V, at least 60,
    likewise), the other defaults the schema's; ``settle_tol`` [V] the tolerance on the
    relative normal velocity of a settled contact, ``progress``: a
    ``crush.progress.Progress`` or None.
    ``checkpoint``: called with the run's state (a dict of plain arrays and lists) at a
    sample every ``checkpoint_every_s`` seconds of wall time; ``restart``: such a state,
    from which the run goes on and ends bitwise as if it had not stopped (the other
    arguments must be the run's own: ``crush.io.run_checkpointed`` keys them).
    ``at_end(state)``: called with the state at the run's end, in the checkpoint's form;
    given as ``restart`` to a run with a larger ``t_max`` (the other arguments the same), it
    extends a run cut at its t_max to the bits of one run made to the larger t_max at once
    (a last sample off the sampling grid, taken because the run ended there, is left out of
    it). A run that ended by its end rule has nothing to extend: its end state is refused.
    """
    limit = particle_max_speed(law, dt)
    if not 0 < V <= limit:
        raise ValueError(f"collision speed V = {V:g} d sqrt(k_n/m) must lie in (0, "
                         f"{limit:.4g}], what the contact law resolves at dt = {dt:g} "
                         "(crush.params.particle_max_speed)")
    discs, bonds = assemble(pa, bonds_a, pb, bonds_b, V, b, gap)
    big_d = 0.5 * (pa.D + pb.D)
    default_t_max, default_quiet, _ = run_times(
        big_d, V, *(schema_default("collision", k)
                    for k in ("t_max_D_over_V", "quiet_D_over_V", "quiet_min")))
    t_max = default_t_max if t_max is None else float(t_max)
    quiet = default_quiet if quiet is None else float(quiet)
    if not quiet > 0 or not settle_tol > 0:
        raise ValueError(f"the end window ({quiet}) and the settling tolerance "
                         f"({settle_tol}) must be > 0")
    snapshot_times = np.sort(np.asarray(snapshot_times, dtype=float))
    if np.any(snapshot_times > t_max) or np.any(snapshot_times < 0):
        raise ValueError(f"snapshot times must lie in [0, t_max = {t_max:.6g}]")
    every = max(1, int(round(sample_dt / dt)))
    max_steps = int(np.ceil(t_max / dt))
    window = int(np.ceil(quiet / (every * dt))) + 2  # samples that cover the end window
    if restart is None:
        sim = Simulation(discs, law, dt, bonds=bonds, overlap_limit=overlap_limit(V))
        bonds0 = (np.bincount(bonds[0], minlength=discs.n)
                  + np.bincount(bonds[1], minlength=discs.n))
        e0 = discs.kinetic_energy() + sum(
            v for k, v in elastic_state(sim).items() if k.endswith("energy"))
        series = {k: [] for k in ("time", "n_bond", "contacts", "touching", "com_x", "com_v",
                                  "largest_x", "largest_v", "v_n", "kinetic", "bond_e",
                                  "contact_e", "ledger", "piece_fraction",
                                  *(name for name, _, _ in PIECE_STRESS))}
        snaps, snap_steps = [], [int(round(t / dt)) for t in snapshot_times]
        touched, since = False, 0
    else:
        if restart.get("ended_by_rule", False):
            raise ValueError(f"the restart state is the end of a run that ended by its end "
                             f"rule at t = {restart['sim']['t']:.6g}: a longer t_max changes "
                             "nothing")
        if restart["sim"]["steps"] > max_steps:
            raise ValueError(f"the restart state lies at t = {restart['sim']['t']:.6g}, past "
                             f"t_max = {t_max:.6g}")
        discs = restart["discs"].copy()
        sim = Simulation(discs, law, dt, bonds=restart["bonds"],
                         overlap_limit=overlap_limit(V), restart=restart["sim"])
        bonds0, e0 = restart["bonds0"].copy(), float(restart["e0"])
        series = {k: list(v) for k, v in restart["series"].items()}
        snaps = list(restart["snaps"])
        snap_steps = sorted({*restart["snap_steps"],  # and those past a first end
                             *(k for k in (int(round(t / dt)) for t in snapshot_times)
                               if k > restart["sim"]["steps"])})
        touched, since = bool(restart["touched"]), int(restart["since"])
    n_disc = discs.n
    groups = {"n_broken": -1, "group": None, "fraction": None}

    def largest_groups(n_broken):
        if n_broken != groups["n_broken"]:  # bonds broke: label the fragments again
            bi, bj, _ = sim.pairs.bonds()
            labels, _ = label_fragments(n_disc, bi, bj)
            groups.update(n_broken=n_broken,
                          group=largest_fragment_groups(labels, discs.m, discs.body),
                          fraction=largest_piece_by_body(labels, discs.m, discs.body))
        return groups["group"]

    def sample():
        group = largest_groups(sim.breaks.n)
        st = elastic_state(sim, group)
        cx, cv = group_com(discs.x, discs.y, discs.vx, discs.vy, discs.m, discs.body)
        lx, lv = group_com(discs.x, discs.y, discs.vx, discs.vy, discs.m, group)
        series["time"].append(sim.t)
        series["n_bond"].append(st["n_bond"])
        series["contacts"].append(st["contacts_between_bodies"])
        series["touching"].append(st["contacts_between_groups"])
        series["com_x"].append(cx)
        series["com_v"].append(cv)
        series["largest_x"].append(lx)
        series["largest_v"].append(lv)
        series["v_n"].append(float(normal_velocity(lx[:1] - lx[1:], lv[:1] - lv[1:])[0]))
        series["kinetic"].append(discs.kinetic_energy())
        series["bond_e"].append(st["bond_energy"])
        series["contact_e"].append(st["contact_energy"])
        series["ledger"].append(sim.ledger.copy())
        _, pieces = piece_stresses(sim, *velocities_in_bodies(cv), group, 2)
        series["piece_fraction"].append(groups["fraction"])
        for name, value in pieces.items():
            series[name].append(value)
        return st

    def velocities_in_bodies(cv):
        """Each disc's velocity relative to its body's centre of mass ``cv`` (2, 2)."""
        return discs.vx - cv[discs.body, 0], discs.vy - cv[discs.body, 1]

    def snapshot():
        _, cv = group_com(discs.x, discs.y, discs.vx, discs.vy, discs.m, discs.body)
        P_disc, _ = disc_stresses(sim, *velocities_in_bodies(cv))
        bi, bj, _ = sim.pairs.bonds()
        labels, _ = label_fragments(n_disc, bi, bj)
        now = np.bincount(bi, minlength=n_disc) + np.bincount(bj, minlength=n_disc)
        snaps.append((sim.t, discs.x.copy(), discs.y.copy(), labels, bonds0 - now,
                      *snapshot_state(sim, bi, bj, P_disc)))

    def state(trim=False, before=None, ended_by_rule=False):
        """What a run continues from (checkpoints, the end): ``trim`` leaves out the last
        sample, with ``before`` the contact bookkeeping ``(touched, since)`` before it."""
        kept = {k: list(v[:-1] if trim else v) for k, v in series.items()}
        seen, start = before if trim else (touched, since)
        return {"sim": sim.checkpoint(), "discs": sim.discs.copy(),
                "bonds": sim.pairs.bonds(), "bonds0": bonds0.copy(), "e0": e0,
                "series": kept, "snaps": list(snaps), "snap_steps": list(snap_steps),
                "touched": seen, "since": start, "ended_by_rule": ended_by_rule}

    if restart is None:
        sample()
    last = {"off_grid": False, "before": (touched, since), "st": None}

    def take_sample():
        """A sample on the grid (or the last step's, off it)."""
        last.update(off_grid=sim.steps % every != 0, before=(touched, since), st=sample())
        return last["st"]["n_bond"]

    def end_rule():
        """Settled or separated over the end window, once the bodies' largest fragments
        have touched and no snapshot is still to come; None while the run goes on."""
        nonlocal touched, since
        st = last["st"]
        if not touched:
            touched = st["contacts_between_groups"] > 0
            since = len(series["time"]) - 1
            return None
        if snap_steps:
            return None
        k = max(since, len(series["time"]) - window)
        return end_state(np.array(series["time"][k:]), np.array(series["touching"][k:]),
                         np.array(series["v_n"][k:]), np.array(series["n_bond"][k:]),
                         quiet, settle_tol * V) or None

    end_reason = drive(sim, max_steps, every, snap_steps, take_sample, lambda _: snapshot(),
                       end_rule=end_rule, state=state, progress=progress,
                       checkpoint=checkpoint, checkpoint_every_s=checkpoint_every_s) or T_MAX
    off_grid, before = last["off_grid"], last["before"]
    if progress is not None:
        progress.done(sim.t, series["n_bond"][-1])
    if at_end is not None:  # snapshots are taken by then: a later one stays in snap_steps
        at_end(state(trim=off_grid, before=before,
                     ended_by_rule=end_reason != T_MAX and not off_grid))
    return collision_dataset(sim, series, snaps, bonds0, e0, V, b, big_d, pa.n, end_reason,
                             touched, quiet, settle_tol)


def extension_key(law, V, b, dt, sample_dt, quiet, settle_tol, gap, inputs=()):
    """What a collision's end state is tied to, so that only a run of the same particles
    (``inputs``: their files, by SHA-256), law, speed, impact parameter, time step,
    sampling, end rule and code (``io.code_sha256``) extends it (``run_collision``'s
    ``at_end``; t_max may differ)."""
    from dataclasses import asdict

    from .io import code_sha256, file_sha256

    return {"inputs_sha256": [file_sha256(path) for path in inputs], "code": code_sha256(),
            "law": asdict(law),
            "V": float(V), "b": float(b), "dt": float(dt), "sample_dt": float(sample_dt),
            "quiet": float(quiet), "settle_tol": float(settle_tol), "gap": float(gap)}
