"""The datasets of every stage, with units and long names on every variable: the
factory's products, the shear setup, a collision run and a shear run.

``crush.io.write_dataset`` adds provenance and writes them; the readers turn a file back
into the objects the engine uses.
"""

import numpy as np
import xarray as xr

from .engine import LEDGER
from .io import DamagedFileError
from .kernels.fragments import label_fragments
from .kernels.geometry import LY
from .observables import (
    fragment_moments,
    fragment_stats,
    fragments_by_body,
    mass_bin_edges,
    restitution,
)
from .packing import Packing, bonds_per_disc_by_layer

#: the reduced units a variable can be measured in (``docs/model.md``, Units)
REDUCED_UNITS = ("1", "d", "D", "sqrt(m/k_n)", "sqrt(k_n/m)", "d sqrt(k_n/m)", "k_n",
                 "k_n d", "k_n d^2", "m", "m/d^2")


def variable(dims, data, units, long_name, **extra):
    """An ``xr.Variable`` with its ``long_name`` (and any other attributes), measured in
    the reduced unit ``units`` (one of ``REDUCED_UNITS``): the one way the package builds
    the variables of its outputs.

    The stored number is a pure number of that unit, so the CF ``units`` attribute is
    ``"1"`` (what UDUNITS can parse; ``d`` would read as days) and the reduced unit is in
    the attribute ``reduced_units``."""
    if units not in REDUCED_UNITS:
        raise ValueError(f"{long_name}: unit {units!r} is not one of {REDUCED_UNITS}")
    return xr.Variable(dims, data, {"units": "1", "reduced_units": units,
                                    "long_name": long_name, **extra})


#: long names of the ledger's channels (``engine.LEDGER``), energy since t = 0
LEDGER_NAMES = {
    "dissipated_normal": "energy dissipated by the normal dashpots",
    "dissipated_tangential": "energy dissipated by the tangential dashpots",
    "dissipated_sliding": "elastic energy taken out of tangential springs by Coulomb "
                          "sliding (the cap)",
    "released_by_breaks": "elastic energy of the bonds at breaking, less what the pair "
                          "kept as a contact",
}
#: what each share of a collision's energy budget is
SHARE_NAMES = {"kinetic_com": "kinetic energy of the centres of mass",
               "kinetic_internal": "internal kinetic energy", "elastic": "elastic energy",
               **LEDGER_NAMES}


def _frames(snaps, k, n):
    """Field ``k`` of every snapshot tuple stacked as a (snapshot, disc) array of ``n``
    discs."""
    return np.array([snap[k] for snap in snaps]).reshape(len(snaps), n)


def snapshot_state(sim, bi, bj, P_disc):
    """The last fields of a snapshot tuple: the intact bonds ``bi, bj``, copies of the
    discs' velocities and spins, and each disc's pressure and largest shear stress from
    its stress tensor ``P_disc`` (``observables.disc_stresses``)."""
    from .observables import principal_stresses

    d = sim.discs
    p, tau, _, _ = principal_stresses(P_disc)
    return (np.asarray(bi, np.int64).copy(), np.asarray(bj, np.int64).copy(), d.vx.copy(),
            d.vy.copy(), d.w.copy(), p, tau)


