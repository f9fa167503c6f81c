"""Many crushable particles under Lees-Edwards shear (crush.shear): the setup, the start on
the shear profile, fragment statistics, resuming from a checkpoint, and the paper's trend
(more breakage at a higher rate)."""

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from crush import io, plan, shear
from crush.kernels.geometry import JUMP, OFFSET, lees_edwards, min_image_array
from crush.packing import bonded_particle
from crush.plan import particle_diameter

N, M, PHI_M = 160, 8, 0.82  # 8 circles jam near 0.79-0.80 (20 near 0.82-0.83)


@pytest.fixture(scope="module")
def particles():
    return [bonded_particle(N, 100 + k)[:2] for k in range(M)]


@pytest.fixture(scope="module")
def system(particles):
    return shear.setup(particles, PHI_M, seed=1, settle_time=200.0)


def test_setup_reaches_the_macroscopic_fraction_with_particles_pressing(particles, system):
    """The box has the side of phi_M exactly; no disc overlaps by more than 2 % of d (the
    overlaps of particles pressed at P ~ 1e-4 k_n are ~1e-2 d); the pressure is positive
    (the particles touch and press); almost all bonds survive (under 3 %); at rest."""
    discs, bonds, springs, side, info = system
    D = particle_diameter(N, 0.8)
    assert side == pytest.approx(np.sqrt(M * np.pi * D**2 / 4 / PHI_M), rel=1e-12)
    assert shear.macroscopic_fraction(particles, side) == pytest.approx(PHI_M, rel=1e-12)
    assert np.all((discs.x >= 0) & (discs.x < side) & (discs.y >= 0) & (discs.y < side))
    assert info["max_overlap"] < 0.02
    assert info["P_settled"] > 0
    assert info["bonds_after_setup"] >= 0.97 * info["bonds_initial"]
    assert bonds[0].size == info["bonds_after_setup"]
    assert not np.any(discs.vx) and not np.any(discs.vy) and not np.any(discs.w)
    assert springs[2].size > bonds[0].size // 2  # bonds and contacts carry their springs


def test_shear_starts_from_the_setup_stress(system):
    """Nothing is released at strain 0: the first sample of a run (at a vanishing rate, so
    that neither the profile's kinetic stress nor the dashpots count) has the stress that
    the setup ended with, tangential springs included (to 1e-6 of P). Started without the
    springs it would not: the friction the setup built up would be dropped (measured on
    this system: P_xy = 1.53e-6 k_n with the springs, 1.18e-6 without, P = 2.19e-6)."""
    from crush.engine import Simulation
    from crush.observables import stress_tensor

    discs, bonds, springs, side, _ = system
    box = lees_edwards(side, side, 0.0, 0.0)
    at_rest = Simulation(discs.copy(), bonds=bonds, springs=springs, box=box, dt=0.04)
    p = stress_tensor(at_rest, side * side)
    run = shear.run_shear(discs, bonds, side, 1e-12, 1e-12 * 0.04, springs=springs,
                          sample_strain=1e-12 * 0.04)
    scale = 1e-6 * abs(0.5 * (p[0, 0] + p[1, 1]))
    assert abs(float(run.P_xy[0]) - p[0, 1]) < scale
    assert abs(float(run.P[0]) - 0.5 * (p[0, 0] + p[1, 1])) < scale
    dropped = shear.run_shear(discs, bonds, side, 1e-12, 1e-12 * 0.04,
                              sample_strain=1e-12 * 0.04)
    assert abs(float(dropped.P_xy[0]) - p[0, 1]) > 100 * scale


@pytest.fixture(scope="module")
def pressed(particles):
    """The particles pressed to P = 5e-5 k_n and settled until at rest."""
    return shear.setup(particles, seed=1, P_target=5e-5, settle_window=100.0)


