"""Pressure control of the Lees-Edwards box (crush.barostat, crush.shear): fragments move
rigidly, the normal stress holds its target, a volume-controlled run at the same area
gives the same stresses, momentum along y is kept, the setup ends at rest and pressed."""

import numpy as np
import pytest

from crush import shear
from crush.barostat import (
    Barostat,
    FragmentLabels,
    accelerate_profile,
    box_strain_rate,
    rescale_box,
)
from crush.engine import Discs, Simulation
from crush.kernels.geometry import JUMP, LY, OFFSET, lees_edwards, min_image_array
from crush.observables import block_mean
from crush.packing import fire_relax
from crush.params import ContactLaw

# unequal constants, so that a swapped term in the stress cannot pass
LAW = ContactLaw(k_t=0.7, eta_t=0.6, F0_n=5e-3, F0_t=8e-3)
P_TARGET, MODULUS = 1e-2, 0.1  # [k_n]: a dense flow, I = gamma_dot d sqrt(rho / P) ~ 0.013
RATE, STRAIN = 1e-3, 3.0
PARTICLE = (1.2, 4 / np.pi)  # mean disc diameter [d], disc mass per disc area [m/d^2]


@pytest.fixture(scope="module")
def dense_discs():
    """300 bond-free discs of diameters 1 and 1.4 (each its own body) at area fraction
    0.82 in a periodic square, overlaps relaxed by FIRE: the pressure control then
    presses them to P_TARGET as the shear starts."""
    rng = np.random.default_rng(7)
    d = np.where(np.arange(300) % 2 == 0, 1.0, 1.4)
    side = float(np.sqrt(np.pi / 4 * np.sum(d**2) / 0.82))
    x, y = rng.random(300) * side, rng.random(300) * side
    fire_relax(x, y, d / 2, lees_edwards(side, side, 0.0, 0.0), tol=1e-2,
               max_steps=50_000)
    return Discs.make(x, y, d, body=np.arange(300)), side


@pytest.fixture(scope="module")
def pressure_run(dense_discs):
    """The dense discs sheared at RATE to STRAIN holding P_yy = P_TARGET, with the run's
    state at every sample (its checkpoints)."""
    discs, side = dense_discs
    states = []
    run = shear.run_shear(discs.copy(), None, side, RATE, STRAIN, law=LAW, dt=0.04,
                          sample_strain=0.005, particle=PARTICLE,
                          barostat=Barostat.for_run(P_TARGET, 50.0, RATE, MODULUS, 0.04),
                          checkpoint=states.append, checkpoint_every_s=0.0)
    return run, states


def test_box_strain_rate_follows_the_pressure_error():
    """Berendsen: the box grows while P is above its target, at (P - P_t)/(K tau), capped."""
    assert box_strain_rate(2e-3, 1e-3, 1e-2, 50.0, 1.0) == pytest.approx(1e-3 / 0.5)
    assert box_strain_rate(0.0, 1e-3, 1e-2, 50.0, 1.0) == pytest.approx(-2e-3)
    assert box_strain_rate(1.0, 1e-3, 1e-2, 50.0, 1e-4) == 1e-4
    with pytest.raises(ValueError, match="target pressure"):
        Barostat(0.0, 50.0, 1e-3, 1e-2, 10)
    with pytest.raises(ValueError, match="component"):
        Barostat(1e-3, 50.0, 1e-3, 1e-2, 10, component="xx")


def test_rescale_scales_the_centre_where_it_lies_in_the_box():
    """A bonded pair whose first disc lies just below the top and whose centre of mass
    lies just above the bottom (in the first disc's frame: above the top): the centre, at
    y = 0.3 in the box, moves to 0.33 when L_y grows by 10 %, not by the growth of the
    box (a naive affine move in the first disc's frame would shift it by 0.1 L_y)."""
    lx, ly = 10.0, 8.0
    box = lees_edwards(lx, ly, 2.0, 0.0)
    # disc 0 at (5, 7.9); disc 1's image above at (5, 8.7): stored at (5 - 2, 0.7)
    x, y = np.array([5.0, 5.0 - 2.0]), np.array([7.9, 0.7])
    discs = Discs.make(x, y, [0.8, 0.8], body=[0, 0])
    sim = Simulation(discs, LAW, 0.04, box=box, bonds=(np.array([0]), np.array([1]),
                                                       np.array([0.8])))
    rescale_box(sim, np.zeros(2, np.int64), lx, 1.1 * ly)
    s = sim.discs
    # the pair stays rigid and straddles the boundary with its centre at 0.33
    sep = min_image_array(s.x[:1] - s.x[1:], s.y[:1] - s.y[1:], sim.box)
    np.testing.assert_allclose(np.ravel(sep), [0.0, -0.8], atol=1e-12)
    centre = 0.5 * ((s.y[0] - sim.box[LY]) + s.y[1])
    assert centre == pytest.approx(0.33, rel=1e-12)


