"""Two-body collisions of crushable particles and their fragments."""

import numpy as np
import pandas as pd
import pytest

from crush import analysis as A
from crush import packing as P
from crush.collision import assemble, run_collision
from crush.engine import LEDGER
from crush.kernels.fragments import label_fragments, mean_fragment_sizes
from crush.observables import collision_end
from crush.params import ContactLaw


@pytest.fixture(scope="module")
def particles():
    """Two independently seeded bonded particles of N = 100 (D = 13.6 d)."""
    out = []
    for seed in (0, 1):
        relaxed, _ = P.relax(P.place(100, seed))
        out.append((relaxed, P.detect_bonds(relaxed)))
    return out


def _collide(particles, V, b, **kw):
    (pa, ba), (pb, bb) = particles
    return run_collision(pa, ba, pb, bb, V, b, t_max=2.0 * pa.D / V, **kw)


@pytest.fixture(scope="module")
def runs(particles):
    return {(V, b): _collide(particles, V, b) for V in (0.003, 0.06) for b in (0.0, 0.6)}


def test_assembly_is_in_centre_of_mass_frame(particles):
    (pa, ba), (pb, bb) = particles
    discs, bonds = assemble(pa, ba, pb, bb, V=0.01, b=0.3)
    p = discs.momentum()
    assert np.allclose(p, 0.0, atol=1e-12)
    va = np.mean(discs.vx[discs.body == 0])
    vb = np.mean(discs.vx[discs.body == 1])
    assert va - vb == pytest.approx(0.01, rel=1e-12)
    assert bonds[0].size == ba[0].size + bb[0].size
    with pytest.raises(ValueError):
        assemble(pa, ba, pb, bb, V=-0.01, b=0.3)
    with pytest.raises(ValueError):
        assemble(pa, ba, pb, bb, V=0.01, b=1.2)


def test_slow_collision_breaks_few_bonds_fast_breaks_many(runs):
    """Well below the threshold (V = 3e-3 << 1e-2) few bonds break (< 5 %); well above
    (V = 6e-2) a large part does (> 25 %). Bounds from the paper's Fig. 3 shape: ~0 below
    V_c, tens of per cent at a few V_c."""
    assert float(runs[0.003, 0.0].broken_fraction) < 0.05
    assert float(runs[0.06, 0.0].broken_fraction) > 0.25


def test_broken_fraction_falls_with_impact_parameter(runs):
    """At fixed V a glancing collision (b = 0.6 D) breaks fewer bonds than a head-on one."""
    assert float(runs[0.06, 0.6].broken_fraction) < float(runs[0.06, 0.0].broken_fraction)


def test_restitution_observables(runs):
    """Every run's largest fragments touched; those that ended say how, and have e and e~
    from that end. Below the threshold the particles bounce apart with e~ in [0, 1]
    (Saitoh et al.) and e above the constituents' e_n (paper Fig. 4a); a head-on run that
    separated has e >= 0 (its centres move apart); e of a glancing run may be negative
    (the line of centres turns). Above the threshold the N = 100 head-on run is ground
    down and still rearranging at t_max = 2 D/V: no e."""
    for (V, b), ds in runs.items():
        assert int(ds.touched) == 1
        reason = ds.end_reason.item()
        assert reason in ("separated", "settled", "t_max")
        ended = reason != "t_max"
        assert np.isfinite(float(ds.e)) == ended and np.isfinite(float(ds.e_tilde)) == ended
        if ended:
            assert float(ds.t_contact_end) == float(ds.t[-1])
        if reason == "separated" and b == 0.0:
            assert float(ds.e) >= 0.0 and float(ds.e_tilde) >= 0.0
        if V < 0.01:
            assert reason == "separated" and 0.0 <= float(ds.e_tilde) <= 1.0
    assert float(runs[0.003, 0.0].e) > 0.0432
    assert runs[0.06, 0.0].end_reason.item() == "t_max"
    # the packings' centres of mass sit slightly off their circles' centres: n(0) is not
    # exactly along x
    assert float(runs[0.003, 0.0].V_n) == pytest.approx(0.003, rel=1e-2)