def test_setup_pressed_to_a_pressure_ends_at_rest_at_that_pressure(particles, pressed):
    """The last two settling windows have a mean pressure within 5 % of the target, the
    kinetic energy at the end is below 1e-3 P L^2, the box's fraction is the one reported,
    at most 3 % of the bonds broke, and the trace of the windows is in the result."""
    discs, bonds, _, side, info = pressed
    trace = info["settle_trace"]
    assert trace.shape[0] >= 2 and np.all(np.diff(trace[:, 0]) > 0)
    np.testing.assert_array_less(np.abs(trace[-2:, 2] / 5e-5 - 1), 0.05)
    assert info["P_settled"] == trace[-1, 2] and info["P_target"] == 5e-5
    assert info["kinetic_settled"] <= 1e-3 * 5e-5 * side**2
    assert info["phi_M"] == pytest.approx(shear.macroscopic_fraction(particles, side), rel=1e-12)
    assert info["phi_M"] > info["phi_M_quenched"]  # compressed from the placement
    assert info["bonds_after_setup"] >= 0.97 * info["bonds_initial"]
    assert bonds[0].size == info["bonds_after_setup"]
    assert not np.any(discs.vx) and not np.any(discs.vy) and not np.any(discs.w)


def test_setup_not_at_rest_in_time_is_an_error(particles):
    with pytest.raises(shear.SetupError, match="not at rest"):
        shear.setup(particles, seed=1, P_target=5e-5, settle_window=20.0, settle_max_time=30.0)


def test_setup_rejects_bad_parameters(particles):
    with pytest.raises(ValueError, match="exactly one"):
        shear.setup(particles, 0.8, seed=0, P_target=5e-5)
    with pytest.raises(ValueError, match="exactly one"):
        shear.setup(particles, seed=0)
    with pytest.raises(ValueError, match="P_target"):
        shear.setup(particles, seed=0, P_target=-1.0)
    with pytest.raises(ValueError, match="phi_M"):
        shear.setup(particles, 1.2, seed=0)
    with pytest.raises(ValueError, match="compress_speed"):
        shear.setup(particles, 0.8, seed=0, compress_speed=0.0)


def test_start_moves_every_particle_rigidly_on_the_profile(system):
    """Every bonded pair has zero relative velocity once the Lees-Edwards jump is counted
    for pairs across the sheared boundary, and each particle's centre moves at
    rate (y_c - L/2)."""
    discs, (bi, bj, _), _, side, _ = system
    d = discs.copy()
    rate = 1e-3
    shear.com_profile_velocities(d, rate, side)
    box = lees_edwards(side, side, 0.0, rate * side)
    dy = d.y[bi] - d.y[bj]
    crossing = np.floor(dy / side + 0.5)
    assert np.any(crossing != 0), "no particle straddles the sheared boundary in this setup"
    dvx = d.vx[bi] - d.vx[bj] - crossing * box[JUMP]
    np.testing.assert_allclose(dvx, 0.0, atol=1e-15)
    centres = shear.body_centres(d, side)
    for k in range(M):
        inside = (d.body == k) & (np.abs(d.y - centres[k, 1]) < 0.25 * side)
        np.testing.assert_allclose(d.vx[inside], rate * (centres[k, 1] - side / 2), rtol=1e-12)
    dx, _ = min_image_array(d.x[bi] - d.x[bj], dy, box)
    assert np.all(np.abs(dx) < 2.0)  # bonded partners stay neighbours in the minimum image


def test_blow_up_overlap_grows_with_the_speed_particles_meet_at(system):
    """Particles whose centres lie D apart start at rate D relative to each other: the
    run's blow-up overlap is the engine's for impacts at that speed (0.1 d while slow, 2.5
    rate D above), with D the largest particle's area-equivalent diameter, the same at the
    start and on a restart whose discs have moved."""
    from crush.engine import Discs, overlap_limit
    from crush.params import OVERLAP_LIMIT

    two = Discs.make(np.zeros(5), np.arange(5.0), np.array([1.0, 1.2, 1.4, 1.0, 1.0]),
                     body=np.array([0, 0, 0, 1, 1]))
    assert shear.impact_speed(two, 0.01) == pytest.approx(0.01 * np.sqrt(1 + 1.44 + 1.96))
    moved = two.copy()
    moved.x[:] += np.arange(5.0) ** 2
    assert shear.impact_speed(moved, 0.01) == shear.impact_speed(two, 0.01)
    discs, bonds, springs, side, _ = system
    D = np.sqrt(np.bincount(discs.body, weights=discs.d**2).max())
    for rate in (1e-4, 0.2 / D):
        sim = shear.start_simulation(discs, bonds, side, rate, springs=springs)
        assert sim.limits.overlap_limit == overlap_limit(rate * D)
    slow = shear.start_simulation(discs, bonds, side, 1e-4, springs=springs)
    assert slow.limits.overlap_limit == OVERLAP_LIMIT
    fast = shear.start_simulation(discs, bonds, side, 1e-4, springs=springs, impact_rate=0.2 / D)
    assert fast.limits.overlap_limit == pytest.approx(0.5)


