"""The command line a user runs first: pack, binary and bench. Every argument is
range-checked and every output path checked before anything is computed: a bad one is an
argparse error (exit status 2) naming it, and nothing is written."""

import os
import subprocess
import sys

import pytest
import xarray as xr
import yaml

from crush import cli, cli_checks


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
    assert "argument --n: must be an even integer" in res.stderr
    assert "Traceback" not in res.stderr and not (tmp_path / "x.nc").exists()


@pytest.fixture
def no_computation(monkeypatch):
    """Any command that reaches its computation fails the test."""
    from crush import packing, two_discs

    def never(*args, **kwargs):
        raise AssertionError("computed despite a bad argument")

    monkeypatch.setattr(packing, "bonded_particle", never)
    monkeypatch.setattr(two_discs, "setup", never)
    monkeypatch.setattr(two_discs, "collide", never)
    monkeypatch.setattr(cli, "cmd_bench", never)  # bound when main builds the parser


def _refused(capsys, argv):
    """Run ``crush argv`` in this process; it must stop with an argparse error (status
    2). Returns the one-line message."""
    with pytest.raises(SystemExit) as stop:
        cli.main(argv)
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err.strip().splitlines()[-1]


def _pack(tmp_path, *args):
    return ["pack", "--n", "100", "--seed", "0", "-o", str(tmp_path / "x.nc"), *args]


TOO_MANY = str(cli_checks.max_threads() + 1)


@pytest.mark.parametrize("option,value", [
    ("--n", "101"), ("--n", "0"), ("--n", "-2"), ("--n", "98"), ("--n", "1e2"),
    ("--seed", "-1"),
    ("--phi", "0"), ("--phi", "0.9"), ("--phi", "1.2"), ("--phi", "nan"), ("--u", "0"),
    ("--u", "-1e-3"), ("--u", "inf"), ("--threads", "0"), ("--threads", TOO_MANY)])
def test_pack_refuses_an_out_of_range_argument(tmp_path, capsys, no_computation, option,
                                               value):
    message = _refused(capsys, _pack(tmp_path, option, value))
    assert message.startswith(f"crush pack: error: argument {option}: ")
    assert not (tmp_path / "x.nc").exists()


def test_pack_threads_limit_is_named(tmp_path, capsys, no_computation):
    message = _refused(capsys, _pack(tmp_path, "--threads", TOO_MANY))
    assert "NUMBA_NUM_THREADS" in message and f"1 to {cli_checks.max_threads()}" in message


def test_pack_checks_its_output_before_packing(tmp_path, capsys, no_computation, monkeypatch):
    """An output under a file, a folder as output, a folder that is not writable: refused
    before the factory runs; nothing is created."""
    (tmp_path / "file").write_text("")
    message = _refused(capsys, ["pack", "--n", "100", "--seed", "0", "-o",
                                str(tmp_path / "file" / "sub" / "x.nc")])
    assert message.startswith("crush pack: error: argument -o/--output: ")
    assert "is not a folder" in message
    message = _refused(capsys, ["pack", "--n", "100", "--seed", "0", "-o", str(tmp_path)])
    assert "is a folder, not a file" in message

    locked = tmp_path / "locked"
    locked.mkdir()
    access = os.access
    monkeypatch.setattr(cli_checks.os, "access",
                        lambda p, mode: False if os.fspath(p) == str(locked) else access(p, mode))
    message = _refused(capsys, ["pack", "--n", "100", "--seed", "0", "-o",
                                str(locked / "new" / "x.nc")])
    assert "not writable" in message and str(locked) in message
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "locked"]
    assert not any(locked.iterdir())


def test_an_output_folder_that_can_be_created_is_accepted(tmp_path):
    """The writers create missing folders, so the check accepts them, creating nothing."""
    out = tmp_path / "a" / "b" / "x.nc"
    assert cli_checks.writable_output(str(out)) == str(out)
    assert cli_checks.writable_dir(str(tmp_path / "c")) == str(tmp_path / "c")
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("option,value", [
    ("--d1", "0"), ("--d2", "-1"), ("--d1", "inf"), ("--V", "0"), ("--V", "-0.01"),
    ("--V", "nan"), ("--V", "100"), ("--b", "1.0"), ("--b", "-1.2"), ("--b", "nan"),
    ("--angle", "90"), ("--angle", "-90"), ("--angle", "nan"), ("--w1", "inf"),
    ("--w2", "nan"), ("--mu", "-0.1"), ("--mu", "inf"), ("--dt", "0"), ("--dt", "nan"),
    ("--dt", "0.5")])
