"""``python -m crush bench`` at a tiny size: both workloads, the breakdown and the roofline
lines are printed; the breakdown leaves the simulation it measures as it was; a cached
packing or shear setup is used only if it holds what its name says."""

import re
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from crush.dev import bench

TINY = ["--sizes", "200", "--steps", "50", "--threads", "1", "--no-lammps",
        "--shear-M", "8", "--shear-N", "200"]


def _bench(*args):
    return subprocess.run([sys.executable, "-m", "crush", "bench", *args], capture_output=True,
                          text=True, timeout=300)


def test_bench_prints_both_workloads_breakdown_and_roofline(tmp_path):
    res = _bench(*TINY, "--cache", str(tmp_path))
    assert res.returncode == 0, res.stderr
    out = res.stdout
    assert re.search(r"memory bandwidth [\d.]+ GB/s .*peak [\d.]+ Gflop/s", out)
    assert re.search(r"^ +200 +\d+ +[\d.]+e\+\d+$", out, re.M)  # the bonded table's row
    assert re.search(r"^shear M = 8, N = 200: 1600 discs, \d+ bonds; crush 1 thr "
                     r"[\d.]+e\+\d+ particle-steps/s$", out, re.M)
    roofline = (r"[\d.]+ ns/disc measured; memory bound [\d.]+ ns \(\d+ B at [\d.]+ GB/s\), "
                r"compute bound [\d.]+ ns \(\d+ flop at [\d.]+ Gflop/s\)")
    for name in ("pair forces", "integration"):
        assert len(re.findall(rf"^  {name}: +{roofline}$", out, re.M)) == 2, name
    assert len(re.findall(r"^  neighbour list: +[\d.]+ ns/disc \(one call", out, re.M)) == 2
    assert len(re.findall(r"^  observation: +[\d.]+ ns/disc \(one call", out, re.M)) == 1
    assert len(re.findall(r"^  sum of parts: +[\d.]+ ns/disc; whole step", out, re.M)) == 2
    assert len(re.findall(r"^  floor: +[\d.]+ ns/disc for its intact bonds .* [\d.]+ ns/disc "
                          r"for a plain kick-drift$", out, re.M)) == 2

    again = _bench(*TINY, "--cache", str(tmp_path), "--workload", "bonded", "--no-breakdown")
    assert again.returncode == 0, again.stderr
    assert "ns/disc" not in again.stdout and "shear" not in again.stdout
    assert "packed" not in again.stdout  # the packing came from the cache


def test_breakdown_leaves_the_simulation_as_it_was(triangular_patch, bonds_within):
    from crush.dev.bench import kernel_breakdown
    from crush.engine import Discs, Simulation

    pts = triangular_patch(6.0, jitter=0.02)
    n = len(pts)
    v = 1e-3 * np.random.default_rng(0).standard_normal((n, 2))
    discs = Discs.make(pts[:, 0], pts[:, 1], np.ones(n), vx=v[:, 0], vy=v[:, 1])
    sim = Simulation(discs, dt=0.04, bonds=bonds_within(pts[:, 0], pts[:, 1], np.ones(n)))
    sim.run(10)
    before = sim.checkpoint(), discs.copy()
    parts = kernel_breakdown(sim, 0.01, observe=lambda s: s.max_overlap(), observe_every=10)
    assert list(parts) == ["pair forces", "integration", "neighbour list", "observation"]
    assert all(ns > 0 and call_s > 0 for ns, call_s, _ in parts.values())
    after = sim.checkpoint(), discs
    for key, value in before[0].items():
        np.testing.assert_array_equal(after[0][key], value, err_msg=key)
    for name in ("x", "y", "vx", "vy", "w"):
        np.testing.assert_array_equal(getattr(after[1], name), getattr(before[1], name))