def _snapshot_variables(snaps, n):
    """Positions, velocities, spins, stresses, fragment labels and intact bonds of the
    snapshots ``(clock, x, y, labels, ..., bi, bj, vx, vy, w, P, tau)`` of a run of ``n``
    discs (the last seven from ``snapshot_state``). The bonds of all snapshots lie along
    ``snapshot_bond``, snapshot after snapshot, ``snap_n_bond`` of them each."""
    dims = ("snapshot", "disc")
    def joined(k):  # field k of every snapshot, one after the other
        return np.concatenate([np.asarray(snap[k], np.int64) for snap in snaps] or
                              [np.zeros(0, np.int64)])

    counts = np.array([np.size(snap[-7]) for snap in snaps], np.int64)
    return {"snap_x": variable(dims, _frames(snaps, 1, n), "d", "disc centre x"),
            "snap_y": variable(dims, _frames(snaps, 2, n), "d", "disc centre y"),
            "snap_vx": variable(dims, _frames(snaps, -5, n), "d sqrt(k_n/m)",
                                "disc velocity x (lab frame; under shear the streaming "
                                "profile included)"),
            "snap_vy": variable(dims, _frames(snaps, -4, n), "d sqrt(k_n/m)",
                                "disc velocity y"),
            "snap_w": variable(dims, _frames(snaps, -3, n), "sqrt(k_n/m)",
                               "disc spin (angular velocity, counter-clockwise positive)"),
            "snap_P": variable(dims, _frames(snaps, -2, n), "k_n",
                               "pressure of the disc, (s1 + s2)/2 of its Love-Weber stress "
                               "(compression positive)"),
            "snap_tau": variable(dims, _frames(snaps, -1, n), "k_n",
                                 "largest shear stress (s1 - s2)/2 of the disc's stress"),
            "snap_n_bond": variable("snapshot", counts, "1",
                                    "intact bonds of the snapshot (along snapshot_bond)"),
            "snap_bond_i": variable("snapshot_bond", joined(-7), "1",
                                    "first disc of an intact bond, snapshot after snapshot"),
            "snap_bond_j": variable("snapshot_bond", joined(-6), "1",
                                    "second disc of an intact bond"),
            "fragment": variable(dims, _frames(snaps, 3, n), "1",
                                 "fragment label (connected component of intact bonds)")}


def packing_dataset(p: Packing, stage, info=None):
    """Dataset of a placement (``stage='placement'``) or relaxed packing."""
    data = {
        "x": variable("disc", p.x, "d", "disc centre x"),
        "y": variable("disc", p.y, "d", "disc centre y"),
        "diameter": variable("disc", p.d, "d", "disc diameter"),
        "D": variable((), p.D, "d", "diameter of the crushable particle (confining circle)"),
        "phi": variable((), p.phi, "1", "area fraction of the discs in the circle of diameter D"),
    }
    if info is not None:
        data["max_overlap"] = variable((), info["max_overlap"], "d",
                                       "largest overlap of any pair or with the wall")
        data["inflation_stage"] = variable("stage", info["stages"], "1",
                                           "disc diameter as a fraction of full size")
        data["fire_steps"] = variable("stage", info["fire_steps"], "1",
                                      "FIRE iterations to relax the stage")
    ds = xr.Dataset(data)
    ds.attrs["title"] = f"crush: crushable particle, {stage}"
    ds.attrs["stage"] = stage
    return ds


def bonded_dataset(p: Packing, bi, bj, rest, u, max_overlap, rest_length="created"):
    """Dataset of a bonded crushable particle: the relaxed packing and its bonds
    (``rest_length``: how their rest lengths were set, ``packing.detect_bonds``)."""
    ds = packing_dataset(p, "bonded particle")
    n_per, n_outer, n_inner = bonds_per_disc_by_layer(p, bi, bj)
    ds["bond_i"] = variable("bond", np.asarray(bi, np.int64), "1", "first disc of the bond (index)")
    ds["bond_j"] = variable("bond", np.asarray(bj, np.int64), "1",
                            "second disc of the bond (index)")
    ds["bond_L0"] = variable("bond", np.asarray(rest, np.float64), "d",
                             "bond rest length (distance at creation)" if rest_length == "created"
                             else "bond rest length (d_ij: the bond starts stretched)")
    ds["u"] = variable((), float(u), "1", "bond factor: bonds join pairs with |r_ij| <= (1+u) d_ij")
    ds["max_overlap"] = variable((), float(max_overlap), "d",
                                 "largest overlap of any pair or with the wall")
    ds["bonds_per_disc"] = variable((), n_per, "1", "N_bond/N")
    ds["bonds_per_disc_outer"] = variable((), n_outer, "1",
                                          "N_bond/N of discs centred within 1.4 d of the rim",
                                          comment="each bond counts half for each of its discs")
    ds["bonds_per_disc_inner"] = variable((), n_inner, "1", "N_bond/N of the other discs")
    return ds


def _source(ds):
    """The file a dataset was read from, for messages."""
    return ds.encoding.get("source", "the dataset")