def test_run_ends_where_its_own_series_says(runs):
    """The run's online end (checked sample by sample on the last window) is the end that
    ``collision_end`` finds scanning the whole recorded series: same sample, same reason."""
    for ds in runs.values():
        k, reason = collision_end(ds.t.values, ds.contacts_between_largest.values,
                                  ds.v_n_largest.values, ds.n_bond.values,
                                  float(ds.end_window), float(ds.settle_tolerance) * float(ds.V))
        assert reason == ds.end_reason.item()
        assert k == ds.sizes["t"] - 1


def test_momentum_and_dissipation(runs):
    """Momentum of the two bodies stays zero, and by the end energy has been dissipated."""
    for ds in runs.values():
        dissipated = sum(ds[k].values[-1] for k in LEDGER)
        assert dissipated > 0.0
        total_px = ds.com_vx.values @ np.ones(2)  # equal masses: sum of COM velocities ~ 0
        assert np.max(np.abs(total_px)) < 1e-3 * float(ds.V)


#: (law, bound on |E0 - sum of channels| / E0 over the run), measured at dt = 0.04 on
#: these N = 100 particles at V = 0.02, b = 0.3 D: 1.0e-3 with the paper's law, 1.1e-3
#: with unequal parameters, 5.5e-3 with the dashpots off (82 % of the bonds break, and a
#: break is a jump of the force that the Verlet kicks take half a step early), 5e-4 with
#: the dashpots off and unbreakable bonds (first order in dt: 2.6e-4 at dt = 0.02)
BUDGETS = [
    (ContactLaw(), 3e-3),
    (ContactLaw(k_t=0.7, eta_t=0.4, F0_n=4e-3, F0_t=7e-3), 3e-3),
    (ContactLaw(eta_n=0.0, eta_t=0.0), 1.5e-2),
    (ContactLaw(eta_n=0.0, eta_t=0.0, F0_n=1e3, F0_t=1e3), 1.5e-3),
]


@pytest.mark.parametrize("law, bound", BUDGETS)
def test_energy_budget_closes(particles, law, bound):
    """The channels, each accumulated from the power of its force (kinetic energy of the
    centres of mass and internal, elastic energy, the two dashpots, Coulomb sliding, the
    energy released by breaking bonds), add up to the initial energy at every sample to
    ``bound`` (docs/model.md, Energy budget). With the dashpots off they dissipate exactly
    nothing."""
    (pa, ba), (pb, bb) = particles
    V = 0.02
    ds = run_collision(pa, ba, pb, bb, V, 0.3, law=law, t_max=2.0 * pa.D / V)
    e0 = float(ds.energy_initial)
    channels = (ds.kinetic_energy_com + ds.kinetic_energy_internal + ds.bond_energy
                + ds.contact_energy + sum(ds[k] for k in LEDGER))
    np.testing.assert_allclose(e0 - channels, ds.energy_error, rtol=0, atol=1e-12 * e0)
    assert np.max(np.abs(ds.energy_error.values)) < bound * e0
    assert float(ds.energy_closing_error) == pytest.approx(float(ds.energy_error[-1]) / e0)
    shares = sum(float(ds[k]) for k in ds.data_vars if k.startswith("share_"))
    assert shares + float(ds.energy_closing_error) == pytest.approx(1.0, abs=1e-12)
    for k in LEDGER[:2]:  # dashpots: sums of eta v^2 dt, never decreasing
        assert np.all(np.diff(ds[k].values) >= 0.0), k
        if law.eta_n == 0.0:
            assert np.all(ds[k].values == 0.0), k
    if law.F0_n > 1.0:  # unbreakable
        assert np.all(ds.released_by_breaks.values == 0.0)
    else:
        assert float(ds.released_by_breaks[-1]) > 0.0


def test_run_records_units_and_break_log(runs):
    ds = runs[0.06, 0.0]
    for name, var in ds.variables.items():
        assert "units" in var.attrs and "long_name" in var.attrs, name
    n_broken = int(ds.n_bond_initial) - int(ds.n_bond_final)
    assert ds.sizes["break"] == n_broken
    crit = ds.break_normal.values + ds.break_tangential.values
    assert np.all(crit >= 1.0)


