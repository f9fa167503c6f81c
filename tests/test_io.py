"""NetCDF output with provenance: round trip, CF checks, history chaining, config flattening."""

import os

import numpy as np
import pytest
import xarray as xr

from crush import __version__, io

CONFIG = {
    "physics": {"k_n": 1.0, "eta_n": 1.0, "mu": 0.3, "spring_only": False},
    "particle": {"n_small": 500, "diameters": [1.0, 1.4], "label": "fresh"},
    "shear": {"rates": [1e-4, 1e-3], "names": ["slow", "fast"], "wall": None},
}


def _dataset(n=50, seed=0):
    rng = np.random.default_rng(seed)
    return xr.Dataset(
        {
            "x": (("particle", "dim"), rng.random((n, 2)), {"units": "1", "long_name": "position"}),
            "bonds": ("particle", rng.integers(0, 6, n), {"units": "1", "long_name": "bond count"}),
            "time": ((), 12.5, {"units": "1", "long_name": "time in units of sqrt(m/k_n)"}),
        },
        coords={
            "particle": ("particle", np.arange(n), {"units": "1", "long_name": "particle index"}),
            "dim": ("dim", ["x", "y"], {"units": "1", "long_name": "Cartesian component"}),
            "diameter": (
                "particle",
                np.where(np.arange(n) % 2, 1.4, 1.0),
                {"units": "1", "long_name": "diameter in units of d"},
            ),
        },
    )


def test_round_trip(tmp_path):
    ds = _dataset()
    path = io.write_dataset(ds, tmp_path / "sub" / "state.nc", CONFIG, seed=7, step="relax")
    back = io.read_dataset(path)

    for name in ds.variables:
        np.testing.assert_array_equal(back[name].values, ds[name].values)
        # integers come back as int32 (CF 1.8 has no int64), floats as they were
        want = np.int32 if ds[name].dtype.kind in "iu" else ds[name].dtype
        assert back[name].dtype == want, name
        assert back[name].attrs["units"] == ds[name].attrs["units"]
        assert back[name].attrs["long_name"] == ds[name].attrs["long_name"]
    assert back["x"].dtype == np.float64
    for name in ("x", "bonds", "diameter"):
        assert back[name].encoding["zlib"] is True, name
        assert back[name].encoding["complevel"] == 4, name
    for name in back.dims:
        assert "_FillValue" not in back[name].encoding, name

    attrs = back.attrs
    assert attrs["Conventions"] == "CF-1.8"
    assert attrs["seed"] == 7
    assert attrs["source"] == f"crush {__version__} (git {io.git_commit()})"
    assert "Ishikawa" in attrs["references"] and "Takada" in attrs["references"]
    assert attrs["history"].endswith(f"crush {__version__}: relax")
    assert attrs["history"].startswith(attrs["date_created"])
    assert "institution" not in attrs
    assert not any(v is None for v in attrs.values())
    # written atomically: no temporary file left behind
    assert os.listdir(tmp_path / "sub") == ["state.nc"]


def test_read_closes_file(tmp_path):
    path = io.write_dataset(_dataset(), tmp_path / "a.nc", {}, seed=None, step="one")
    back = io.read_dataset(path)
    assert "seed" not in back.attrs
    # overwriting what was just read works, and the data read stays valid
    io.write_dataset(_dataset(seed=1), path, {}, seed=None, step="two", parents=[back])
    assert back["x"].shape == (50, 2)
    assert io.read_dataset(path)["x"].values[0, 0] == _dataset(seed=1)["x"].values[0, 0]


@pytest.mark.parametrize("attr", ["units", "long_name"])
def test_missing_cf_attribute_raises(tmp_path, attr):
    ds = _dataset()
    del ds["bonds"].attrs[attr]
    del ds["diameter"].attrs[attr]
    with pytest.raises(ValueError, match=r"bonds.*diameter|diameter.*bonds") as err:
        io.write_dataset(ds, tmp_path / "bad.nc", CONFIG, seed=0, step="x")
    assert attr in str(err.value)
    assert "x (" not in str(err.value)
    assert not (tmp_path / "bad.nc").exists()