def _values(ds, name, kind="float", positive=False):
    """``ds[name]`` as an array, refused with the file and variable named if it is
    missing, not finite, or (``positive``) not > 0; ``kind`` "int" for indices."""
    if name not in ds:
        raise DamagedFileError(f"{_source(ds)}: no variable {name!r}")
    v = ds[name].values
    if kind == "int":
        if v.dtype.kind not in "iu":
            raise DamagedFileError(f"{_source(ds)}: {name} holds {v.dtype}, not indices")
        return v.astype(np.int64)
    v = v.astype(np.float64)
    bad = ~np.isfinite(v) | ((v <= 0) if positive else False)
    if np.any(bad):
        first = int(np.flatnonzero(bad)[0]) if v.ndim else 0
        raise DamagedFileError(
            f"{_source(ds)}: {int(bad.sum())} value(s) of {name} are "
            f"{'not finite and > 0' if positive else 'not finite'} (the first: "
            f"{name}[{first}] = {v.flat[first]})")
    return v.copy()


def _pairs(ds, names, n):
    """Index pairs ``names`` = (i, j) checked to lie in [0, n) and to join two discs."""
    i, j = (_values(ds, k, "int") for k in names)
    bad = (i < 0) | (i >= n) | (j < 0) | (j >= n) | (i == j)
    if np.any(bad):
        k = int(np.flatnonzero(bad)[0])
        raise DamagedFileError(
            f"{_source(ds)}: {int(bad.sum())} pair(s) {names[0]}, {names[1]} outside the "
            f"{n} discs or joining a disc to itself (the first: [{k}] = {i[k]}, {j[k]})")
    return i, j


def read_packing(ds):
    """Packing from a dataset written by ``packing_dataset`` or ``bonded_dataset``; the
    positions, diameters and D checked (finite, sizes > 0), the file named if not."""
    return Packing(_values(ds, "x"), _values(ds, "y"), _values(ds, "diameter", positive=True),
                   float(_values(ds, "D", positive=True)))


def read_bonds(ds):
    """Bonds ``(i, j, L0)`` of a bonded-particle dataset, checked: indices of its discs,
    rest lengths finite and > 0."""
    bi, bj = _pairs(ds, ("bond_i", "bond_j"), ds.sizes["disc"])
    return bi, bj, _values(ds, "bond_L0", positive=True)


def shear_setup_dataset(discs, bonds, springs, side, info):
    """Dataset of a shear setup (``crush.shear.setup``): the discs at rest in the periodic
    box, their particles, the intact bonds, the tangential springs of bonds and contacts,
    and the setup's diagnostics."""
    bi, bj, rest = bonds
    si, sj, xi = springs
    data = {
        "x": variable("disc", discs.x, "d", "disc centre x, in [0, L)"),
        "y": variable("disc", discs.y, "d", "disc centre y, in [0, L)"),
        "diameter": variable("disc", discs.d, "d", "disc diameter"),
        "body": variable("disc", discs.body.astype(np.int32), "1",
                         "crushable particle the disc was built into (index)"),
        "bond_i": variable("bond", np.asarray(bi, np.int64), "1", "first disc of the bond (index)"),
        "bond_j": variable("bond", np.asarray(bj, np.int64), "1",
                           "second disc of the bond (index)"),
        "bond_L0": variable("bond", np.asarray(rest, np.float64), "d", "bond rest length"),
        "spring_i": variable("spring", np.asarray(si, np.int64), "1",
                             "first disc of a pair with a tangential spring (index, i < j)"),
        "spring_j": variable("spring", np.asarray(sj, np.int64), "1",
                             "second disc of a pair with a tangential spring (index)"),
        "spring_xi": variable("spring", np.asarray(xi, np.float64), "d",
                              "tangential spring displacement along t = z x n, n from j to i"),
        "L": variable((), float(side), "d", "side of the periodic square box"),
        "phi_M": variable((), float(info["phi_M"]), "1",
                          "macroscopic area fraction of the particles' circles M pi D^2/4 / L^2"),
        "P_target": variable((), float(info["P_target"]), "k_n",
                             "pressure the setup pressed the particles to (NaN: pressed to "
                             "a fixed phi_M instead)"),
        **_settle_variables(info["settle_trace"]),
        "D_particle": variable((), float(info["D_particle"]), "d",
                               "mean diameter D of the particles' circles"),
        "rho_particle": variable((), float(info["rho_particle"]), "m/d^2",
                                 "mass of the discs per area of the particles' circles"),
        "phi": variable((), float(np.pi / 4 * np.sum(discs.d**2) / side**2), "1",
                        "area fraction of the discs"),
        "phi_M_quenched": variable((), info["phi_M_quenched"], "1",
                                   "phi_M of the random placement quenched as soft discs, "
                                   "before the compression with the dynamics"),
        "bonds_initial": variable((), info["bonds_initial"], "1", "bonds of the particles as made"),
        "bonds_after_setup": variable((), info["bonds_after_setup"], "1",
                                      "bonds intact after the compression and settling"),
        "compression_time": variable((), info["compression_time"], "sqrt(m/k_n)",
                                     "duration of the compression with the dynamics"),
        "settle_time": variable((), info["settle_time"], "sqrt(m/k_n)",
                                "duration of the settling after the compression"),
        "P_settled": variable((), float(info["P_settled"]), "k_n",
                              "pressure (P_xx + P_yy)/2 after settling, mean over the last "
                              "settling window under a target pressure (compression positive)"),
        "kinetic_settled": variable((), float(info["kinetic_settled"]), "k_n d^2",
                                    "kinetic energy after settling (then set to zero)"),
        "max_overlap": variable((), float(info["max_overlap"]), "d",
                                "largest overlap of any pair after settling"),
    }
    ds = xr.Dataset(data)
    ds.attrs["title"] = "crush: crushable particles packed for shear"
    return ds