def test_sampling_goes_on_after_a_snapshot_between_samples(particles):
    """A snapshot at a step that is not a sample step leaves the sampling grid as it is:
    the series has a sample every sample_dt up to the end, and the end rule still works
    (the run stops well before t_max)."""
    (pa, ba), (pb, bb) = particles
    V = 0.02
    t_max = 4.0 * pa.D / V
    ds = run_collision(pa, ba, pb, bb, V, 0.0, t_max=t_max, snapshot_times=[0.0, 37.3])
    steps = np.diff(ds.t.values[:-1])
    np.testing.assert_allclose(steps, 1.0, atol=1e-9)
    assert int(ds.reached_t_max) == 0 and float(ds.t[-1]) < 0.5 * t_max


def test_snapshots_and_t_max(particles):
    (pa, _), _ = particles
    V = 0.02
    ds = _collide(particles, V, 0.6, snapshot_times=[0.0, 0.5 * pa.D / V])
    assert ds.sizes["snapshot"] == 2
    assert np.allclose(ds.snapshot_time, [0.0, 0.5 * pa.D / V], atol=0.05)
    short = run_collision(*particles[0], *particles[1], V, 0.0, t_max=50.0)
    assert int(short.reached_t_max) == 1 and short.end_reason.item() == "t_max"


def test_run_cut_at_t_max_has_no_restitution(particles):
    """A run cut at t_max while the bodies still press on each other writes NaN for e, e~
    and t_c, with the reason, and says it reached t_max; the table keeps its row, the
    means over samples leave its e out."""
    ds = run_collision(*particles[0], *particles[1], 0.02, 0.0, t_max=150.0)  # touch at 100
    assert ds.end_reason.item() == "t_max" and int(ds.reached_t_max) == 1
    assert int(ds.in_contact_at_end) == 1 and int(ds.contacts_between_largest[-1]) > 0
    for name in ("e", "e_tilde", "t_contact_end"):
        assert np.isnan(float(ds[name])) and "t_max" in ds[name].attrs["comment"]
    assert np.isfinite(float(ds.V_n))
    row = A.collision_row(ds)
    assert row["end_reason"] == "t_max"
    table = pd.DataFrame([row, {**row, "e": 0.5, "e_tilde": 0.4, "end_reason": "separated",
                                "sample": 1}])
    means = A.seed_means(table)
    assert means["e"].iloc[0] == 0.5 and means["e_count"].iloc[0] == 1
    assert means["n_samples"].iloc[0] == 2


def test_impact_parameter_is_offset_of_centres_of_mass(particles):
    """b is measured between the bodies' centres of mass (not their circles' centres,
    from which a packing's centre of mass is off by a fraction of d)."""
    (pa, ba), (pb, bb) = particles
    for b in (0.0, 0.3):
        discs, _ = assemble(pa, ba, pb, bb, V=0.01, b=b)
        com = [[np.sum(discs.m[sel] * c[sel]) / discs.m[sel].sum() for c in (discs.x, discs.y)]
               for sel in (discs.body == 0, discs.body == 1)]
        big_d = 0.5 * (pa.D + pb.D)
        assert com[0][1] - com[1][1] == pytest.approx(b * big_d, abs=1e-12)
        # the rims are apart: no inter-body pair within d_ij
        a, c = np.flatnonzero(discs.body == 0), np.flatnonzero(discs.body == 1)
        gap = np.hypot(discs.x[a, None] - discs.x[c], discs.y[a, None] - discs.y[c])
        assert np.all(gap > 0.5 * (discs.d[a, None] + discs.d[c]))


def _brute_components(n, bi, bj):
    adj = [[] for _ in range(n)]
    for a, b in zip(bi, bj):
        adj[a].append(b)
        adj[b].append(a)
    seen, comps = [-1] * n, []
    for s in range(n):
        if seen[s] >= 0:
            continue
        stack, comp = [s], []
        seen[s] = len(comps)
        while stack:
            v = stack.pop()
            comp.append(v)
            for w in adj[v]:
                if seen[w] < 0:
                    seen[w] = len(comps)
                    stack.append(w)
        comps.append(sorted(comp))
    return comps


