"""``python -m crush bench`` at a tiny size: both workloads, the breakdown and the roofline
lines are printed; the breakdown leaves the simulation it measures as it was."""

import re
import subprocess
import sys

import numpy as np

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
    from crush.bench import kernel_breakdown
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