def _settle_variables(trace):
    """The setup's settling windows (``crush.shear._settle``) as variables."""
    trace = np.asarray(trace, np.float64).reshape(-1, 4)
    return {
        "settle_t": variable("window", trace[:, 0], "sqrt(m/k_n)",
                             "end of a settling window (none: a fixed settle time)"),
        "settle_L": variable("window", trace[:, 1], "d", "box side at the end of the window"),
        "settle_P": variable("window", trace[:, 2], "k_n",
                             "mean pressure (P_xx + P_yy)/2 over the window"),
        "settle_kinetic": variable("window", trace[:, 3], "k_n d^2",
                                   "kinetic energy at the end of the window"),
    }


def read_shear_setup(ds):
    """``(discs, bonds, springs, side)`` of a shear setup dataset; the discs at rest. Every
    array checked as in ``read_packing`` and ``read_bonds``, the file named if bad."""
    from .engine import Discs

    body = _values(ds, "body", "int")
    if np.any(body < 0):
        raise DamagedFileError(f"{_source(ds)}: negative particle indices in body")
    discs = Discs.make(_values(ds, "x"), _values(ds, "y"), _values(ds, "diameter", positive=True),
                       body=body.astype(np.int32))
    si, sj = _pairs(ds, ("spring_i", "spring_j"), discs.n)
    return discs, read_bonds(ds), (si, sj, _values(ds, "spring_xi")), float(
        _values(ds, "L", positive=True))


def read_shear_particle(ds):
    """``(D, rho)`` of a shear setup dataset: mean diameter of the particles' circles [d]
    and mass of the discs per area of those circles [m/d^2] (the inertial number's)."""
    return float(ds["D_particle"]), float(ds["rho_particle"])


def piece_stress_variables(series, n_samples, n_bodies):
    """The stress of each particle's largest piece, sample by sample (``series``: the
    ``observables.PIECE_STRESS`` names, one array of ``n_bodies`` per sample), as
    variables along ``(t, body_id)``."""
    from .observables import PIECE_STRESS

    return {name: variable(("t", "body_id"),
                           np.array(series[name], dtype=float).reshape(n_samples, n_bodies),
                           unit, long)
            for name, unit, long in PIECE_STRESS}


