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
