"""The force kernel against the pair law applied pair by pair.

``forces.pair_forces`` takes shortcuts: the intact bonds that hold are computed in a loop of
their own that sums disc i's terms in registers, pairs out of reach of the step window leave
the loop early, and each sum is split into blocks of discs with the cross-block terms
gathered afterwards. None of that may change the physics. The reference here loops over the
listed pairs in Python, calls ``forces.pair_force`` (the law, written once) for each and
sums with NumPy. The configuration mixes every kind of pair: intact bonds, bonds that break
in this evaluation, bonds flagged broken since the kernel's index was built, touching
contacts, pairs out of reach, pairs across blocks, under open and Lees-Edwards boundaries,
with ``k_t != k_n`` and ``F0_n != F0_t`` so that a swapped term cannot pass.
"""

import numpy as np
import pytest

from crush.engine import Discs, Simulation, pair_indices
from crush.kernels import step as st
from crush.kernels.forces import INTACT, NO_BOND, pair_force
from crush.kernels.geometry import JUMP, KIND, LEES_EDWARDS, LY, OPEN, lees_edwards, min_image_array
from crush.kernels.integrate import gather_kick_drift
from crush.kernels.state import (
    KIN_RIM,
    KIN_VX,
    KIN_VX_PRED,
    KIN_VY,
    KIN_VY_PRED,
    KIN_W,
    KIN_X,
    KIN_Y,
    Law,
)
from crush.params import ContactLaw

LAW = ContactLaw(k_t=0.6, eta_t=0.7, F0_n=4.0e-3, F0_t=7.0e-3, mu=0.3)
DT = 0.04


def _state(triangular_patch, bonds_within, box_kind, law=LAW):
    """A jittered patch of discs (diameters 0.92-1.02 d) with random velocities and spins,
    bonded within 1.02 d_ij, run for a few steps; then a few bonds flagged broken by hand
    (since the kernel's index was built) and a few shortened past eq. 1 (they break in
    the next evaluation)."""
    rng = np.random.default_rng(11)
    pos = triangular_patch(6.0, 1.0, 0.02, rng, centre=(10.0, 10.0))
    n = len(pos)
    d = rng.uniform(0.92, 1.02, n)
    bi, bj, L0 = bonds_within(pos[:, 0], pos[:, 1], d, factor=1.02)
    v = rng.normal(0.0, 2e-3, (n, 3))
    discs = Discs.make(pos[:, 0], pos[:, 1], d, v[:, 0], v[:, 1], v[:, 2])
    box = None
    if box_kind == LEES_EDWARDS:  # a sheared periodic box that cuts through the patch
        side, offset = 15.0, 3.0
        box = lees_edwards(side, side, offset, 1e-3)
        up = discs.y >= side  # the image above is shifted by the offset
        discs.y[up] -= side
        discs.x[up] -= offset
        discs.x[:] %= side
    sim = Simulation(discs, law, dt=DT, box=box, bonds=(bi, bj, L0))
    sim.run(3)
    intact = np.flatnonzero(sim.pairs.bond == INTACT)
    sim.pairs.bond[intact[::17]] = NO_BOND  # broken since the index was built
    sim.pairs.L0[intact[5::17]] -= 0.02  # tension k_n 0.02 d > F0_n: these break next
    return sim


def _reference(sim, hist_dt):
    """Forces [k_n d], torques [k_n d^2], springs, bond flags, virial and ledger of one
    evaluation, pair by pair with ``pair_force`` (numpy sums)."""
    p, law, kin = sim.pairs, sim.law, sim.discs.kin
    # the law laid out here from the ContactLaw, not taken from the engine
    bond = 1.0 if law.bond_dashpots else 0.0
    pair_law = Law(k_n=law.k_n, k_t=law.k_t, eta_n=law.eta_n, eta_t=law.eta_t, mu=law.mu,
                   inv_F0_n=1.0 / law.F0_n, inv_F0_t=1.0 / law.F0_t,
                   eta_n_bond=law.eta_n * bond, eta_t_bond=law.eta_t * bond,
                   spring_only=int(law.spring_only))
    i, j = pair_indices(p), p.pair_j
    dx, dy = min_image_array(kin[i, KIN_X] - kin[j, KIN_X], kin[i, KIN_Y] - kin[j, KIN_Y],
                             sim.box)
    dvx = np.zeros(i.size)
    if sim.box[KIND] == LEES_EDWARDS:
        dvx = -np.floor((kin[i, KIN_Y] - kin[j, KIN_Y]) / sim.box[LY] + 0.5) * sim.box[JUMP]
    n = sim.discs.n
    fx, fy, tq = np.zeros(n), np.zeros(n), np.zeros(n)
    xi, flags = p.xi.copy(), p.bond.copy()
    virial, ledger = np.zeros(4), np.zeros(4)
    for k in range(i.size):
        a, b = i[k], j[k]
        f_x, f_y, f_t, delta, xi_new, broke, cn, ct, dash_n, dash_t, slide, released = (
            pair_force(dx[k], dy[k], kin[a, KIN_VX_PRED] - kin[b, KIN_VX_PRED] + dvx[k],
                       kin[a, KIN_VY_PRED] - kin[b, KIN_VY_PRED],
                       kin[a, KIN_VX] - kin[b, KIN_VX] + dvx[k], kin[a, KIN_VY] - kin[b, KIN_VY],
                       kin[a, KIN_RIM] + kin[b, KIN_RIM], kin[a, KIN_W] + kin[b, KIN_W],
                       sim.rad[a], sim.rad[b], flags[k] == INTACT, xi[k], p.L0[k], pair_law,
                       sim.dt, hist_dt))
        xi[k] = xi_new
        if broke:
            flags[k] = NO_BOND
        fx[a] += f_x
        fy[a] += f_y
        fx[b] -= f_x
        fy[b] -= f_y
        tq[a] -= (sim.rad[a] - 0.5 * delta) * f_t
        tq[b] -= (sim.rad[b] - 0.5 * delta) * f_t
        virial += [dx[k] * f_x, dx[k] * f_y, dy[k] * f_x, dy[k] * f_y]
        ledger += [dash_n * hist_dt, dash_t * hist_dt, slide, released]
    return fx, fy, tq, xi, flags, virial, ledger