@pytest.mark.parametrize("seed", range(5))
def test_fragments_match_brute_force_graph_search(seed):
    rng = np.random.default_rng(seed)
    n = 300
    m = rng.integers(0, 400)
    bi, bj = rng.integers(0, n, m), rng.integers(0, n, m)
    labels, sizes = label_fragments(n, bi, bj)
    brute = _brute_components(n, bi.tolist(), bj.tolist())
    ours = sorted(sorted(np.flatnonzero(labels == f).tolist()) for f in range(sizes.size))
    assert ours == sorted(brute)
    assert sizes.sum() == n
    k_mean, k_weighted = mean_fragment_sizes(sizes)
    assert k_mean == pytest.approx(n / len(brute))
    assert k_weighted == pytest.approx(sum(len(c) ** 2 for c in brute) / n)


def test_overlap_limit_grows_with_the_impact_speed():
    """An impact at V presses discs by up to ~1.4 V d (0.10-0.11 d at V = 0.08): the
    collision's blow-up limit is the engine's 0.1 d up to V = 0.04 and 2.5 V above."""
    from crush.engine import overlap_limit

    assert overlap_limit(0.004) == 0.1 and overlap_limit(0.04) == 0.1
    assert overlap_limit(0.08) == pytest.approx(0.2)


def test_collision_records_fragments(runs):
    """The run's fragment table accounts for every disc, and the binned distribution for
    every fragment but the bodies' largest."""
    for ds in runs.values():
        assert int(ds.fragment_size.sum()) == ds.sizes["disc"]
        assert int(ds.fragment_is_largest.sum()) == 2
        assert int(ds.fragments_in_bin.sum()) == int(ds.n_fragments) - 2
        assert 0.0 < float(ds.largest_fraction) <= 1.0
    assert float(runs[0.003, 0.0].largest_fraction) > float(runs[0.06, 0.0].largest_fraction)


def test_a_collision_extended_from_its_end_state_is_one_long_run(particles, tmp_path):
    """A run cut at t_max = 0.6 D/V + 0.37 (its end off the sampling grid, bonds still
    breaking), its end state written to a file and read back, extended to 2 D/V with a
    snapshot past the first end: bitwise the run made to 2 D/V at once. A run that ended by
    its end rule has no end state to extend."""
    import xarray as xr

    from crush import io
    from crush.observables import T_MAX

    (pa, ba), (pb, bb) = particles
    V, D = 0.06, pa.D
    kw = dict(V=V, b=0.0, sample_dt=1.0)
    long = run_collision(pa, ba, pb, bb, t_max=2.0 * D / V,
                         snapshot_times=(0.5 * D / V, 1.5 * D / V), **kw)
    short_ends = []
    short = run_collision(pa, ba, pb, bb, t_max=0.6 * D / V + 0.37, at_end=short_ends.append,
                          snapshot_times=(0.5 * D / V,), **kw)
    assert short.end_reason.item() == T_MAX and float(short.t[-1]) % 1.0 > 0.3
    path = tmp_path / "end.ckpt"
    io.write_checkpoint(path, short_ends[0], {"run": "short"})
    state, why = io.read_checkpoint(path, {"run": "short"})
    assert state is not None, why
    extended = run_collision(pa, ba, pb, bb, t_max=2.0 * D / V, restart=state,
                             snapshot_times=(0.5 * D / V, 1.5 * D / V), **kw)
    xr.testing.assert_identical(extended, long)
    assert long.sizes["snapshot"] == 2
    assert int(long.n_bond[-1]) < int(short.n_bond[-1])  # bonds broke in the extension
    with pytest.raises(ValueError, match="past t_max"):
        run_collision(pa, ba, pb, bb, t_max=0.3 * D / V, restart=state, **kw)
    glancing = []
    done = run_collision(pa, ba, pb, bb, t_max=3.0 * D / V, at_end=glancing.append,
                         **{**kw, "b": 0.6})
    assert done.end_reason.item() == "separated"  # before t_max: nothing to extend
    with pytest.raises(ValueError, match="ended by its end rule"):
        run_collision(pa, ba, pb, bb, t_max=6.0 * D / V, restart=glancing[0],
                      **{**kw, "b": 0.6})