def test_fragment_stats_by_hand():
    """Discs 0-1-2 bonded (masses 1, 1, 1.96), disc 3 alone (1.96): fragments of 3 and 1
    discs; <k> = 2, mass-weighted <k> = (3.96 * 3 + 1.96 * 1) / 5.92."""
    from crush.kernels.fragments import label_fragments
    from crush.observables import fragment_stats

    labels, _ = label_fragments(n=4, bi=np.array([0, 1]), bj=np.array([1, 2]))
    k_mean, k_mass, sizes = fragment_stats(labels, np.array([1.0, 1.0, 1.96, 1.96]))
    assert sizes.tolist() == [3, 1]
    assert k_mean == 2.0
    assert k_mass == pytest.approx((3.96 * 3 + 1.96) / 5.92, rel=1e-14)


def test_samples_with_and_without_load_are_one_table_in_the_state_file(system, tmp_path):
    """A sample at P <= 0 (no contact: mu and the inertial number undefined, NaN) has the
    value types of a sample under load, so a run's series is kept in its state file as one
    table of records and read back as it was. (A fixed box unloads to P ~ 0 late in a slow
    run; with a NaN of another type the series became a group per sample, and the state of
    a run at 10^-4.5 took minutes to write.)"""
    import netCDF4

    from crush.engine import Simulation
    from crush.statefile import read_state, write_state

    discs, bonds, springs, side, _ = system

    def scaled(factor):  # the system's discs at rest, positions and box times ``factor``
        out = discs.copy()
        for field in (out.x, out.y):
            field *= factor
        for field in (out.vx, out.vy, out.w):
            field[:] = 0.0
        return out, lees_edwards(factor * side, factor * side, 0.0, 0.0)

    pressed, box = scaled(0.97)  # every contact and bond pressed by 3 %
    loaded = Simulation(pressed, bonds=bonds, box=box, dt=0.04)
    apart, box = scaled(3.0)  # three diameters apart or more: no contact
    unloaded = Simulation(apart, box=box, dt=0.04)
    samples = [shear.observe(sim, 0.0, particle=(12.0, 0.9)) for sim in (loaded, unloaded)]
    assert samples[0]["P"] > 0 and np.isfinite(samples[0]["mu"])
    assert samples[1]["P"] <= 0 and np.isnan(samples[1]["mu"]) and np.isnan(samples[1]["inertial"])
    assert [type(v) for v in samples[0].values()] == [type(v) for v in samples[1].values()]
    path = tmp_path / "state.ckpt"
    write_state(path, {"series": samples}, {"run": "test"})
    with netCDF4.Dataset(path) as ds:
        assert ds["series"].getncattr("crush_kind") == "list:records"
    state, _ = read_state(path)
    for back, sample in zip(state["series"], samples):
        assert list(back) == list(sample)
        for name, value in sample.items():
            np.testing.assert_array_equal(back[name], value)
            assert type(back[name]) is type(value), name


@pytest.mark.parametrize("control, ramp_strain",
                         [("volume", 0.0), ("pressure", 0.0), ("volume", 0.04)])
def test_resumed_run_equals_the_uninterrupted_run(system, tmp_path, control, ramp_strain):
    """Interrupted after a checkpoint, then resumed from the file: the dataset is identical
    (bitwise) to the run that never stopped, snapshots included, bonds breaking, at fixed
    volume, with the box following the pressure (updated every 5 steps), and interrupted
    within a ramp of the rate (300 steps, the checkpoint at step 237)."""
    from crush.barostat import Barostat

    discs, bonds, springs, side, _ = system
    baro = None if control == "volume" else Barostat(5e-5, 10.0, 10**-2.5, 1e-2, 5)
    kw = dict(rate=10**-2.5, strain_end=0.06, sample_strain=0.01, snapshot_strains=(0.0, 0.05),
              barostat=baro, ramp_strain=ramp_strain)
    whole = shear.run_shear(discs, bonds, side, springs=springs, **kw)

    path = tmp_path / "run.ckpt"
    key = {"run": "test"}
    saved = []

    def checkpoint(state):
        io.write_checkpoint(path, state, key)
        saved.append(state["sim"]["t"])
        if len(saved) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        shear.run_shear(discs, bonds, side, springs=springs, checkpoint=checkpoint,
                        checkpoint_every_s=0.0, **kw)
    state, why = io.read_checkpoint(path, key)
    assert state is not None, why
    assert io.read_checkpoint(path, {"run": "other"})[0] is None
    resumed = shear.run_shear(None, None, side, restart=state, **kw)
    xr.testing.assert_identical(resumed, whole)
    assert len(saved) == 3 and whole.sizes["snapshot"] == 2
    assert int(whole.n_bond[-1]) < int(whole.n_bond[0])  # bonds broke on the way
    assert (np.ptp(whole.L_y.values) > 0) == (control == "pressure")
    assert 0.06 <= float(whole.strain[-1]) < 0.06 + kw["rate"] * float(whole.dt)
    np.testing.assert_allclose(whole.snapshot_strain, [0.0, 0.05], atol=kw["rate"] * 0.04)