def collision_dataset(sim, series, snaps, bonds0, e0, V, b, big_d, n_per_body, end_reason,
                      touched, window, settle_tol):
    """Dataset of a two-body collision (``crush.collision.run_collision``): its time
    series, snapshots, broken-bond log and derived scalars."""
    discs = sim.discs
    time = np.array(series["time"])
    com_x = np.array(series["com_x"])  # (time, body, xy)
    com_v = np.array(series["com_v"])
    contacts = np.array(series["contacts"])
    touching = np.array(series["touching"])
    largest_x = np.array(series["largest_x"])
    largest_v = np.array(series["largest_v"])
    kinetic = np.array(series["kinetic"])
    stored = np.array(series["bond_e"]) + np.array(series["contact_e"])
    e, e_tilde, v_n, t0, t1, note = restitution(time, touching, largest_x, largest_v,
                                               end_reason)
    undefined = {"comment": note} if note else {}
    n_bond = np.array(series["n_bond"])
    ledger = np.array(series["ledger"]).reshape(time.size, len(LEDGER))
    body_mass = np.bincount(discs.body, weights=discs.m)
    kinetic_com = 0.5 * np.sum(body_mass * np.sum(com_v**2, axis=2), axis=1)
    error = e0 - kinetic - stored - ledger.sum(axis=1)
    bi, bj, _ = sim.pairs.bonds()
    labels, _ = label_fragments(discs.n, bi, bj)
    f_mass, f_size, f_body, f_largest = fragments_by_body(labels, discs.m, discs.body)
    moments = fragment_moments(f_mass, f_size, f_body, f_largest, body_mass)
    edges = mass_bin_edges(body_mass.max())
    binned = np.histogram(f_mass[~f_largest], bins=edges)[0]
    final = {"kinetic_com": kinetic_com[-1], "kinetic_internal": kinetic[-1] - kinetic_com[-1],
             "elastic": stored[-1], **dict(zip(LEDGER, ledger[-1]))}

    data = {
        "t": variable("t", time, "sqrt(m/k_n)", "time of the sample"),
        "n_bond": variable("t", n_bond, "1", "number of intact bonds N_bond"),
        "contacts_between_bodies": variable("t", contacts, "1",
                                            "touching disc pairs with one disc from each body"),
        "contacts_between_largest": variable("t", touching, "1",
                                             "touching disc pairs with one disc from each "
                                             "body's largest fragment"),
        "largest_com_x": variable(("t", "body_id"), largest_x[:, :, 0], "d",
                                  "centre of mass x of the body's largest fragment"),
        "largest_com_y": variable(("t", "body_id"), largest_x[:, :, 1], "d",
                                  "centre of mass y of the body's largest fragment"),
        "largest_com_vx": variable(("t", "body_id"), largest_v[:, :, 0], "d sqrt(k_n/m)",
                                   "centre-of-mass velocity x of the body's largest fragment"),
        "largest_com_vy": variable(("t", "body_id"), largest_v[:, :, 1], "d sqrt(k_n/m)",
                                   "centre-of-mass velocity y of the body's largest fragment"),
        "v_n_largest": variable("t", np.array(series["v_n"]), "d sqrt(k_n/m)",
                                "relative velocity of the largest fragments' centres of mass "
                                "along the line from B's to A's, V.n (> 0 apart)"),
        "piece_fraction": variable(("t", "body_id"),
                                   np.array(series["piece_fraction"]).reshape(time.size, 2),
                                   "1", "mass fraction of the body's largest piece"),
        **piece_stress_variables(series, time.size, 2),
        "com_x": variable(("t", "body_id"), com_x[:, :, 0], "d", "centre of mass x of the body"),
        "com_y": variable(("t", "body_id"), com_x[:, :, 1], "d", "centre of mass y of the body"),
        "com_vx": variable(("t", "body_id"), com_v[:, :, 0], "d sqrt(k_n/m)",
                           "centre-of-mass velocity x of the body"),
        "com_vy": variable(("t", "body_id"), com_v[:, :, 1], "d sqrt(k_n/m)",
                           "centre-of-mass velocity y of the body"),
        "kinetic_energy": variable("t", kinetic, "k_n d^2",
                                   "kinetic energy, translational and rotational"),
        "bond_energy": variable("t", np.array(series["bond_e"]), "k_n d^2",
                                "elastic energy stored in intact bonds"),
        "contact_energy": variable("t", np.array(series["contact_e"]), "k_n d^2",
                                   "elastic energy stored in contacts"),
        "kinetic_energy_com": variable("t", kinetic_com, "k_n d^2",
                                       "kinetic energy of the bodies' centres of mass"),
        "kinetic_energy_internal": variable("t", kinetic - kinetic_com, "k_n d^2",
                                            "kinetic energy relative to the bodies' centres "
                                            "of mass, spins included"),
        **{name: variable("t", ledger[:, k], "k_n d^2", LEDGER_NAMES[name])
           for k, name in enumerate(LEDGER)},
        "energy_error": variable("t", error, "k_n d^2",
                                 "initial energy less the sum of the channels (kinetic, "
                                 "elastic, dissipated, released): the time discretisation"),
        "diameter": variable("disc", discs.d, "d", "disc diameter"),
        "body": variable("disc", discs.body, "1", "crushable particle of the disc (0 = A, 1 = B)"),
        "bonds_initial": variable("disc", bonds0, "1", "bonds of the disc at the start"),
        "snapshot_time": variable("snapshot", np.array([s[0] for s in snaps]), "sqrt(m/k_n)",
                                  "time of the snapshot"),
        **_snapshot_variables(snaps, discs.n),
        "bonds_lost": variable(("snapshot", "disc"), _frames(snaps, 4, discs.n), "1",
                               "bonds of the disc broken since the start"),
        **break_log_variables(sim),
        # scalars
        "N": variable((), n_per_body, "1", "constituent discs per crushable particle"),
        "V": variable((), V, "d sqrt(k_n/m)", "relative speed of the centres of mass at the start"),
        "b": variable((), b, "D", "impact parameter in units of the particle diameter D"),
        "D": variable((), big_d, "d", "particle diameter D"),
        "dt": variable((), sim.dt, "sqrt(m/k_n)", "time step"),
        "n_bond_initial": variable((), int(n_bond[0]), "1", "intact bonds at the start"),
        "n_bond_final": variable((), int(n_bond[-1]), "1", "intact bonds at the end"),
        "broken_fraction": variable((), (n_bond[0] - n_bond[-1]) / n_bond[0], "1",
                                    "broken fraction (N_bond_ini - N_bond_fin) / N_bond_ini"),
        "bonds_per_disc_initial": variable((), n_bond[0] / discs.n, "1", "N_bond/N at the start"),
        "V_n": variable((), v_n, "d sqrt(k_n/m)", "normal impact speed -V(0).n(0)"),
        "e": variable((), e, "1", "macroscopic restitution -V(t_c).n(0) / V(0).n(0)",
                      **undefined),
        "e_tilde": variable((), e_tilde, "1", "modified restitution -V(t_c).n(t_c) / V(0).n(0)",
                            **undefined),
        "t_contact_start": variable((), t0, "sqrt(m/k_n)",
                                    "first contact between the largest fragments"),
        "t_contact_end": variable((), t1, "sqrt(m/k_n)",
                                  "end of the collision t_c (separated or settled)", **undefined),
        "end_reason": variable((), str(end_reason), "1",
                               "how the collision ended: separated (the largest fragments "
                               "apart over the end window and moving apart), settled "
                               "(touching with a steady relative normal velocity over it) "
                               "or t_max (neither by t_max)"),
        "end_window": variable((), window, "sqrt(m/k_n)",
                               "window without breaks over which the end is judged"),
        "settle_tolerance": variable((), settle_tol, "1",
                                     "tolerance on the relative normal velocity of a settled "
                                     "contact, in units of V"),
        "in_contact_at_end": variable((), int(touching[-1] > 0), "1",
                                      "1 if the largest fragments touch at the end of the run"),
        "energy_initial": variable((), e0, "k_n d^2", "total mechanical energy at the start"),
        "energy_final": variable((), kinetic[-1] + stored[-1], "k_n d^2",
                                 "kinetic plus stored elastic energy at the end"),
        **{f"share_{k}": variable((), v / e0, "1", f"share of the initial energy at the "
                                  f"end: {SHARE_NAMES[k]}") for k, v in final.items()},
        "energy_closing_error": variable((), error[-1] / e0, "1",
                                         "initial energy less the sum of the channels at "
                                         "the end, over the initial energy"),
        "fragment_mass": variable("fragment_id", f_mass, "m", "fragment mass at the end"),
        "fragment_size": variable("fragment_id", f_size, "1", "discs in the fragment"),
        "fragment_body": variable("fragment_id", f_body.astype(np.int32), "1",
                                  "body the fragment comes from (0 = A, 1 = B)"),
        "fragment_is_largest": variable("fragment_id", f_largest.astype(np.int32), "1",
                                        "1 for the largest fragment of its body"),
        "mass_bin_lower": variable("mass_bin", edges[:-1], "m",
                                   "lower edge of the fragment-mass bin"),
        "mass_bin_upper": variable("mass_bin", edges[1:], "m",
                                   "upper edge of the fragment-mass bin"),
        "fragments_in_bin": variable("mass_bin", binned, "1",
                                     "fragments in the mass bin, each body's largest left "
                                     "out"),
        "n_fragments": variable((), int(f_mass.size), "1", "fragments at the end"),
        "largest_fraction": variable((), moments["largest_fraction"], "1",
                                     "largest fragment's mass over its body's mass "
                                     "(mean of the two bodies)"),
        "second_fraction": variable((), moments["second_fraction"], "1",
                                    "second-largest fragment's mass over the body's mass "
                                    "(mean of the two bodies)"),
        "M2": variable((), moments["M2"], "1",
                       "second moment of the fragment masses without the largest, "
                       "sum (m_f/M)^2 (mean of the two bodies)"),
        "shattering": variable((), moments["shattering"], "1",
                               "shattering degree: mass fraction in single discs "
                               "(mean of the two bodies)"),
        "reached_t_max": variable((), int(end_reason == "t_max"), "1",
                                  "1 if the run stopped at t_max before its end condition"),
        "touched": variable((), int(touched), "1",
                            "1 if the bodies' largest fragments came into contact"),
    }
    return xr.Dataset(data, attrs={"title": "crush: two-body collision of crushable particles"})