def _fake_packing(n, seed):
    """A bench packing file's content for N discs without the factory's relaxation: the
    placement and a few made-up bonds (the cache check reads what identifies the file)."""
    from crush import packing as P
    from crush.datasets import bonded_dataset

    placed = P.place(n, seed, bench.BENCH_PHI)
    bi, bj = np.arange(0, n - 1, 2), np.arange(1, n, 2)
    return placed, bonded_dataset(placed, bi, bj, np.ones(bi.size), bench.BENCH_U, 0.0)


@pytest.fixture
def fast_factory(monkeypatch):
    """The factory's relaxation replaced by the identity (the placement is the packing)
    and counted: ``calls`` lists the N of each packing made."""
    from crush import packing as P

    calls = []

    def relax(placed, **kwargs):
        calls.append(placed.n)
        return placed, {"max_overlap": 0.0}

    monkeypatch.setattr(P, "relax", relax)
    return calls


def test_bench_remakes_a_cached_packing_that_is_another(tmp_path, capsys, fast_factory):
    """An N = 100 packing saved under the N = 200 name gave a row labelled 200: it is
    reported, made again with 200 discs, and the file replaced; the remade file is then
    used as it is. So is a file of another seed, and one that cannot be read."""
    from crush.io import write_dataset

    path = tmp_path / "bench_N200_seed0.nc"
    _, ds = _fake_packing(100, 0)
    write_dataset(ds, path, {"packing": {"N": 100, "phi": bench.BENCH_PHI, "u": bench.BENCH_U}},
                  0, "test packing")
    packing, bonds = bench.bench_packing(200, tmp_path)
    out = capsys.readouterr().out
    assert packing.n == 200 and fast_factory == [200]
    assert f"# cache {path} holds another setup: N = 100 (wanted 200); made again" in out
    with xr.open_dataset(path) as again:
        assert again.sizes["disc"] == 200

    packing, _ = bench.bench_packing(200, tmp_path)
    assert packing.n == 200 and fast_factory == [200]  # from the cache this time
    assert "made again" not in capsys.readouterr().out

    other = tmp_path / "bench_N200_seed1.nc"
    path.replace(other)  # seed 0's packing under seed 1's name
    assert bench.bench_packing(200, tmp_path, seed=1)[0].n == 200 and len(fast_factory) == 2
    assert "seed = 0 (wanted 1)" in capsys.readouterr().out

    broken = tmp_path / "bench_N100_seed0.nc"
    broken.write_bytes(b"not a NetCDF file")
    assert bench.bench_packing(100, tmp_path)[0].n == 100 and fast_factory[-1] == 100
    assert f"# cache {broken}: unreadable" in capsys.readouterr().out


def test_bench_remakes_a_cached_shear_setup_that_is_another(tmp_path, capsys, monkeypatch):
    """A shear setup of M = 4 particles under the M = 8 name is reported and not used: the
    setup is made again (here stopped where it starts)."""
    from crush import shear

    m, n = 4, 100
    ds = xr.Dataset({"body": ("disc", np.repeat(np.arange(m), n).astype(np.int32))})
    ds.attrs.update({"seed": 0, "config.packing.N": n, "config.shear.M": m,
                     "config.shear.phi_M": bench.SHEAR_PHI_M})
    path = tmp_path / f"bench_shear_M8_N{n}_phi{bench.SHEAR_PHI_M}_seed0.nc"
    ds.to_netcdf(path, engine="netcdf4")

    class Remade(Exception):
        pass

    def setup(*args, **kwargs):
        raise Remade

    monkeypatch.setattr(bench, "bench_packing", lambda n, cache, seed=0: None)
    monkeypatch.setattr(shear, "setup", setup)
    with pytest.raises(Remade):
        bench.bench_shear_setup(8, n, tmp_path)
    out = capsys.readouterr().out
    assert f"# cache {path} holds another setup: discs = {m * n} (wanted {8 * n})" in out
    assert "M = 4 (wanted 8)" in out and "dt = None" in out