def test_binary_refuses_an_out_of_range_argument(capsys, no_computation, option, value):
    message = _refused(capsys, ["binary", option, value])
    assert message.startswith(f"crush binary: error: argument {option}: ")


def test_binary_refuses_a_speed_past_the_blow_up_limit(capsys, no_computation):
    """V = 100: the discs would pass through each other in a step or two (a run printed
    e_n = 0.98). The limit, crush.params.max_speed, is named with its value; a larger
    disc pair presses deeper, so its limit is lower."""
    from crush import params
    from crush.params import PRODUCTION_DT, ContactLaw

    limit = params.max_speed(ContactLaw(), 1.0, 1.0, PRODUCTION_DT)
    message = _refused(capsys, ["binary", "--V", "100"])
    assert "argument --V:" in message and f"{limit:.4g}" in message
    assert "crush.params.max_speed" in message
    big = params.max_speed(ContactLaw(), 1.4, 1.4, PRODUCTION_DT)
    assert big < 0.9 * limit
    message = _refused(capsys, ["binary", "--d1", "1.4", "--d2", "1.4", "--V",
                                f"{1.01 * big}"])
    assert f"{big:.4g}" in message


def _bench(tmp_path, *args):
    return ["bench", "--cache", str(tmp_path / "cache"), *args]


@pytest.mark.parametrize("option,values", [
    ("--steps", ["-5"]), ("--steps", ["0"]), ("--steps", ["2.5"]), ("--sizes", ["0"]),
    ("--sizes", ["50"]), ("--sizes", ["200", "201"]), ("--threads", ["0"]),
    ("--threads", ["1", TOO_MANY]), ("--shear-M", ["0"]), ("--shear-N", ["-200"]),
    ("--shear-N", ["20"]), ("--shear-rate-log10", ["nan"]), ("--shear-rate-log10", ["inf"])])
def test_bench_refuses_an_out_of_range_argument(tmp_path, capsys, no_computation, option,
                                                values):
    """--steps -5 printed a negative speed and --steps 0 divided by zero after a minute:
    both are refused at once, and nothing is written to the cache."""
    message = _refused(capsys, _bench(tmp_path, option, *values))
    assert message.startswith(f"crush bench: error: argument {option}: ")
    assert not (tmp_path / "cache").exists()


def test_bench_checks_its_cache_folder_and_default_threads(tmp_path, capsys, no_computation,
                                                           monkeypatch):
    (tmp_path / "file").write_text("")
    message = _refused(capsys, ["bench", "--cache", str(tmp_path / "file" / "cache")])
    assert message.startswith("crush bench: error: argument --cache: ")
    monkeypatch.setattr(cli_checks, "max_threads", lambda: 1)
    message = _refused(capsys, _bench(tmp_path))  # the default --threads 1 2
    assert message.startswith("crush bench: error: argument --threads: ")
    assert not (tmp_path / "cache").exists()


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


@pytest.mark.parametrize("argv, message", [
    (["collide", "missing_a.nc", "missing_b.nc", "--V", "0.01", "-o", "x.nc"],
     "argument A: missing_a.nc does not exist"),
    (["shear", "missing.nc", "--rate-log10", "-3", "-o", "x.nc"],
     "argument setup: missing.nc does not exist")])
def test_collide_and_shear_refuse_a_missing_input(capsys, argv, message):
    assert message in _refused(capsys, argv)


