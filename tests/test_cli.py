"""The command line a user runs first: pack and binary."""

import subprocess
import sys

import xarray as xr


def _run(*args):
    return subprocess.run([sys.executable, "-m", "crush", *args], capture_output=True,
                          text=True, timeout=600)


def test_pack_writes_a_self_describing_file(tmp_path):
    out = tmp_path / "particle.nc"
    res = _run("pack", "--n", "100", "--seed", "4", "-o", str(out))
    assert res.returncode == 0, res.stderr
    for key in ("N ", "D ", "phi", "N_bond/N", "max overlap"):
        assert key in res.stdout
    with xr.open_dataset(out) as ds:
        assert ds.attrs["seed"] == 4
        assert "crush" in ds.attrs["source"] and "git" in ds.attrs["source"]
        assert ds.attrs["config.packing.N"] == 100
        for name, var in ds.variables.items():
            assert var.attrs.get("units") and var.attrs.get("long_name"), name
        assert float(ds.max_overlap) <= 1e-6


def test_pack_rejects_bad_input(tmp_path):
    res = _run("pack", "--n", "101", "--seed", "0", "-o", str(tmp_path / "x.nc"))
    assert res.returncode == 2
    assert "N must be an even integer" in res.stderr


def test_binary_prints_restitution_and_matches_theory():
    res = _run("binary", "--d1", "1", "--d2", "1")
    assert res.returncode == 0, res.stderr
    line = next(ln for ln in res.stdout.splitlines() if ln.startswith("e_n"))
    e_n, e_theory = float(line.split()[2]), float(line.split("analytic")[1].strip(" )"))
    assert abs(e_n / e_theory - 1) < 5e-3
    assert "contact duration" in res.stdout and "spins after" in res.stdout


def test_binary_with_lammps_and_angle():
    res = _run("binary", "--d1", "1", "--d2", "1.4", "--angle", "30", "--w1", "0.01",
               "--lammps")
    assert res.returncode == 0, res.stderr
    assert "LAMMPS (same dt)" in res.stdout


def test_binary_refuses_an_unstable_time_step():
    """dt = 0.5 is far beyond the stable limit (0.083 for the paper's law): an error, not a
    number (the run would print e_n = 0.055 for a scheme that has blown up)."""
    res = _run("binary", "--dt", "0.5")
    assert res.returncode == 2
    assert "stable limit" in res.stderr and "e_n" not in res.stdout


def test_binary_head_on_prints_n_a_for_the_undefined_ratio():
    """Head-on without spin: no sliding before or after, so the tangential ratio 0/0 has
    no meaning and is printed as n/a, never as nan."""
    res = _run("binary")
    assert res.returncode == 0, res.stderr
    assert "tangential ratio = n/a" in res.stdout and "nan" not in res.stdout