def break_log_variables(sim):
    """The catalogue of breaks: every bond broken so far as a row along ``break``, in the
    order it broke (within a step, in pair order): its time, discs, the particle it
    belonged to, where it broke, its stretch and the two terms of eq. 1 at breaking."""
    bt, bij, bcrit = sim.breaks.records()
    pos, stretch = sim.breaks.sites()
    return {
        "break_time": variable("break", bt.copy(), "sqrt(m/k_n)", "time the bond broke"),
        "break_i": variable("break", bij[:, 0].copy(), "1", "first disc of the broken bond"),
        "break_j": variable("break", bij[:, 1].copy(), "1", "second disc of the broken bond"),
        "break_body": variable("break", sim.discs.body[bij[:, 0]].astype(np.int64), "1",
                               "the crushable particle the broken bond belonged to"),
        "break_x": variable("break", pos[:, 0].copy(), "d",
                            "x of the broken bond's midpoint at breaking (disc i's image)"),
        "break_y": variable("break", pos[:, 1].copy(), "d",
                            "y of the broken bond's midpoint at breaking (disc i's image)"),
        "break_stretch": variable("break", stretch.copy(), "d",
                                  "stretch |r_ij| - L0 of the bond at breaking (> 0: pulled)"),
        "break_normal": variable("break", bcrit[:, 0].copy(), "1",
                                 "normal term -F_n/F0_n of eq. 1 at breaking"),
        "break_tangential": variable("break", bcrit[:, 1].copy(), "1",
                                     "tangential term |F_t|/F0_t of eq. 1 at breaking"),
    }