def test_a_checkpoint_of_other_code_is_never_resumed(system, tmp_path):
    """A run killed after a checkpoint, the package's source then edited (a copy of it, one
    line added to the engine): the checkpoint's key no longer matches, the rerun says the
    checkpoint was written by other code, starts from the beginning and writes what a
    straight run writes; unedited, the same key resumes."""
    import shutil

    import crush

    discs, bonds, springs, side, _ = system
    kw = dict(rate=10**-2.5, strain_end=0.03, sample_strain=0.01)
    whole = shear.run_shear(discs, bonds, side, springs=springs, **kw)
    source = tmp_path / "crush"
    shutil.copytree(Path(crush.__file__).parent, source,
                    ignore=shutil.ignore_patterns("__pycache__"))
    assert io.code_sha256(source) == io.code_sha256()  # the copy is the package
    then = {**io.checkpoint_key([], run="test"), "code": io.code_sha256(source)}
    path = tmp_path / "run.ckpt"

    def checkpoint(state):
        io.write_checkpoint(path, state, then)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        shear.run_shear(discs, bonds, side, springs=springs, checkpoint=checkpoint,
                        checkpoint_every_s=0.0, **kw)
    assert io.read_checkpoint(path, then)[0] is not None
    with open(source / "engine.py", "a") as fh:
        fh.write("# an edit\n")
    now = {**then, "code": io.code_sha256(source)}
    assert now["code"] != then["code"]
    said = []
    ds, resumed = io.run_checkpointed(shear.run_shear, str(path), now, 1e9, log=said.append,
                                      discs=discs, bonds=bonds, side=side, springs=springs,
                                      **kw)
    assert not resumed and "written by other code" in said[0]
    xr.testing.assert_identical(ds, whole)


@pytest.mark.parametrize("rate", [1e-100, 1e-12, 0.0, float("nan")])
def test_a_run_of_more_steps_than_a_run_can_take_is_refused(system, rate):
    """A shear run longer than shear.MAX_SHEAR_STEPS (10^-12 to strain 1: 2.5e13 steps), a
    rate of 10^-100 (which looped for ever) or no rate at all is refused before it starts."""
    discs, bonds, springs, side, _ = system
    with pytest.raises(ValueError, match="shear rate"):
        shear.run_shear(discs, bonds, side, rate, 1.0, springs=springs)