def test_rescale_moves_fragments_rigidly_across_the_sheared_boundary():
    """A bonded pair straddling the sheared boundary (image offset 3.1, jump 0.05) and
    loose discs: after the box height grows by 10 % the pair keeps its separation and its
    relative velocity (jump counted), its centre of mass is scaled with the box, a loose
    disc's y is scaled, and the disc taken across the boundary is wrapped with the offset
    and the jump."""
    lx, ly, rate = 10.0, 8.0, 0.05 / 8.0
    box = lees_edwards(lx, ly, 3.1, rate * ly)
    # disc 0 just below the top, disc 1 its bonded partner just above the bottom (image
    # below shifted by the offset); disc 2 loose, high up; disc 3 loose, low
    x = np.array([5.0, 5.6 - 3.1, 2.0, 7.0])  # disc 1's image above at (5.6, 8.3)
    y = np.array([7.5, 0.3, 7.9, 1.0])
    vx = np.array([0.02, 0.02 - 0.05 + 0.001, 0.0, 0.0])
    discs = Discs.make(x, y, [1.0, 1.0, 1.0, 1.0], vx=vx, body=np.arange(4))
    sim = Simulation(discs, LAW, 0.04, box=box, bonds=(np.array([0]), np.array([1]),
                                                       np.array([1.0])))
    sep0 = min_image_array(discs.x[:1] - discs.x[1:2], discs.y[:1] - discs.y[1:2], box)
    dv0 = discs.vx[0] - discs.vx[1] - box[JUMP]  # 1's image above carries the jump
    labels = FragmentLabels()(sim)
    assert labels.tolist() == [0, 0, 1, 2]
    rescale_box(sim, labels, lx, 1.1 * ly, rate)
    s = sim.discs
    sep1 = min_image_array(s.x[:1] - s.x[1:2], s.y[:1] - s.y[1:2], sim.box)
    np.testing.assert_allclose(np.ravel(sep1), np.ravel(sep0), atol=1e-12)
    # the pair's centre (unwrapped: disc 1 taken to its image above) scales with L_y
    assert 0.5 * (s.y[0] + (s.y[1] + sim.box[LY] if s.y[1] < 4 else s.y[1])) == \
        pytest.approx(1.1 * 0.5 * (7.5 + 8.3), rel=1e-12)
    crossing = np.floor((s.y[0] - s.y[1]) / sim.box[LY] + 0.5)
    assert crossing == 1  # still straddling; its relative velocity is that of a rigid body
    assert s.vx[0] - s.vx[1] - crossing * sim.box[JUMP] == pytest.approx(dv0, abs=1e-15)
    assert s.vx[0] == 0.02  # disc 0 lies in the image of the pair's centre
    assert s.y[3] == pytest.approx(1.1, rel=1e-12) and s.x[3] == 7.0
    assert s.y[2] == pytest.approx(1.1 * 7.9, rel=1e-12)
    assert sim.box[JUMP] == pytest.approx(rate * 1.1 * ly) and sim.box[OFFSET] == 3.1
    assert np.all((s.y >= 0) & (s.y < sim.box[LY]) & (s.x >= 0) & (s.x < lx))


def test_profile_raised_rigidly_across_the_sheared_boundary():
    """Raising the profile by d_rate (a ramped start's step): the bonded pair straddling
    the boundary gains the profile's velocity at its centre of mass (y_c = 7.9, in the
    image of disc 0) as one rigid body, its relative velocity with the jump counted kept
    to round-off; loose discs gain d_rate (y - L/2) at their own y; the jump gains d_rate
    L_y."""
    lx, ly, rate, d_rate = 10.0, 8.0, 0.05 / 8.0, 0.01
    box = lees_edwards(lx, ly, 3.1, rate * ly)
    x = np.array([5.0, 5.6 - 3.1, 2.0, 7.0])
    y = np.array([7.5, 0.3, 7.9, 1.0])
    vx = np.array([0.02, 0.02 - 0.05 + 0.001, 0.0, 0.0])
    discs = Discs.make(x, y, [1.0, 1.0, 1.0, 1.0], vx=vx, body=np.arange(4))
    sim = Simulation(discs, LAW, 0.04, box=box, bonds=(np.array([0]), np.array([1]),
                                                       np.array([1.0])))
    dv0 = discs.vx[0] - discs.vx[1] - box[JUMP]
    before = discs.vx.copy()
    accelerate_profile(sim, FragmentLabels()(sim), d_rate)
    s = sim.discs
    assert sim.box[JUMP] == pytest.approx((rate + d_rate) * ly, rel=1e-15)
    assert s.vx[0] - s.vx[1] - sim.box[JUMP] == pytest.approx(dv0, abs=1e-15)
    y_c = 0.5 * (7.5 + 8.3)
    assert s.vx[0] - before[0] == pytest.approx(d_rate * (y_c - ly / 2), rel=1e-12)
    assert s.vx[1] - before[1] == pytest.approx(d_rate * (y_c - ly - ly / 2), rel=1e-12)
    np.testing.assert_allclose(s.vx[2:] - before[2:], d_rate * (y[2:] - ly / 2), rtol=1e-12)
    assert np.array_equal(s.x, x) and np.array_equal(s.y, y) and not np.any(s.vy)


