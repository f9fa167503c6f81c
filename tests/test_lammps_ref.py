"""LAMMPS reference driver: loads, reproduces the analytic restitution, runs bonded.

These tests must fail (never skip) when LAMMPS cannot be loaded: LAMMPS is the
project's validation reference.
"""

import numpy as np

from crush.dev import lammps_ref


def triangular_lattice(nx, ny, spacing=1.0):
    """nx*ny points of a triangular lattice and its nearest-neighbour pairs (0-based)."""
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    x = np.stack([(i + 0.5 * (j % 2)) * spacing, j * spacing * np.sqrt(3) / 2], -1)
    x = x.reshape(-1, 2)
    diff = x[:, None, :] - x[None, :, :]
    r = np.linalg.norm(diff, axis=-1)
    a, b = np.nonzero(np.triu(r <= 1.005 * spacing, k=1))
    return x, np.stack([a, b], 1)


def test_load_lammps():
    make = lammps_ref.load_lammps()
    lmp = make()
    try:
        assert lmp.version() >= 20250000
        for kind, style in [("pair", "granular"), ("bond", "bpm/spring"),
                            ("atom", "bpm/sphere"), ("fix", "nve/sphere")]:
            assert lmp.has_style(kind, style), (kind, style)
    finally:
        lmp.close()


def test_head_on_restitution():
    # Two small discs (d = 1, m = 1, reduced mass 1/2), k_n = 1, eta_n = 1:
    # e_n = exp(-pi eta / sqrt(2 m k - eta^2)) = exp(-pi).
    # Tolerance 2 %: LAMMPS velocity Verlet underestimates e_n by an error first
    # order in dt (about 1.6 % at dt = 0.005, so ~0.3 % at dt = 1e-3; measured
    # 0.2-0.4 % depending on where the contact starts within a step).
    V, dt, gap = 0.01, 1e-3, 0.005
    x = np.array([[-0.5 - gap / 2, 0.0], [0.5 + gap / 2, 0.0]])
    v = np.array([[V / 2, 0.0], [-V / 2, 0.0]])
    n_steps = int((gap / V + np.pi + 1.0) / dt)  # approach + contact (pi) + margin
    out = lammps_ref.run_binary([1.0, 1.0], [1.0, 1.0], x, v, [0.0, 0.0], dt, n_steps)
    dx = out["x"][1, 0] - out["x"][0, 0]
    assert dx > 1.0  # separated again
    e = (out["v"][1, 0] - out["v"][0, 0]) / V
    assert abs(e / np.exp(-np.pi) - 1) < 0.02
    assert np.allclose(out["v"][:, 1], 0) and np.allclose(out["omega"], 0)
    # momentum conserved
    assert abs(out["v"][:, 0].sum()) < 1e-14


def test_glancing_collision_conserves_angular_momentum():
    # Unequal discs with spin: total angular momentum sum m (x cross v) + I omega is
    # conserved only if LAMMPS uses I = m d^2 / 8 and omega is about +z as we pass it.
    d = np.array([1.0, 1.4])
    m = np.array([1.0, 1.96])
    x = np.array([[-0.6, 0.0], [0.6, 0.5]])
    v = np.array([[0.3, 0.0], [-0.2, 0.0]])
    w = np.array([0.5, -1.0])

    def ang_mom(x, v, w):
        return (m * (x[:, 0] * v[:, 1] - x[:, 1] * v[:, 0])).sum() + (m * d**2 / 8 * w).sum()

    out = lammps_ref.run_binary(d, m, x, v, w, 1e-3, 4000)
    assert not np.allclose(out["omega"], w)  # the contact did change the spins
    assert abs(ang_mom(out["x"], out["v"], out["omega"]) - ang_mom(x, v, w)) < 1e-12
    assert np.allclose((m[:, None] * out["v"]).sum(0), (m[:, None] * v).sum(0), atol=1e-14)


def test_bonded_benchmark_runs():
    x, bonds = triangular_lattice(10, 10)
    n = len(x)
    rng = np.random.default_rng(1)
    v = 1e-3 * rng.standard_normal((n, 2))
    v -= v.mean(0)
    out = lammps_ref.run_bonded_benchmark(x, np.ones(n), np.ones(n), bonds, v,
                                          dt=0.05, n_steps=200)
    assert out["n"] == n == 100 and out["n_bonds"] == len(bonds) == 261
    assert np.isfinite(out["seconds"]) and out["seconds"] > 0
    assert np.isfinite(out["particle_steps_per_s"]) and out["particle_steps_per_s"] > 0
    assert out["natoms_after"] == n and out["bonds_after"] == len(bonds)
    assert np.allclose(out["momentum_after"], out["momentum_before"], atol=1e-12)