def test_rate_schedule_strain_is_the_sum_of_its_steps():
    """The ramp's bookkeeping against brute force: the strain after n steps is the sum of
    rate dt over the steps taken, ``steps_to`` inverts it (the first step count that
    reaches a strain, within the ramp and after it), the rate rises in equal pieces to
    gamma_dot and stays there; an impulsive start is gamma_dot from step 0 and ends at
    ceil(strain / (gamma_dot dt)) steps."""
    rate, dt = 10**-3.5, 0.04
    ramp = shear.RateSchedule.for_run(rate, dt, 0.1, pieces=7)
    assert ramp.ramped and ramp.ramp_steps % 7 == 0
    assert ramp.ramp_steps == 7 * round(0.1 / rate / dt / 7)
    n = np.arange(ramp.ramp_steps + 40)
    rates = np.array([ramp.rate_at(k) for k in n])
    assert np.all(np.diff(rates) >= 0) and rates[0] == rate / 7
    assert np.unique(rates[:ramp.ramp_steps]).size == 7 and np.all(rates[ramp.ramp_steps:] == rate)
    brute = np.concatenate([[0.0], np.cumsum(rates * dt)])
    np.testing.assert_allclose([ramp.strain(k) for k in range(n.size + 1)], brute,
                               rtol=1e-12, atol=1e-18)
    for k in (1, 5, ramp.piece + 3, ramp.ramp_steps - 1, ramp.ramp_steps, ramp.ramp_steps + 17):
        assert ramp.steps_to(ramp.strain(k)) == k
        assert ramp.steps_to(0.5 * (brute[k - 1] + brute[k])) == k
        assert ramp.steps_to(0.7 * brute[k - 1] + 0.3 * brute[k], nearest=True) == k - 1
    changes = [ramp.next_change(k) for k in range(ramp.ramp_steps + 2)]
    assert changes[0] == ramp.piece and changes[-1] is None
    assert all(c is None or rates[c] > rates[c - 1] for c in changes)
    kick = shear.RateSchedule.for_run(rate, dt)
    assert not kick.ramped and kick.rate_at(0) == rate and kick.next_change(0) is None
    assert kick.steps_to(0.5) == int(np.ceil(0.5 / rate / dt))
    assert kick.strain(1000) == pytest.approx(1000 * rate * dt, rel=1e-15)
    with pytest.raises(ValueError, match="ramp strain"):
        shear.RateSchedule.for_run(rate, dt, -0.1)
    with pytest.raises(ValueError, match="multiple"):
        shear.RateSchedule(rate, dt, ramp_steps=101, pieces=50)


def test_ramped_start_raises_box_and_profile_together(system):
    """A ramped start begins on the profile of the first piece's rate, and the box and the
    flow follow the schedule: at every sample the image offset is the strain times the
    height (mod L_x), which would fail if the jump were left at any one rate; the kinetic
    energy relative to the current profile stays below 3 times the impulsive start's
    largest (measured: 0.154 against 0.170 k_n d^2; a box raised without the flow leaves
    the particles behind it and reaches 1.47, 9 times more); the run takes longer to the
    same strain, by the ramp's lag."""
    discs, bonds, springs, side, _ = system
    rate = 10**-2.5
    sched = shear.RateSchedule.for_run(rate, 0.04, 0.1)
    boxes, strains = [], []

    def checkpoint(state):
        boxes.append(state["sim"]["box"].copy())
        strains.append(state["series"][-1]["strain"])

    ramp = shear.run_shear(discs, bonds, side, rate, 0.08, springs=springs, sample_strain=0.01,
                           ramp_strain=0.1, checkpoint=checkpoint, checkpoint_every_s=0.0)
    kick = shear.run_shear(discs, bonds, side, rate, 0.08, springs=springs, sample_strain=0.01)
    assert float(ramp.ramp_time) == sched.ramp_steps * 0.04 and float(kick.ramp_time) == 0.0
    assert len(boxes) >= 8 and max(strains) > sched.strain(sched.ramp_steps)  # past the ramp
    for box, g in zip(boxes, strains):
        assert box[OFFSET] == pytest.approx((g * side) % side, abs=1e-9)
    assert float(ramp.strain[-1]) >= 0.08 and float(kick.strain[-1]) >= 0.08
    lag = 0.5 * (sched.ramp_steps - sched.piece) * 0.04
    assert float(ramp.t[-1]) - float(kick.t[-1]) == pytest.approx(lag, abs=0.04 * 1.01)
    assert np.all(np.diff(ramp.t.values) > 0)
    assert float(ramp.kinetic_energy.max()) < 3.0 * float(kick.kinetic_energy.max())


def test_higher_rate_breaks_more(system):
    """The paper's finding at the start of shear: at the same strain, the mean fragment
    size has fallen further at gamma_dot* = 10^-2.5 than at 10^-3.5."""
    discs, bonds, springs, side, _ = system
    fast = shear.run_shear(discs, bonds, side, 10**-2.5, 0.2, sample_strain=0.1, springs=springs)
    slow = shear.run_shear(discs, bonds, side, 10**-3.5, 0.2, sample_strain=0.1, springs=springs)
    assert fast.k_mean[0] == slow.k_mean[0]
    assert fast.k_mean[-1] < slow.k_mean[-1] < slow.k_mean[0]
    assert fast.n_bond[-1] < slow.n_bond[-1]
    for ds in (fast, slow):
        assert ds.P_xy.attrs["reduced_units"] == "k_n" and np.all(np.isfinite(ds.P_xy))
        assert float(ds.P_xy[1:].mean()) < 0  # compression-positive convention: P_xy < 0


