"""Simple shear of a bond-free packing: crush's Lees-Edwards box against LAMMPS
``fix deform xy erate ... remap v`` (``crush.dev.lammps_ref.run_shear``).

Like tests/test_lammps_ref.py these fail (never skip) when LAMMPS cannot be loaded.
"""

import numba
import numpy as np
import pytest

from crush.dev import lammps_ref
from crush.dev.validate_shear import compare, divergence_strain, make_packing, run_crush, run_lammps


@pytest.fixture(autouse=True)
def serial_numba():
    """crush on one thread, like serial LAMMPS (results do not depend on it; on a
    loaded shared machine two threads can be much slower)."""
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(before)


def test_run_shear_free_flight_kinetic_tensor():
    """Tiny discs that never touch, on the profile v_x = rate (y - L/2) plus a peculiar
    velocity u, some crossing the sheared y boundary: the virial stays exactly 0 and the
    kinetic tensor is sum m u(t) u(t) / L^2 with the free-flight peculiar velocity
    u_x(t) = u_x(0) - rate u_y t (v_x is constant while the profile under the disc
    changes), u_y constant, to round-off. A crossing disc keeps this only if LAMMPS takes
    rate L off its v_x there (remap v), as crush does."""
    L, rate, side, dt, steps, every = 16.0, 1e-2, 8, 0.02, 500, 50
    g = (np.arange(side) + 0.05) * L / side  # rows at y = 0.1 and y = 14.1: crossings
    X, Y = np.meshgrid(g, g)
    x = np.column_stack([X.ravel(), Y.ravel()])
    n = len(x)
    rng = np.random.default_rng(7)
    u = 0.05 * rng.standard_normal((n, 2))
    d = np.full(n, 0.2)
    m = np.where(np.arange(n) % 2, 1.0, 1.96)
    v = u + np.column_stack([rate * (x[:, 1] - L / 2), np.zeros(n)])
    out = lammps_ref.run_shear(x, d, m, v, L, rate, dt, steps, every)
    assert out["natoms_after"] == n
    assert np.all(out["virial"] == 0.0)
    t = out["t"][:, None]
    ux = u[None, :, 0] - rate * u[None, :, 1] * t
    uy = np.broadcast_to(u[None, :, 1], ux.shape)
    want = np.stack([np.sum(m * ux * ux, 1), np.sum(m * uy * uy, 1),
                     np.sum(m * ux * uy, 1)], 1) / L**2
    assert np.allclose(out["kinetic"], want, rtol=1e-9, atol=1e-15)
    assert np.allclose(out["p_xy"], want[:, 2], rtol=1e-9, atol=1e-15)
    # some discs did cross y = L or y = 0
    y_free = x[:, 1] + u[:, 1] * steps * dt
    assert np.sum((y_free > L) | (y_free < 0)) >= 3