def shear_dataset(sim, series, snaps, side, rate, n_unbonded=0, barostat=None, schedule=None):
    """Dataset of a shear run (``crush.shear.run_shear``): the time series of ``observe``,
    the snapshots, the fragment sizes at the end, the run's control (``barostat``: None
    for volume control) and its start (``schedule``, a ``crush.shear.RateSchedule``: None
    for an impulsive start)."""
    s = sim.discs
    bi, bj, _ = sim.pairs.bonds()
    labels, _ = label_fragments(s.n, bi, bj)
    _, _, sizes = fragment_stats(labels, s.m)
    hist = np.bincount(sizes)

    def col(k):
        return np.array([row[k] for row in series])

    data = {
        "strain": variable("t", col("strain"), "1",
                           "shear strain of the box, the sum of its rate times dt"),
        "t": variable("t", col("t"), "sqrt(m/k_n)", "time of the sample"),
        "P_xy": variable("t", col("P_xy"), "k_n", "pressure tensor P_xy, sum of r_x f_y "
                         "(compression positive; under this shear P_xy < 0)"),
        "P_yx": variable("t", col("P_yx"), "k_n", "pressure tensor P_yx, sum of r_y f_x"),
        "shear_stress": variable("t", col("shear_stress"), "k_n",
                                 "shear stress tau = -(P_xy + P_yx)/2, the symmetric part"),
        "P": variable("t", col("P"), "k_n", "pressure (P_xx + P_yy)/2"),
        "P_yy": variable("t", col("P_yy"), "k_n",
                         "normal stress P_yy on the shear planes (the controlled one under "
                         "pressure control)"),
        "mu": variable("t", col("mu"), "1", "friction ratio mu = tau / P"),
        "inertial": variable("t", col("inertial"), "1",
                             "inertial number I = gamma_dot D sqrt(rho / P)"),
        "L_y": variable("t", col("L_y"), "d", "box height (fixed under volume control)"),
        "kinetic_energy": variable("t", col("kinetic"), "k_n d^2",
                                   "kinetic energy relative to the linear profile"),
        "n_bond": variable("t", col("n_bond"), "1", "intact bonds N_bond"),
        "k_mean": variable("t", col("k_mean"), "1",
                           "number mean fragment size <k> over all fragments [discs]"),
        "k_bonded": variable("t", col("k_bonded"), "1",
                             "number mean fragment size over the fragments of discs that had "
                             "a bond at the start (never-bonded discs apart) [discs]"),
        "k_mass": variable("t", col("k_mass"), "1", "mass-weighted mean fragment size [discs]"),
        "piece_fraction": variable(("t", "body_id"),
                                   np.array([row["piece_fraction"] for row in series]), "1",
                                   "mass fraction of the particle's largest piece"),
        **piece_stress_variables({k: [row[k] for row in series] for k in series[0]},
                                 len(series), int(s.body.max()) + 1),
        "fragment_size": variable("size", np.arange(hist.size), "1", "fragment size k [discs]"),
        "fragment_count": variable("size", hist, "1", "number of fragments of size k at the end"),
        "diameter": variable("disc", s.d, "d", "disc diameter"),
        "body": variable("disc", s.body, "1", "crushable particle the disc was built into"),
        "snapshot_strain": variable("snapshot", np.array([x[0] for x in snaps]), "1",
                                    "strain of the snapshot"),
        **_snapshot_variables(snaps, s.n),
        **break_log_variables(sim),
        "L": variable((), side, "d", "side L_x of the box (and its height at the start)"),
        "gamma_dot": variable((), rate, "sqrt(k_n/m)", "shear rate (after the ramp, if any)"),
        "ramp_time": variable((), 0.0 if schedule is None else schedule.ramp_steps * sim.dt,
                              "sqrt(m/k_n)", "time over which the rate of the box and of the "
                              "particles' profile rose to gamma_dot from gamma_dot/50 (0: "
                              "impulsive start, on the full profile)"),
        "dt": variable((), sim.dt, "sqrt(m/k_n)", "time step"),
        "n_particles": variable((), int(s.body.max()) + 1, "1", "crushable particles M"),
        "N": variable((), s.n // (int(s.body.max()) + 1), "1", "constituents per particle"),
        "n_unbonded": variable((), int(n_unbonded), "1",
                               "discs that never had a bond (single-disc fragments throughout)"),
        "phi": variable((), float(np.sum(s.d**2) * np.pi / 4 / (side * sim.box[LY])), "1",
                        "area fraction of the discs at the end"),
        "control": variable((), "volume" if barostat is None else "pressure", "1",
                            "what the box holds: its volume, or the normal stress P_yy"),
        "P_target": variable((), np.nan if barostat is None else barostat.P_target, "k_n",
                             "target of P_yy under pressure control (NaN: volume control)"),
        "barostat_time": variable((), np.nan if barostat is None else barostat.tau,
                                  "sqrt(m/k_n)", "relaxation time tau_p of the barostat"),
    }
    ds = xr.Dataset(data, attrs={"title": "crush: crushable particles under shear"})
    return ds.set_coords("strain")  # series plot against it: ds.P_xy.plot(x="strain")
