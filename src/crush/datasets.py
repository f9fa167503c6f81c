"""xarray views of the factory's products, with units and long names on every variable.

``crush.io.write_dataset`` adds provenance and writes them; the readers turn a file back
into the objects the engine uses.
"""

import numpy as np
import xarray as xr

from .packing import Packing, bonds_per_disc_by_layer


def variable(dims, data, units, long_name, **extra):
    """An ``xr.Variable`` with its ``units`` and ``long_name`` (and any other attributes):
    the one way the package builds the variables of its outputs."""
    return xr.Variable(dims, data, {"units": units, "long_name": long_name, **extra})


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


def bonded_dataset(p: Packing, bi, bj, rest, u, max_overlap):
    """Dataset of a bonded crushable particle: the relaxed packing and its bonds."""
    ds = packing_dataset(p, "bonded particle")
    n_per, n_outer, n_inner = bonds_per_disc_by_layer(p, bi, bj)
    ds["bond_i"] = variable("bond", np.asarray(bi, np.int64), "1", "first disc of the bond (index)")
    ds["bond_j"] = variable("bond", np.asarray(bj, np.int64), "1",
                            "second disc of the bond (index)")
    ds["bond_L0"] = variable("bond", np.asarray(rest, np.float64), "d",
                         "bond rest length (distance at creation)")
    ds["u"] = variable((), float(u), "1", "bond factor: bonds join pairs with |r_ij| <= (1+u) d_ij")
    ds["max_overlap"] = variable((), float(max_overlap), "d",
                                 "largest overlap of any pair or with the wall")
    ds["bonds_per_disc"] = variable((), n_per, "1", "N_bond/N")
    ds["bonds_per_disc_outer"] = variable((), n_outer, "1",
                                      "N_bond/N of discs centred within 1.4 d of the rim",
                                      comment="each bond counts half for each of its discs")
    ds["bonds_per_disc_inner"] = variable((), n_inner, "1", "N_bond/N of the other discs")
    return ds


def read_packing(ds):
    """Packing from a dataset written by ``packing_dataset`` or ``bonded_dataset``."""
    return Packing(ds["x"].values.copy(), ds["y"].values.copy(),
                   ds["diameter"].values.copy(), float(ds["D"]))


def read_bonds(ds):
    """Bonds ``(i, j, L0)`` of a bonded-particle dataset."""
    return (ds["bond_i"].values.astype(np.int64), ds["bond_j"].values.astype(np.int64),
            ds["bond_L0"].values.astype(np.float64))


def shear_setup_dataset(discs, bonds, springs, side, info, phi_M):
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
        "phi_M": variable((), float(phi_M), "1",
                      "macroscopic area fraction of the particles' circles M pi D^2/4 / L^2"),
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
                            "duration of the run with the box fixed"),
        "P_settled": variable((), float(info["P_settled"]), "k_n",
                          "pressure (P_xx + P_yy)/2 after settling (compression positive)"),
        "kinetic_settled": variable((), float(info["kinetic_settled"]), "k_n d^2",
                                "kinetic energy after settling (then set to zero)"),
        "max_overlap": variable((), float(info["max_overlap"]), "d",
                            "largest overlap of any pair after settling"),
    }
    ds = xr.Dataset(data)
    ds.attrs["title"] = "crush: crushable particles packed for shear"
    return ds


def read_shear_setup(ds):
    """``(discs, bonds, springs, side)`` of a shear setup dataset; the discs at rest."""
    from .engine import Discs

    discs = Discs.make(ds["x"].values.copy(), ds["y"].values.copy(),
                       ds["diameter"].values.copy(), body=ds["body"].values.astype(np.int32))
    springs = (ds["spring_i"].values.astype(np.int64), ds["spring_j"].values.astype(np.int64),
               ds["spring_xi"].values.astype(np.float64))
    return discs, read_bonds(ds), springs, float(ds["L"])