def test_no_output_overwrites_an_input(tmp_path, capsys, monkeypatch):
    """An output (-o or --keep-end) that names an input's file, through a link too, or the
    other output's file is refused by flag before any work, and the inputs stay as they
    were."""
    def never(args):
        raise AssertionError("computed despite an output over an input")

    monkeypatch.setattr(cli, "cmd_collide", never)
    monkeypatch.setattr(cli, "cmd_shear", never)
    a, b, c = tmp_path / "a.nc", tmp_path / "b.nc", tmp_path / "c.nc"
    a.write_bytes(b"particle A")
    b.write_bytes(b"particle B")
    link = tmp_path / "link.nc"
    link.symlink_to(a)
    collide = ["collide", str(a), str(b), "--V", "0.01"]
    for argv, flag, other in (
            ([*collide, "-o", str(a)], "-o/--output", "A"),
            ([*collide, "-o", str(link)], "-o/--output", "A"),
            ([*collide, "-o", str(c), "--keep-end", str(b)], "--keep-end", "B"),
            ([*collide, "-o", str(c), "--keep-end", str(c)], "--keep-end", "-o/--output"),
            ([*collide, "--restart", str(c), "-o", str(c)], "-o/--output", "--restart"),
            (["shear", str(a), "--rate-log10", "-3", "-o", str(a)], "-o/--output", "setup")):
        if "--restart" in argv:
            c.write_bytes(b"an end state")
        message = _refused(capsys, argv)
        assert f"{flag} " in message and f"is the file of {other}" in message, message
        c.unlink(missing_ok=True)
    assert a.read_bytes() == b"particle A" and b.read_bytes() == b"particle B"


@pytest.mark.parametrize("args, flag", [
    (["--strain", "0.5", "--snapshot-strains", "0", "1"], "--snapshot-strains"),
    (["--strain", "0.5", "--sample-strain", "0.6"], "--sample-strain"),
    (["--pressure", "1e-4"], "--pressure"),
    (["--strain", "0"], "--strain")])
def test_shear_refuses_arguments_that_disagree_by_flag(tmp_path, capsys, args, flag):
    """Snapshots beyond --strain, a sample interval longer than the run, a target pressure
    at fixed volume (where nothing holds it) and a bound of the schema are refused naming
    the flag; the snapshots default to 0 and --strain, valid for any strain."""
    setup = tmp_path / "setup.nc"
    setup.write_bytes(b"")
    base = ["shear", str(setup), "--rate-log10", "-3", "-o", str(tmp_path / "s.nc")]
    assert f"argument {flag}" in _refused(capsys, [*base, *args])
    parsed = cli.build_parser().parse_args([*base, "--strain", "0.5"])
    cli.check_shear(parsed)
    assert parsed.snapshot_strains == [0.0, 0.5]


def test_command_line_and_schema_accept_the_same_values(tmp_path):
    """The bounds of the command line's numbers are the schema's: a gap of 0 and a shortest
    end window of 0 are valid configuration values and valid arguments, u = 0 is neither
    (tests/test_config.py)."""
    a = tmp_path / "a.nc"
    a.write_bytes(b"")
    parsed = cli.build_parser().parse_args(["collide", str(a), str(a), "--V", "0.01",
                                            "--gap", "0", "--quiet-min", "0", "-o",
                                            str(tmp_path / "c.nc")])
    assert parsed.gap == 0.0 and parsed.quiet_min == 0.0


@pytest.mark.parametrize("rate", ["-100", "-12", "-0.5", "nan"])
def test_shear_refuses_a_rate_outside_the_configurations_range(tmp_path, capsys, rate):
    """--rate-log10 takes the range of config key shear.rates_log10 (a rate of 10^-100
    looped forever, 10^-12 started 1.25e12 steps)."""
    setup = tmp_path / "setup.nc"
    setup.write_bytes(b"")
    message = _refused(capsys, ["shear", str(setup), "--rate-log10", rate, "-o",
                                str(tmp_path / "s.nc")])
    assert "argument --rate-log10" in message and ">= -8 and <= -1" in message


def test_collide_refuses_bad_numbers(tmp_path, capsys):
    a = tmp_path / "a.nc"
    a.write_bytes(b"")
    base = ["collide", str(a), str(a), "-o", str(tmp_path / "c.nc")]
    assert "argument --V" in _refused(capsys, [*base, "--V", "-0.01"])
    # beyond what the contact law resolves at the time step (0.186 at dt = 0.04)
    message = _refused(capsys, [*base, "--V", "1.0"])
    assert "argument --V" in message and "0.1858" in message and "max_speed" in message
    assert "argument --b" in _refused(capsys, [*base, "--V", "0.01", "--b", "1.0"])
    assert "argument --dt" in _refused(capsys, [*base, "--V", "0.01", "--dt", "2.0"])
    assert not (tmp_path / "c.nc").exists()