def test_pressure_holds_its_target_on_a_dense_packing(pressure_run):
    """Bond-free discs sheared under pressure control: over strain 1-3 the mean normal
    stress P_yy is the target within 3 block errors and within 2 %, and the box height
    moved (the control acted: sheared dense discs dilate)."""
    run, _ = pressure_run
    late = run.strain.values >= 1.0
    mean, err = block_mean(run.P_yy.values[late])
    assert abs(mean - P_TARGET) < 3 * err and abs(mean / P_TARGET - 1) < 0.02
    assert abs(run.L_y.values[-1] / run.L_y.values[0] - 1) > 1e-3
    assert str(run.control.values) == "pressure" and float(run.P_target) == P_TARGET


def test_volume_run_at_the_mean_area_gives_the_same_stresses(dense_discs, pressure_run):
    """The pressure run's state at strain 1, its box set to the run's mean height over
    strain 1-3 and held there to strain 3: shear stress, P_yy and P agree with the
    pressure run's over the same strains within 3 combined block errors. (Measured: the
    volume run's stresses are 7-10 % lower, 1.2-1.8 errors: at fixed area the pressure
    of 300 discs swings by a factor 2, at fixed pressure the area by 1 %.)"""
    run, states = pressure_run
    discs, side = dense_discs
    late = run.strain.values >= 1.0
    L_mean = float(np.mean(run.L_y.values[late]))
    state = min(states, key=lambda st: abs(st["series"][-1]["strain"] - 1.0))
    sim = Simulation(state["discs"].copy(), LAW, 0.04, box=state["sim"]["box"].copy(),
                     restart=state["sim"])
    rescale_box(sim, np.arange(discs.n), side, L_mean, RATE)
    start = {"sim": sim.checkpoint(), "discs": sim.discs, "bonds": None,
             "series": [dict(row) for row in state["series"]], "snaps": [], "snap_done": -1}
    volume = shear.run_shear(None, None, side, RATE, STRAIN, law=LAW, dt=0.04,
                             sample_strain=0.005, particle=PARTICLE, restart=start)
    assert str(volume.control.values) == "volume"
    after = volume.strain.values > state["series"][-1]["strain"]
    np.testing.assert_allclose(volume.L_y.values[after], L_mean, rtol=1e-12)
    for name in ("shear_stress", "P_yy", "P"):
        a, ea = block_mean(run[name].values[late])
        b, eb = block_mean(volume[name].values[after])
        assert abs(a - b) < 3 * np.hypot(ea, eb), (name, a, ea, b, eb)


def test_momentum_along_y_is_kept_under_pressure_control(dense_discs):
    """Box moves shift positions and, across the sheared boundary, v_x: p_y is untouched
    (pair forces are equal and opposite), to rounding."""
    discs, side = dense_discs
    baro = Barostat.for_run(P_TARGET, 5.0, RATE, MODULUS, 0.04)  # a busy barostat
    sim = shear.start_simulation(discs, None, side, 1e-2, LAW, 0.04)
    sim.discs.vy[:] = np.random.default_rng(3).normal(0, 1e-3, discs.n)
    p0 = sim.discs.momentum()[1]
    scale = float(np.sum(sim.discs.m * np.abs(sim.discs.vy)))
    for _ in range(200):
        sim.run(baro.every)
        baro.update(sim, 1e-2)
    assert abs(sim.discs.momentum()[1] - p0) < 1e-12 * scale
    assert sim.box[LY] != side


def test_mu_and_stress_are_the_symmetric_part(pressure_run):
    """tau = -(P_xy + P_yx)/2, mu = tau / P, I = gamma_dot D sqrt(rho / P) sample by sample."""
    r, _ = pressure_run
    np.testing.assert_allclose(r.shear_stress, -(r.P_xy + r.P_yx) / 2, rtol=1e-14)
    np.testing.assert_allclose(r.mu, r.shear_stress / r.P, rtol=1e-14)
    np.testing.assert_allclose(r.inertial, RATE * 1.2 * np.sqrt(4 / np.pi / r.P), rtol=1e-14)