def test_history_chains_parents(tmp_path):
    a = io.write_dataset(_dataset(), tmp_path / "a.nc", CONFIG, seed=1, step="build A")
    b = io.write_dataset(_dataset(), tmp_path / "b.nc", CONFIG, seed=2, step="build B")
    ds_b = io.read_dataset(b)
    # parents as a path and as a dataset; the same parent twice is listed once
    c = io.write_dataset(
        _dataset(), tmp_path / "c.nc", CONFIG, seed=3, step="collide", parents=[a, ds_b, a]
    )
    d = io.write_dataset(io.read_dataset(c), tmp_path / "d.nc", CONFIG, seed=3, step="analyse",
                         parents=[c])
    lines = io.read_dataset(d).attrs["history"].split("\n")
    assert [line.split(": ", 1)[1] for line in lines] == ["build A", "build B", "collide",
                                                          "analyse"]
    assert lines[0] == io.read_dataset(a).attrs["history"]


def test_config_flattening_round_trip(tmp_path):
    flat = io.flatten_config(CONFIG)
    assert flat["config.physics.k_n"] == 1.0
    assert flat["config.physics.spring_only"] == 0
    assert "config.shear.wall" not in flat

    path = io.write_dataset(_dataset(), tmp_path / "c.nc", CONFIG, seed=0, step="x")
    back = io.config_from_attrs(io.read_dataset(path).attrs)
    expected = {
        "physics": {"k_n": 1.0, "eta_n": 1.0, "mu": 0.3, "spring_only": 0},
        "particle": {"n_small": 500, "diameters": [1.0, 1.4], "label": "fresh"},
        "shear": {"rates": [1e-4, 1e-3], "names": ["slow", "fast"]},
    }
    assert back == expected
    assert type(back["particle"]["n_small"]) is int


def test_rewrite_replaces_stale_config(tmp_path):
    first = io.write_dataset(_dataset(), tmp_path / "a.nc", CONFIG, seed=0, step="x")
    io.write_dataset(io.read_dataset(first), tmp_path / "b.nc", {"k": 2}, seed=0, step="y")
    assert io.config_from_attrs(io.read_dataset(tmp_path / "b.nc").attrs) == {"k": 2}


@pytest.mark.parametrize(
    "config", [{"a": {"b": [[1, 2]]}}, {"a": ["x", 1]}, {"a": {1, 2}}, {"a.b": 1}]
)
def test_bad_config_rejected(config):
    with pytest.raises((TypeError, ValueError)):
        io.flatten_config(config)


def test_git_commit():
    commit = io.git_commit()
    assert isinstance(commit, str) and commit
    assert commit == "unknown" or len(commit.removesuffix("+dirty")) == 40


def test_integers_beyond_int32_are_refused(tmp_path):
    ds = xr.Dataset({"n": ((), np.int64(2**40), {"units": "1", "long_name": "a large count"})})
    with pytest.raises(ValueError, match="outside int32"):
        io.write_dataset(ds, tmp_path / "big.nc", CONFIG, seed=1, step="test")


# -- damaged files ------------------------------------------------------------------------
def test_truncated_netcdf_is_refused_by_name(tmp_path):
    path = tmp_path / "bond.nc"
    io.write_dataset(_dataset(), path, {"packing": {"N": 50}}, 0, "test")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(io.DamagedFileError, match="bond.nc.*damaged or truncated"):
        io.read_dataset(path)
    with pytest.raises(FileNotFoundError, match="nope.nc"):
        io.read_dataset(tmp_path / "nope.nc")


def _dead_pid():
    """A process id that is not running (that of a child that has exited)."""
    import subprocess
    import sys

    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_a_killed_writers_temporary_is_removed_by_the_next_write(tmp_path):
    """Writes go through a temporary named after the writer's process; one left by a
    process that no longer runs (killed during a write) is removed by the next writer,
    one of a running process is left alone."""
    path = tmp_path / "x.nc"
    stale = tmp_path / f".x.nc.{_dead_pid()}.abc123.tmp"
    live = tmp_path / f".x.nc.{os.getppid()}.def456.tmp"
    stale.write_bytes(b"")
    live.write_bytes(b"")
    io.write_dataset(_dataset(), path, {"packing": {"N": 50}}, 0, "test")
    assert not stale.exists() and live.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([path.name, live.name])


STATE = {"sim": {"t": 12.5, "x": np.arange(5.0) + 0.123456789, "steps": 7,
                 "flags": np.array([True, False])},
         "series": [{"t": 0.0, "n": 3, "P": np.float64(1e-4)},
                    {"t": 1.0, "n": 2, "P": np.float64(2e-4)}],
         "snaps": [(0.5, np.arange(3)), (1.5, np.arange(3) + 1)],
         "stack": [np.ones(2), np.zeros(2)],
         "label": "end", "nothing": None, "pair": (np.arange(2), np.arange(2.0)),
         "deep": [({"x": 1.0, "ij": np.arange(4).reshape(2, 2)}, 2)]}