def test_help_gives_defaults_and_no_markup():
    for command in ("collide", "shear", "pack", "reference", "validate-shear", "config-doc"):
        res = _run(command, "--help")
        assert res.returncode == 0, res.stderr
        assert "``" not in res.stdout and f"crush {command}" in res.stdout
    res = _run("collide", "--help")
    assert "(default: 0.04)" in res.stdout and "(default: None)" not in res.stdout
    from crush import __version__

    assert _run("--version").stdout.strip() == f"crush {__version__}"


def test_the_wheel_installs_and_collides_outside_the_checkout(tmp_path):
    """``pip wheel .`` installed into a fresh venv outside the checkout (its dependencies
    taken from this environment): the schema comes with it, ``crush`` is a command, and a
    collision runs through the command line from a folder with no checkout in it."""
    import sysconfig
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    wheels = tmp_path / "wheels"
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-w",
                            str(wheels), str(root)],
                           capture_output=True, text=True, timeout=600)
    assert build.returncode == 0, build.stdout + build.stderr
    wheel = next(wheels.glob("crush-*.whl"))
    venv = tmp_path / "fresh"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    pip = subprocess.run([venv / "bin" / "pip", "install", "--no-deps", "--no-index",
                          str(wheel)], capture_output=True, text=True, timeout=600)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    site = next((venv / "lib").glob("python*/site-packages"))
    # the dependencies: this environment's packages, a path only (its .pth files, the
    # editable install of the checkout among them, are not read)
    (site / "deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {**os.environ, "PYTHONPATH": "", "NUMBA_CACHE_DIR": str(tmp_path / "numba")}

    def crush(*args):
        res = subprocess.run([venv / "bin" / "crush", *args], capture_output=True, text=True,
                             cwd=work, env=env, timeout=900)
        assert res.returncode == 0, res.stdout + res.stderr
        return res.stdout

    where = subprocess.run([venv / "bin" / "python", "-c", "import crush, crush.schema; "
                            "print(crush.__file__); print(crush.schema.SCHEMA.is_file())"],
                           capture_output=True, text=True, cwd=work, env=env, timeout=300)
    assert where.stdout.split() == [str(site / "crush" / "__init__.py"), "True"], where
    assert "--V V" in crush("collide", "--help")
    for seed in (0, 1):
        crush("pack", "--n", "100", "--seed", str(seed), "-o", f"p{seed}.nc")
    out = crush("collide", "p0.nc", "p1.nc", "--V", "0.03", "--b", "0.3",
                "--t-max-D-over-V", "1.0", "-o", "run.nc")
    assert "broken fraction" in out
    with xr.open_dataset(work / "run.nc") as ds:
        assert float(ds.V) == 0.03 and float(ds.b) == 0.3
        assert "crush 0.1.0" in ds.attrs["source"]


def test_a_collision_cut_at_t_max_is_extended_from_its_end_file(tmp_path):
    """``crush collide --keep-end`` at t_max = 0.4 D/V, then ``--restart`` to 1 D/V: the
    data of the run made to 1 D/V at once, bit for bit; another speed's run is refused."""
    for seed in (0, 1):
        assert _run("pack", "--n", "100", "--seed", str(seed), "-o",
                    str(tmp_path / f"p{seed}.nc")).returncode == 0
    base = ["collide", str(tmp_path / "p0.nc"), str(tmp_path / "p1.nc"), "--V", "0.06"]
    end = tmp_path / "end.ckpt"
    for args in (["--t-max-D-over-V", "0.4", "--keep-end", str(end), "-o", "short.nc"],
                 ["--t-max-D-over-V", "1", "-o", "long.nc"],
                 ["--t-max-D-over-V", "1", "--restart", str(end), "-o", "extended.nc"]):
        res = _run(*base, *args[:-1], str(tmp_path / args[-1]))
        assert res.returncode == 0, res.stderr
    with xr.open_dataset(tmp_path / "long.nc") as a, \
            xr.open_dataset(tmp_path / "extended.nc") as b, \
            xr.open_dataset(tmp_path / "short.nc") as c:
        assert c.end_reason.item() == "t_max" and c.sizes["t"] < a.sizes["t"]
        xr.testing.assert_equal(a, b)
        assert "extended from" in b.attrs["history"]
    res = _run(*base[:-1], "0.05", "--restart", str(end), "-o", str(tmp_path / "x.nc"))
    assert res.returncode == 2 and "argument --restart" in res.stderr


def test_collide_takes_the_law_from_a_config_file_or_flags(tmp_path):
    """The contact law of ``crush collide`` is the configuration file's (``--config``,
    checked like the workflow's) or the flags', never a fixed one: a law with k_t != k_n,
    F0_t != F0_n and a weaker friction gives the data of ``crush.jobs.collide`` (the
    workflow's job) with that law, the same by file and by flags, recorded in the output,
    and other bits than the paper's law; a run of another law's end state is refused."""
    from crush import jobs
    from crush.schema import schema_default

    for seed in (0, 1):
        assert _run("pack", "--n", "100", "--seed", str(seed), "-o",
                    str(tmp_path / f"p{seed}.nc")).returncode == 0
    law = {"k_t": 0.7, "F0_t": 4.0e-3, "mu": 0.25, "eta_t": 0.8}
    cfg = tmp_path / "soft.yaml"
    cfg.write_text(yaml.safe_dump({"physics": law, "collision": {"t_max_D_over_V": 0.5}}))
    base = ["collide", str(tmp_path / "p0.nc"), str(tmp_path / "p1.nc"), "--V", "0.04"]
    flags = [f"--{k}={v}" for k, v in law.items()]
    for name, args in (("file", ["--config", str(cfg), "--keep-end", str(tmp_path / "e")]),
                       ("flags", [*flags, "--t-max-D-over-V", "0.5"]),
                       ("paper", ["--t-max-D-over-V", "0.5"])):
        res = _run(*base, *args, "-o", str(tmp_path / f"{name}.nc"))
        assert res.returncode == 0, res.stderr
    physics = {k: schema_default("physics", k) for k in cli.PHYSICS_KEYS} | law
    collision = {k: schema_default("collision", k) for k in cli.COLLISION_KEYS}
    jobs.collide(tmp_path / "p0.nc", tmp_path / "p1.nc", tmp_path / "api.nc", physics,
                 {**collision, "t_max_D_over_V": 0.5}, {"V": 0.04, "b": 0.0},
                 log=lambda line: None)
    with xr.open_dataset(tmp_path / "file.nc") as f, xr.open_dataset(tmp_path / "flags.nc") \
            as g, xr.open_dataset(tmp_path / "paper.nc") as p, \
            xr.open_dataset(tmp_path / "api.nc") as api:
        xr.testing.assert_equal(f, g)
        xr.testing.assert_equal(f, api)
        assert not f.equals(p)
        assert {k: f.attrs[f"config.physics.{k}"] for k in law} == law
    res = _run(*base, "--t-max-D-over-V", "1", "--restart", str(tmp_path / "e"), "-o",
               str(tmp_path / "x.nc"))
    assert res.returncode == 2 and "argument --restart" in res.stderr


def test_a_bad_config_file_is_refused_by_its_key(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("physics:\n  k_t: -1.0\n")
    res = _run("collide", "a.nc", "b.nc", "--V", "0.01", "--config", str(cfg), "-o", "x.nc")
    assert res.returncode == 2 and "argument --config" in res.stderr
    assert "physics.k_t" in res.stderr


def test_pack_refuses_a_particle_beyond_the_memory(tmp_path, capsys, monkeypatch):
    """The workflow's memory estimate holds for the command line and the factory too: a
    particle of 10^6 discs where a job may use 1 GB is refused before any disc is placed."""
    from crush import config, packing

    monkeypatch.setenv(config.MEMORY_ENV, "1")
    with pytest.raises(ValueError, match="more than the 1 GB"):
        packing.place(10**6, 0)
    assert cli.main(["pack", "--n", str(10**6), "--seed", "0", "-o",
                     str(tmp_path / "p.nc")]) == 2
    assert "more than the 1 GB" in capsys.readouterr().err
    assert not (tmp_path / "p.nc").exists()