def test_run_shear_small_packing_tracks_crush():
    """50 discs at phi = 0.83, 300 steps at gamma_dot = 1e-2, dt = 0.02 (strain 0.06):
    the driver starts, returns finite series of the right length, shears in the right
    sense (P_xy < 0), and from the same initial state follows crush's P_xy within 5 % of
    its largest magnitude (the trajectories have not separated yet; the residual is the
    first-order contact onset of LAMMPS' integrator, a few % at this dt)."""
    x, y, d, L, info = make_packing(50, 0.83, seed=3)
    assert info["max_overlap"] < 1e-3
    rate, dt, steps, every = 1e-2, 0.02, 300, 20
    lm = run_lammps(x, y, d, L, rate, dt, steps, every)
    assert lm["natoms_after"] == 50
    for key in ("p_xy", "p_xx", "p_yy", "p", "t"):
        assert lm[key].shape == (steps // every + 1,)
        assert np.all(np.isfinite(lm[key]))
    assert np.array_equal(lm["step"], every * np.arange(steps // every + 1))
    assert np.all(np.isfinite(lm["x"])) and np.all(np.isfinite(lm["v"]))
    assert np.all(lm["p_xy"][1:] < 0)
    cr = run_crush(x, y, d, L, rate, dt, steps, every)
    scale = np.abs(cr["p_xy"]).max()
    assert np.all(np.abs(lm["p_xy"] - cr["p_xy"]) < 0.05 * scale)
    assert np.all(np.abs(lm["p"][1:] - cr["p"][1:]) < 0.05 * np.abs(cr["p"]).max())


def test_pressure_controlled_shear_tracks_crush():
    """The box height under pressure control, crush's barostat against the same Berendsen
    box rate applied to LAMMPS by change_box between runs: 100 discs at phi = 0.83,
    barely touching at the start (P_yy ~ 0), pressed to P_t = 1.2e-2 k_n with tau_p = 10,
    K = 1e-2 k_n (box moved every 10 steps), 600 steps at gamma_dot = 1e-2. The box
    shrinks by over 1 % toward the target and the two heights agree within 3e-4 of L at
    every sample (measured: 1.0e-4), P_yy within 5 % of its largest value (1.3 %), and
    both hold P_yy within 5 % of the target over the last half. A barostat that moved
    one box at another rate, scaled about another point or fed another P_yy would part
    the heights by far more (the box moves by 2e-2 L)."""
    from crush.barostat import Barostat

    x, y, d, L, info = make_packing(100, 0.83, seed=3)
    assert info["max_overlap"] < 1e-3
    rate, dt, steps, every, target = 1e-2, 0.02, 600, 10, 1.2e-2

    def barostat():
        return Barostat.for_run(target, 10.0, rate, 1e-2, dt)

    assert barostat().every == 10
    cr = run_crush(x, y, d, L, rate, dt, steps, every, barostat=barostat())
    lm = run_lammps(x, y, d, L, rate, dt, steps, every, barostat=barostat())
    assert lm["natoms_after"] == 100 and lm["l_y"].shape == cr["l_y"].shape
    assert abs(cr["p_yy"][0]) < 1e-2 * target
    assert cr["l_y"].min() < 0.99 * L and lm["l_y"].min() < 0.99 * L
    assert np.all(np.abs(cr["l_y"] - lm["l_y"]) < 3e-4 * L)
    assert np.all(np.abs(cr["p_yy"] - lm["p_yy"]) < 0.05 * np.abs(cr["p_yy"]).max())
    half = cr["t"] >= 0.5 * steps * dt
    for res in (cr, lm):
        assert abs(res["p_yy"][half].mean() / target - 1.0) < 0.05


@pytest.mark.slow
def test_sheared_packing_mean_stress_agrees_with_lammps():
    """N = 500 bond-free discs (phi = 0.83, seed 2), paper's contact law, gamma_dot =
    1e-2, dt = 0.02 in both codes, strain 3 (15000 steps; about 1 s crush on one thread,
    2 s LAMMPS):
    after dropping strain < 0.3, the means of P_xy and P = (P_xx + P_yy)/2 agree within
    3 combined standard errors.

    Tolerance: each mean's standard error is the larger of the 10- and 5-block
    estimates (blocks of 0.27 and 0.54 strain, around the stress's correlation strain, so
    the error is if anything underestimated); 3 combined errors is the usual two-sided
    ~0.3 % false-alarm bound for independent Gaussian means. The two runs start from the
    same state but separate chaotically after strain ~0.6, so only the means can agree;
    LAMMPS' first-order contact onset (the head-on e_n is ~6 % low at dt = 0.02, but e_n
    = 0.043 either way) shifts the mean far less than the error (LAMMPS at dt/2 agrees).
    Measured (seed 2): P_xy -6.59e-3 +- 1.6e-4 (crush) against -6.98e-3 +- 1.2e-4
    (LAMMPS), 2.0 errors; P 1.907e-2 +- 4.0e-4 against 1.941e-2 +- 3.0e-4, 0.7 errors.
    The early tracking (P_xy within 5 % of each other until strain 0.67) is checked too.
    """
    rate, dt = 1e-2, 0.02
    x, y, d, L, info = make_packing(500, 0.83, seed=2)
    assert info["max_overlap"] < 1e-3
    steps = int(round(3.0 / (rate * dt)))
    cr = run_crush(x, y, d, L, rate, dt, steps, 20)
    lm = run_lammps(x, y, d, L, rate, dt, steps, 20)
    res = compare(cr, lm, rate, skip_strain=0.3, n_blocks=10)
    for key in ("p_xy", "p"):
        assert res[key]["z"] < 3.0, (key, res[key])
    assert res["p_xy"]["a"][0] < 0 and res["p"]["a"][0] > 0
    assert divergence_strain(cr, lm, rate)[0] > 0.2


def test_pressure_control_needs_its_parameters():
    """A target pressure without a relaxation time, or with a modulus <= 0, is refused
    before LAMMPS starts; so is a bad target on the command line."""
    from crush.dev.validate_shear import main

    x = np.array([[1.0, 1.0], [3.0, 3.0]])
    d, m, v = np.ones(2), np.ones(2), np.zeros((2, 2))
    with pytest.raises(ValueError, match="pressure control needs"):
        lammps_ref.run_shear(x, d, m, v, 8.0, 1e-2, 0.02, 10, 5, pressure=1e-2)
    with pytest.raises(ValueError, match="pressure control needs"):
        lammps_ref.run_shear(x, d, m, v, 8.0, 1e-2, 0.02, 10, 5, pressure=1e-2,
                             barostat_time=10.0, barostat_modulus=0.0)
    with pytest.raises(SystemExit):
        main(["--pressure", "-1e-2"])


@pytest.fixture
def no_packing(monkeypatch):
    """The run stops the test if it gets as far as building a packing."""
    import crush.dev.validate_shear as vs

    def never(*args, **kwargs):
        raise AssertionError("computed despite a bad argument")

    monkeypatch.setattr(vs, "make_packing", never)


def _refused(capsys, argv):
    from crush.dev.validate_shear import main

    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err and "command:" not in captured.out
    return captured.err.strip().splitlines()[-1]


TOO_MANY = str(numba.config.NUMBA_NUM_THREADS + 1)


@pytest.mark.parametrize("option,values", [
    ("--dt", ["0"]), ("--dt", ["-0.02"]), ("--dt", ["nan"]), ("--dt", ["0.1"]),
    ("--rate", ["0"]), ("--rate", ["inf"]), ("--strain", ["0"]), ("--strain", ["nan"]),
    ("--skip-strain", ["-0.1"]), ("--skip-strain", ["5"]), ("--sample-every", ["0"]),
    ("--blocks", ["1"]), ("--tol", ["0"]), ("--tol", ["nan"]), ("--threads", ["0"]),
    ("--threads", [TOO_MANY]), ("--n", ["0"]), ("--n", ["999"]), ("--phi", ["0"]),
    ("--phi", ["1"]), ("--phi", ["nan"]), ("--seeds", ["1", "-2"]), ("--pressure", ["0"]),
    ("--pressure", ["inf"]), ("--barostat-time", ["0"]), ("--barostat-modulus", ["-1e-2"]),
    ("--barostat-modulus", ["nan"])])
def test_every_argument_is_range_checked_before_the_run(capsys, no_packing, option, values):
    """--dt 0, --rate 0 and --sample-every 0 divided by zero; each bad value is now an
    argparse error naming its argument, before anything is printed or computed."""
    message = _refused(capsys, [option, *values])
    assert message.startswith(f"python -m crush.dev.validate_shear: error: argument {option}: ")


def test_dt_beyond_the_stable_limit_and_too_few_samples(capsys, no_packing):
    message = _refused(capsys, ["--dt", "0.1"])
    assert "stable limit" in message
    message = _refused(capsys, ["--strain", "0.31"])  # 3 samples past strain 0.3
    assert "argument --blocks: 10 blocks" in message and "the run has 3" in message


def test_save_is_checked_before_the_engines_run(tmp_path, capsys, no_packing):
    """An unwritable --save failed after both engines had run: now it is refused first."""
    (tmp_path / "file").write_text("")
    message = _refused(capsys, ["--save", str(tmp_path / "file" / "series.npz")])
    assert message.startswith("python -m crush.dev.validate_shear: error: argument --save: ")
    (tmp_path / "series.npz").mkdir()  # np.savez would write series.npz for "series"
    assert "is a folder" in _refused(capsys, ["--save", str(tmp_path / "series")])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "series.npz"]