def _same(a, b):
    """Equal trees: the same types, keys and lengths, arrays of the same dtype and bits."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and list(a) == list(b)
        for k in a:
            _same(a[k], b[k])
    elif isinstance(a, (list, tuple)):
        assert type(a) is type(b) and len(a) == len(b)
        for x, y in zip(a, b):
            _same(x, y)
    elif isinstance(a, np.ndarray):
        assert b.dtype == a.dtype and b.shape == a.shape and b.tobytes() == a.tobytes()
    else:
        assert type(b) is type(a) and (b == a or (a != a and b != b)), (a, b)  # NaN is NaN


def test_checkpoint_round_trip_and_format(tmp_path):
    """The documented format: a NetCDF-4 file a NetCDF reader opens, whose groups follow
    the state, with the run key and a SHA-256 of its contents; the state comes back with
    its types and bits; a checkpoint of another run is not used."""
    import json

    import netCDF4

    from crush.engine import Discs

    path = tmp_path / "run.ckpt"
    discs = Discs.make(np.arange(3.0), np.zeros(3), np.array([1.0, 1.4, 1.0]), body=np.arange(3))
    discs.vx[:] = [0.1, -0.2, 0.3]
    io.write_checkpoint(path, {**STATE, "discs": discs}, {"run": 1, "rates": (1e-3,)})
    with netCDF4.Dataset(path) as nc:
        assert json.loads(nc.run_key) == {"run": 1, "rates": [1e-3]}
        assert len(nc.sha256) == 64 and nc.crush_state_format == 1
        np.testing.assert_array_equal(nc["sim"]["x"][:], STATE["sim"]["x"])
        np.testing.assert_array_equal(nc["series"]["P"][:], [1e-4, 2e-4])
        np.testing.assert_array_equal(nc["discs"]["vx"][:], [0.1, -0.2, 0.3])
    state, why = io.read_checkpoint(path, {"run": 1, "rates": [1e-3]})
    _same(STATE, {k: state[k] for k in STATE})
    for field in ("x", "y", "vx", "vy", "w", "d", "m", "inertia", "body"):
        _same(getattr(discs, field), getattr(state["discs"], field))
    assert why.startswith("resuming from")
    assert io.read_checkpoint(path, {"run": 2})[0] is None
    assert [p.name for p in tmp_path.iterdir()] == ["run.ckpt"]  # no temporary left


@pytest.mark.parametrize("damage", ["truncate", "flip", "edit", "empty", "pickle"])
def test_damaged_checkpoint_is_set_aside_never_resumed(tmp_path, damage):
    """Truncated, one bit of the data flipped, a value edited with a NetCDF tool, empty, or
    a pickle of the format before: never resumed; moved to <path>.damaged with a warning,
    and the run starts from the start."""
    import pickle

    import netCDF4

    path = tmp_path / "run.ckpt"
    io.write_checkpoint(path, STATE, {"run": 1})
    raw = bytearray(path.read_bytes())
    if damage == "truncate":
        raw = raw[: len(raw) // 2]
    elif damage == "flip":  # one bit of the positions, where they lie in the file
        at = bytes(raw).index(STATE["sim"]["x"].tobytes())
        raw[at + 3] ^= 0x04
    elif damage == "empty":
        raw = b""
    elif damage == "pickle":
        raw = b"crush-checkpoint 1 sha256=0 bytes=0\n" + pickle.dumps(STATE)
    path.write_bytes(bytes(raw))
    if damage == "edit":
        with netCDF4.Dataset(path, "a") as nc:
            nc["sim"]["x"][2] = 0.5
    state, why = io.read_checkpoint(path, {"run": 1})
    assert state is None
    assert why.startswith("warning:") and "damaged" in why and "run.ckpt" in why
    assert not path.exists() and (tmp_path / "run.ckpt.damaged").exists()


def test_state_file_refuses_what_it_cannot_keep(tmp_path):
    """A state it could not give back is an error at the write, not a surprise at the read."""
    from crush.statefile import write_state

    with pytest.raises(TypeError, match="set"):
        write_state(tmp_path / "a.nc", {"bad": {1, 2}}, {})
    with pytest.raises(TypeError, match="keys are non-empty strings"):
        write_state(tmp_path / "b.nc", {"sim": {3: 1.0}}, {})


# -- input files checked on read ----------------------------------------------------------
def _bond_file(tmp_path, edit=None):
    """A bonded particle of four discs written to bond.nc, ``edit(ds)`` applied first."""
    from crush.datasets import bonded_dataset
    from crush.packing import Packing

    p = Packing(np.array([0.0, 1.0, 0.0, 1.0]), np.array([0.0, 0.0, 1.0, 1.0]),
                np.ones(4), 3.0)
    ds = bonded_dataset(p, np.array([0, 0, 1]), np.array([1, 2, 3]), np.ones(3), 5e-3, 0.0)
    if edit is not None:
        edit(ds)
    path = tmp_path / "bond.nc"
    io.write_dataset(ds, path, {"packing": {"N": 4}}, 0, "test")
    return io.read_dataset(path)


def _set(name, index, value):
    def edit(ds):
        v = ds[name].values.copy()
        v[index] = value
        ds[name] = ds[name].copy(data=v)
    return edit


@pytest.mark.parametrize("edit, reader, match", [
    (_set("x", 2, np.nan), "packing", "x are not finite"),
    (_set("diameter", 0, 0.0), "packing", "diameter are not finite and > 0"),
    (_set("bond_L0", 1, np.nan), "bonds", "bond_L0 are not finite and > 0"),
    (_set("bond_L0", 0, -1.0), "bonds", "bond_L0"),
    (_set("bond_j", 2, 4), "bonds", "outside the 4 discs"),
    (_set("bond_i", 0, -1), "bonds", "outside the 4 discs"),
    (_set("bond_j", 0, 0), "bonds", "joining a disc to itself"),
], ids=["nan-x", "zero-d", "nan-L0", "negative-L0", "j-out", "i-negative", "self-bond"])
def test_bad_values_in_a_bond_file_are_refused_by_name(tmp_path, edit, reader, match):
    from crush.datasets import read_bonds, read_packing

    ds = _bond_file(tmp_path, edit)
    read = read_packing if reader == "packing" else read_bonds
    with pytest.raises(io.DamagedFileError, match=match) as err:
        read(ds)
    assert "bond.nc" in str(err.value)


def test_a_good_bond_file_reads(tmp_path):
    from crush.datasets import read_bonds, read_packing

    ds = _bond_file(tmp_path)
    p, (bi, bj, rest) = read_packing(ds), read_bonds(ds)
    assert p.n == 4 and list(bi) == [0, 0, 1] and list(bj) == [1, 2, 3] and list(rest) == [1] * 3


def test_engine_refuses_a_state_it_cannot_start_from():
    """NaN positions indexed the cell grid out of bounds (a segfault); bad bonds too."""
    from crush.engine import Discs, Simulation

    discs = Discs.make([0.0, 0.9, np.nan], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="x not finite.*disc 2"):
        Simulation(discs)
    good = Discs.make([0.0, 0.9], [0.0, 0.0], [1.0, 1.0])
    with pytest.raises(ValueError, match="rest lengths"):
        Simulation(good, bonds=([0], [1], [np.nan]))
    with pytest.raises(ValueError, match="two different discs"):
        Simulation(good, bonds=([0], [5], [1.0]))


def test_collision_files_combine_and_plot_in_reduced_units(tmp_path):
    """Two collision files of different lengths, one with snapshots and one without, combine
    with ``xr.concat`` (every dimension has a coordinate to align on); ``open_dataset``
    labels a plot in the model's units while the file keeps CF's units = "1"."""
    import matplotlib

    matplotlib.use("Agg")
    from crush import packing as P
    from crush.collision import run_collision

    particles = []
    for seed in (0, 1):
        relaxed, _ = P.relax(P.place(100, seed))
        particles.append((relaxed, P.detect_bonds(relaxed)))
    paths = []
    for V, snaps in ((0.02, ()), (0.04, (0.0, 100.0))):
        ds = run_collision(*particles[0], *particles[1], V, 0.0, t_max=600.0, sample_dt=1.0,
                           snapshot_times=snaps)
        paths.append(io.write_dataset(ds, tmp_path / f"V{V}.nc", {}, 0, "test"))
    runs = [io.read_dataset(p) for p in paths]
    assert runs[0].sizes["snapshot"] == 0 and runs[1].sizes["snapshot"] == 2
    both = xr.concat(runs, dim="run", join="outer")
    assert both.sizes["run"] == 2 and both.sizes["snapshot"] == 2
    assert both.sel(run=1).V.item() == 0.04
    assert runs[1].disc.attrs["units"] == "1" and runs[1].disc.dtype.kind == "i"
    assert runs[0].kinetic_energy.attrs["units"] == "1"  # CF in the file
    shown = io.open_dataset(paths[0])
    assert shown.kinetic_energy.attrs["units"] == "k_n d^2"
    lines = shown.kinetic_energy.plot()
    assert "[k_n d^2]" in lines[0].axes.get_ylabel()
    assert "[sqrt(m/k_n)]" in lines[0].axes.get_xlabel()


def test_export_is_read_back_by_the_viewers_libraries(tmp_path):
    """``crush export`` of a collision with bonds breaking: the extended XYZ file read by
    ase.io (what OVITO reads) and the VTK files read by meshio (what ParaView reads) hold
    every disc's position, velocity, radius, spin, body and fragment at each snapshot (VTK
    exactly, XYZ to its 8 decimals), and the intact bonds of each snapshot as lines (fewer
    after the impact)."""
    import subprocess
    import sys

    import ase.io
    import meshio

    from crush import packing as P
    from crush.collision import run_collision

    particles = []
    for seed in (0, 1):
        relaxed, _ = P.relax(P.place(100, seed))
        particles.append((relaxed, P.detect_bonds(relaxed)))
    ds = run_collision(*particles[0], *particles[1], 0.05, 0.3, t_max=400.0,
                       snapshot_times=(0.0, 400.0))
    run = io.write_dataset(ds, tmp_path / "run.nc", {}, 0, "test")
    back = io.read_dataset(run)
    n_bonds = back.snap_n_bond.values
    assert n_bonds[1] < n_bonds[0]  # bonds broke between the snapshots
    for fmt in ("xyz", "vtk"):
        res = subprocess.run([sys.executable, "-m", "crush", "export", str(run), "--format",
                              fmt, "-o", str(tmp_path / f"out.{fmt}")], capture_output=True,
                             text=True, timeout=600)
        assert res.returncode == 0, res.stderr
    images = ase.io.read(tmp_path / "out.xyz", index=":", format="extxyz")
    assert len(images) == 2
    for k, atoms in enumerate(images):
        # extended XYZ as ase writes it: 8 decimals (1e-8 d), plenty for a viewer
        np.testing.assert_allclose(atoms.positions[:, 0], back.snap_x.values[k], atol=1e-8)
        np.testing.assert_allclose(atoms.get_velocities()[:, 1], back.snap_vy.values[k],
                                   rtol=1e-6, atol=1e-8)
        np.testing.assert_allclose(atoms.arrays["radius"], 0.5 * back.diameter.values,
                                   atol=1e-8)
        np.testing.assert_array_equal(atoms.arrays["fragment"], back.fragment.values[k])
        np.testing.assert_array_equal(atoms.arrays["body"], back.body.values)
        mesh = meshio.read(tmp_path / f"out_{k}.vtu")
        np.testing.assert_array_equal(mesh.points[:, 1], back.snap_y.values[k])
        np.testing.assert_array_equal(mesh.point_data["spin"], back.snap_w.values[k])
        lines = mesh.cells_dict["line"]
        assert len(lines) == n_bonds[k]
        first = int(n_bonds[:k].sum())
        np.testing.assert_array_equal(lines[:, 0], back.snap_bond_i.values[first:first
                                                                         + n_bonds[k]])


def test_state_file_keeps_series_of_arrays_as_columns(tmp_path):
    """A series whose samples hold per-particle arrays is kept as one variable per key
    along ``record`` (not a group per sample), and comes back with its dtypes and bits."""
    import netCDF4

    rows = [{"t": 0.5 * k, "P": np.arange(3.0) * k, "n": np.arange(3) + k} for k in range(4)]
    io.write_checkpoint(tmp_path / "s.ckpt", {"sim": {"t": 2.0}, "series": rows}, {})
    with netCDF4.Dataset(tmp_path / "s.ckpt") as nc:
        assert nc["series"]["P"].shape == (4, 3) and not nc["series"].groups
    back, _ = io.read_checkpoint(tmp_path / "s.ckpt", {})
    _same({"sim": {"t": 2.0}, "series": rows}, back)


def test_state_file_keeps_python_and_numpy_scalars_of_one_dtype_as_one_column(tmp_path):
    """A column whose values mix a Python float and np.float64 (int and np.int64, bool and
    np.bool_) is still one variable along ``record``, each record's type kept beside it, and
    comes back with each value's type and bits; a series that mixes dtypes (a float and an
    int, np.float64 and np.float32) is kept item by item and comes back as well. (A series
    of 1001 samples kept item by item is 21 000 variables: minutes to write.)"""
    import netCDF4

    from crush.statefile import read_state, write_state

    rows = [{"t": 0.5 * k, "mu": (float if k % 2 else np.float64)(0.1 * k),
             "n": (int if k == 2 else np.int64)(k), "ok": (bool if k else np.bool_)(k > 1)}
            for k in range(4)]
    rows[3]["mu"] = np.float64("nan")
    write_state(tmp_path / "mixed.ckpt", {"series": rows}, {})
    with netCDF4.Dataset(tmp_path / "mixed.ckpt") as nc:
        group = nc["series"]
        assert group.getncattr("crush_kind") == "list:records" and not group.groups
        assert group["mu"].shape == (4,) and group["mu"].getncattr("crush_type") == "mixed"
        assert group["t"].getncattr("crush_type") == "float"  # one type: no index beside it
        assert "t__crush_type" not in group.variables
    back, _ = read_state(tmp_path / "mixed.ckpt")
    _same({"series": rows}, back)
    assert [type(r["mu"]) for r in back["series"]] == [np.float64, float, np.float64, np.float64]

    for other in (1, np.float32(0.5)):  # another dtype than a float's: item by item
        rows = [{"mu": 0.25}, {"mu": other}]
        write_state(tmp_path / "items.ckpt", {"series": rows}, {})
        with netCDF4.Dataset(tmp_path / "items.ckpt") as nc:
            assert nc["series"].getncattr("crush_kind") == "list"
        back, _ = read_state(tmp_path / "items.ckpt")
        _same({"series": rows}, back)


def test_a_dataset_is_never_written_over_its_input(tmp_path):
    """write_dataset refuses a path that names one of the parents it was given as files
    (itself or through a link), and the parent stays."""
    parent = tmp_path / "parent.nc"
    ds = xr.Dataset({"x": ("t", np.arange(3.0), {"units": "1", "long_name": "x"})})
    io.write_dataset(ds, parent, {}, 0, "test")
    before = parent.read_bytes()
    link = tmp_path / "link.nc"
    link.symlink_to(parent)
    for target in (parent, link):
        with pytest.raises(ValueError, match="never overwrites an input"):
            io.write_dataset(ds, target, {}, 0, "again", parents=[parent])
    assert parent.read_bytes() == before


def test_a_damaged_file_the_user_named_is_left_where_it_is(tmp_path):
    """A damaged state file given as --restart (set_aside=False) is not used and not
    renamed, and the reason says so; a job's own damaged checkpoint is moved aside."""
    path = tmp_path / "end.ckpt"
    io.write_checkpoint(path, STATE, {"run": 1})
    path.write_bytes(path.read_bytes()[:100])
    state, why = io.read_checkpoint(path, {"run": 1}, set_aside=False)
    assert state is None and "left where it is" in why and path.exists()
    state, why = io.read_checkpoint(path, {"run": 1})
    assert state is None and "moved to" in why and not path.exists()