@pytest.mark.parametrize("bond_dashpots", [True, False], ids=["bond-dashpots", "bond-springs"])
@pytest.mark.parametrize("box_kind", [OPEN, LEES_EDWARDS], ids=["open", "lees-edwards"])
def test_kernel_matches_the_law_pair_by_pair(triangular_patch, bonds_within, box_kind,
                                             bond_dashpots):
    """The fast path against ``pair_force`` pair by pair, with the dashpots on intact
    bonds and without them (contacts keep theirs either way)."""
    law = ContactLaw(**{**LAW.as_dict(), "bond_dashpots": bond_dashpots})
    sim = _state(triangular_patch, bonds_within, box_kind, law)
    p = sim.pairs
    kinds = {"intact": np.count_nonzero(p.bond == INTACT),
             "touching": 0, "cross-block": 0}
    expect = _reference(sim, sim.dt)
    ledger0 = sim.ledger.copy()
    breaks0 = sim.breaks.n
    engine = sim.kernel_state()
    st.evaluate_forces(sim.t, engine, sim.dt, sim.dt)
    # the gather, no kick, no drift
    gather_kick_drift(engine.discs, engine.pairs, engine.box, dt=0.0, drift=False,
                      limits=engine.limits)
    fx, fy, tq, xi, bond, virial, ledger = expect
    scale = np.abs(fx).max()
    assert scale > 1e-3
    np.testing.assert_allclose(sim.fx, fx, rtol=0, atol=1e-13 * scale)
    np.testing.assert_allclose(sim.fy, fy, rtol=0, atol=1e-13 * scale)
    np.testing.assert_allclose(sim.tq, tq, rtol=0, atol=1e-13 * scale)
    np.testing.assert_allclose(p.xi, xi, rtol=0, atol=1e-15)
    assert np.array_equal(p.bond, bond)
    np.testing.assert_allclose(sim.virial, virial, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(sim.ledger - ledger0, ledger, rtol=1e-10, atol=1e-18)
    assert (ledger[0] > 0) and (ledger[1] > 0)  # contacts' dashpots act either way
    # every kind of pair took part
    i = pair_indices(p)
    dx, dy = min_image_array(sim.discs.x[i] - sim.discs.x[p.pair_j],
                             sim.discs.y[i] - sim.discs.y[p.pair_j], sim.box)
    r = np.hypot(dx, dy)
    touching = (bond == NO_BOND) & (r < sim.rad[i] + sim.rad[p.pair_j])
    kinds["touching"] = np.count_nonzero(touching)
    kinds["cross-block"] = np.count_nonzero(p.pair_j >= p.blocks[
        np.searchsorted(p.blocks, i, side="right")])
    kinds["broken here"] = sim.breaks.n - breaks0
    kinds["out of reach"] = np.count_nonzero((bond == NO_BOND) & (r > sim.rad[i]
                                                                   + sim.rad[p.pair_j] + 0.05))
    assert all(v > 0 for v in kinds.values()), kinds


def test_contact_that_opens_across_blocks_leaves_no_force():
    """A pair's cross-block slot (read by the gather) is cleared when the pair moves out
    of reach: the force of its last contact must not linger."""
    discs = Discs.make([0.0, 0.95], [0.0, 0.0], [1.0, 1.0])
    sim = Simulation(discs, LAW, dt=DT)
    assert sim.pairs.pair_j[0] >= sim.pairs.blocks[1]  # disc 1 lies in a later block
    assert sim.fx[0] < 0.0  # pushed apart (disc 0 lies at lower x)
    sim.discs.x[1] = 1.2  # out of contact, still listed
    sim.refresh()
    assert sim.pairs.n_pairs == 1
    assert np.all(sim.fx == 0.0) and np.all(sim.fy == 0.0) and np.all(sim.tq == 0.0)