def test_shear_series_plot_against_strain(system, tmp_path):
    """Strain is a coordinate of a shear run's series, in memory and in its file."""
    import matplotlib

    matplotlib.use("Agg")
    discs, bonds, springs, side, _ = system
    ds = shear.run_shear(discs, bonds, side, 10**-2.5, 0.02, springs=springs)
    assert "strain" in ds.coords and ds.strain.dims == ("t",)
    path = io.write_dataset(ds, tmp_path / "run.nc", {}, 0, "test")
    lines = io.open_dataset(path).P_xy.plot(x="strain")
    assert "strain" in lines[0].axes.get_xlabel()
    assert "[k_n]" in lines[0].axes.get_ylabel()


@pytest.mark.parametrize("control", ["volume", "pressure"])
def test_a_run_extended_from_its_end_state_is_one_long_run(system, tmp_path, control):
    """A run to strain 0.045 (its end off the sampling grid), its end state written to a
    checkpoint file and read back, extended to 0.09 with a snapshot past the first end:
    bitwise the run made to 0.09 at once, with bonds breaking in the extension."""
    from crush.barostat import Barostat

    discs, bonds, springs, side, _ = system

    def baro():
        return None if control == "volume" else Barostat(5e-5, 10.0, 10**-2.5, 1e-2, 5)

    kw = dict(rate=10**-2.5, sample_strain=0.01)
    long = shear.run_shear(discs, bonds, side, springs=springs, strain_end=0.09,
                           snapshot_strains=(0.0, 0.03, 0.07), barostat=baro(), **kw)
    ends = []
    short = shear.run_shear(discs, bonds, side, springs=springs, strain_end=0.045,
                            snapshot_strains=(0.0, 0.03), barostat=baro(), at_end=ends.append,
                            **kw)
    assert short.sizes["t"] == 6  # samples at 0, 0.01, ..., 0.04 and the end at 0.045
    path = tmp_path / "end.ckpt"
    io.write_checkpoint(path, ends[0], {"run": "short"})
    state, why = io.read_checkpoint(path, {"run": "short"})
    assert state is not None, why
    extended = shear.run_shear(None, None, side, strain_end=0.09, restart=state,
                               snapshot_strains=(0.0, 0.03, 0.07), barostat=baro(), **kw)
    xr.testing.assert_identical(extended, long)
    assert int(long.n_bond[-1]) < int(short.n_bond[-1])
    with pytest.raises(ValueError, match="past strain_end"):
        shear.run_shear(None, None, side, strain_end=0.02, restart=ends[0], **kw)
    # a snapshot before the end of the run it extends, which that run did not take, would
    # be taken at the wrong strain: refused
    state, _ = io.read_checkpoint(path, {"run": "short"})
    with pytest.raises(ValueError, match="snapshot strains 0, 0.02, 0.03 lie before the restart"):
        shear.run_shear(None, None, side, strain_end=0.09, restart=state,
                        snapshot_strains=(0.0, 0.02, 0.03, 0.07), barostat=baro(), **kw)


def test_head_strain_is_one_sample_past_the_pressure_window():
    """A volume-controlled run's head ends one sampling interval past the window its P_yy
    is matched over, so that its last, off-grid sample lies outside the window; no head
    where it would not be shorter than the run, and a bad window is refused."""
    assert plan.head_strain((0.2, 1.0), 0.01, 10.0) == pytest.approx(1.01, abs=1e-15)
    assert plan.head_strain([0.01, 0.04], 0.005, 0.05) == pytest.approx(0.045, abs=1e-15)
    assert plan.head_strain((0.2, 1.0), 0.01, 1.0) is None  # the default's runs end at 1
    assert plan.head_strain((0.2, 1.0), 0.01, 1.01) is None
    with pytest.raises(ValueError, match="window"):
        plan.head_strain((1.0, 0.2), 0.01, 10.0)
    with pytest.raises(ValueError, match="sample_strain"):
        plan.head_strain((0.2, 1.0), 0.0, 10.0)
    assert plan.head_snapshots([0.0, 1.0, 10.0], 1.01) == [0.0, 1.0]