def test_a_flipped_bit_in_the_data_is_refused_on_read(tmp_path):
    """Every file write_dataset makes carries the SHA-256 of its data, which read_dataset
    checks: one bit flipped in an uncompressed scalar (which HDF5 reads without a word)
    is refused naming the file; a reduced copy in the store (classic NetCDF) carries its
    own checksum, not the one of the run it came from."""
    from crush.dev.reference import write_series

    path = tmp_path / "run.nc"
    value = 13.6015
    ds = xr.Dataset({"D": ((), value, {"units": "1", "long_name": "particle diameter"}),
                     "x": ("t", np.arange(4.0), {"units": "1", "long_name": "x"})})
    io.write_dataset(ds, path, {}, 0, "test")
    back = io.read_dataset(path)
    assert back.attrs[io.DATA_SHA256] == io.data_sha256(path)
    raw = bytearray(path.read_bytes())
    at = bytes(raw).index(np.float64(value).tobytes())
    raw[at + 6] ^= 0x01
    path.write_bytes(bytes(raw))
    with pytest.raises(io.DamagedFileError, match="do not match the checksum"):
        io.read_dataset(path)
    copy = tmp_path / "copy.nc"
    write_series(back.isel(t=slice(0, 2)), copy)
    again = io.read_dataset(copy)
    assert again.attrs[io.DATA_SHA256] != back.attrs[io.DATA_SHA256]
    assert again.sizes["t"] == 2
