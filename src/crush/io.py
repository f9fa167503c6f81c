"""NetCDF output with provenance: the one place where pipeline stages write files (and
the tables' CSV with their units beside them, ``write_table``).

Every file is CF-style and explains itself:

- every variable (data variables and coordinates) carries ``units`` and ``long_name``.
  Values are in the model's reduced units (small-particle diameter ``d = 1``, mass
  ``m = 1``, normal stiffness ``k_n = 1``): lengths in ``d``, times in ``sqrt(m/k_n)``,
  speeds in ``d sqrt(k_n/m)``, forces in ``k_n d``, 2D stresses in ``k_n``. A stored
  value is a pure number of its reduced unit: CF ``units = "1"`` (valid UDUNITS) and the
  reduced unit in ``reduced_units`` (``crush.datasets.variable``, ``docs/model.md``);
- integers are stored as 32-bit (CF 1.8 has no 64-bit integers) and coordinates carry
  no ``_FillValue``;
- global attributes: ``Conventions``, ``title``, ``source`` (package version and git commit),
  ``references`` (the paper), ``seed``, ``date_created`` (ISO 8601, UTC), ``history`` (one
  timestamped line per stage, the inputs' lines kept before it), and the whole run
  configuration flattened to dotted keys under ``config.`` (``config.physics.k_n``);
- numeric variables are zlib-compressed (level 4) with the netCDF4 engine; float64 stays
  float64, since state feeds the next stage.

Writes are atomic: a temporary file in the target directory, then ``os.replace``.
"""

from __future__ import annotations

import datetime as _dt
import functools
import hashlib
import os
import subprocess
import tempfile
from collections.abc import Iterable, Mapping
from numbers import Integral, Real
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from . import __version__
from .cli_checks import same_file
from .statefile import StateFileError, key_json, read_state, write_state

CONVENTIONS = "CF-1.8"
TITLE = "crush: 2D DEM of crushable granular particles"
REFERENCES = (
    "H. Ishikawa and S. Takada, Simulation of two-dimensional crushable granular "
    "materials (2次元破碎性粉体のシミュレーション), Tokyo University of Agriculture "
    "and Technology"
)
CONFIG_PREFIX = "config."
COMPRESSION = {"zlib": True, "complevel": 4}
INT32 = np.iinfo(np.int32)

__all__ = [
    "code_sha256",
    "data_sha256",
    "stamp_checksum",
    "declared_undefined",
    "require_finite",
    "git_commit",
    "flatten_config",
    "config_from_attrs",
    "provenance",
    "write_dataset",
    "read_dataset",
]


@functools.cache
def git_commit() -> str:
    """The git commit of the source tree this package was imported from.

    ``'<sha>+dirty'`` when tracked files differ from that commit, ``'unknown'`` when the
    package does not sit in a git checkout (an installed copy, no git, no commit yet).
    """
    here = Path(__file__).resolve().parent

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", *args], cwd=here, capture_output=True, text=True, check=True, timeout=30
        ).stdout.strip()

    try:
        # The package file itself must be tracked here: a copy installed into a
        # site-packages that happens to lie inside some checkout is not that checkout.
        git("ls-files", "--error-unmatch", "--", Path(__file__).name)
        commit = git("rev-parse", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return f"{commit}+dirty" if dirty else commit


#: the package's files whose content can change a result: every module and the config
#: schema (its defaults)
CODE_FILES = ("*.py", "config.schema.yaml")


def code_sha256(root: str | os.PathLike | None = None) -> str:
    """The SHA-256 of the package's source (``CODE_FILES`` under ``root``, by default this
    package's own folder): each file's path relative to ``root`` and its bytes, in path
    order. Any edit of a file that can change a result, committed or not, changes it, so
    that a checkpoint or end state written by other code is never resumed."""
    if root is None:
        return _own_code_sha256()
    root = Path(root)
    files = sorted({p for pattern in CODE_FILES for p in root.rglob(pattern)
                    if "__pycache__" not in p.parts})
    if not files:
        raise ValueError(f"code_sha256: no source files under {root}")
    digest = hashlib.sha256()
    for path in files:
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


@functools.cache
def _own_code_sha256() -> str:
    return code_sha256(Path(__file__).resolve().parent)


def _attr_value(key: str, value):
    """A config value as a netCDF attribute value, or None to drop it."""
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    if isinstance(value, str):
        return value
    if isinstance(value, Integral):
        return int(value)
    if isinstance(value, Real):
        return float(value)
    if isinstance(value, (list, tuple)):
        items = [_attr_value(key, v) for v in value]
        if all(isinstance(v, str) for v in items):
            return items
        if all(isinstance(v, (int, float)) for v in items):
            return items
    raise TypeError(
        f"config value {key!r} = {value!r} cannot be a netCDF attribute: use str, int, "
        "float, bool, or a flat list of numbers or of strings"
    )


def flatten_config(config: Mapping, prefix: str = CONFIG_PREFIX) -> dict:
    """Flatten nested mappings to dotted keys: ``{'physics': {'k_n': 1.0}}`` ->
    ``{'config.physics.k_n': 1.0}``.

    Bools become 0/1, None values are dropped, numbers and strings are kept, tuples become
    lists. Keys must not contain dots (the flattening could not be inverted).
    """
    out: dict = {}
    for key, value in config.items():
        key = str(key)
        if not key or "." in key:
            raise ValueError(f"config key {prefix + key!r}: keys must be non-empty, without '.'")
        if isinstance(value, Mapping):
            out.update(flatten_config(value, prefix=f"{prefix}{key}."))
            continue
        value = _attr_value(prefix + key, value)
        if value is not None:
            out[prefix + key] = value
    return out


def _plain(value):
    """An attribute value as read back (numpy) turned into plain Python."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def config_from_attrs(attrs: Mapping, prefix: str = CONFIG_PREFIX) -> dict:
    """Invert :func:`flatten_config`: the nested config stored in a file's attributes.

    What the flattening loses stays lost: bools come back as 0/1, and a one-element list
    comes back as its element (netCDF does not tell them apart).
    """
    config: dict = {}
    for key, value in attrs.items():
        if not key.startswith(prefix):
            continue
        *parents, leaf = key[len(prefix):].split(".")
        node = config
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = _plain(value)
    return config


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def provenance(config: Mapping, seed: int | None, step: str, *, title: str | None = None) -> dict:
    """Global attributes for a file written by pipeline stage ``step``.

    ``history`` holds this stage's line only; :func:`write_dataset` puts the inputs'
    lines before it.
    """
    now = _now()
    attrs = {
        "Conventions": CONVENTIONS,
        "title": title or TITLE,
        "source": f"crush {__version__} (git {git_commit()})",
        "references": REFERENCES,
        "date_created": now,
        "history": f"{now} crush {__version__}: {step}",
    }
    if seed is not None:
        attrs["seed"] = int(seed)
    attrs.update(flatten_config(config))
    return attrs


def _history_lines(source) -> list[str]:
    if isinstance(source, xr.Dataset):
        history = source.attrs.get("history", "")
    else:
        with xr.open_dataset(source, engine="netcdf4") as ds:
            history = ds.attrs.get("history", "")
    return [line for line in str(history).splitlines() if line.strip()]


def _check_cf(ds: xr.Dataset) -> None:
    missing = []
    for name, var in ds.variables.items():
        # decoded time variables keep their units in .encoding
        found = {**var.encoding, **var.attrs}
        lacks = [
            a for a in ("units", "long_name") if not (isinstance(found.get(a), str) and found[a])
        ]
        if lacks:
            missing.append(f"{name} (no {' or '.join(lacks)})")
    if missing:
        raise ValueError("variables without CF attributes: " + ", ".join(missing))


def _encoding(ds: xr.Dataset) -> dict:
    """Per-variable encoding: compression, float64 kept, integers as int32 (CF 1.8 has no
    64-bit integers; a value outside int32 is an error, not a silent wrap), no
    ``_FillValue`` on coordinates."""
    encoding = {}
    for name, var in ds.variables.items():
        enc = {}
        if var.dtype.kind in "biu":
            if var.size and (var.values.min() < INT32.min or var.values.max() > INT32.max):
                raise ValueError(f"{name}: integer values outside int32, which CF 1.8 needs")
            enc["dtype"] = "int32"
        elif var.dtype.kind == "f":
            enc["dtype"] = var.dtype  # no inherited downcast or packing
        if name in ds.dims:
            enc["_FillValue"] = None
        if var.dtype.kind in "biuf" and var.ndim > 0:
            enc.update(COMPRESSION)
        if enc:
            encoding[name] = enc
    return encoding


def with_index_coordinates(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` with an integer coordinate 0, 1, ... (``units = "1"``) on every dimension
    that has none (disc, snapshot, broken, fragment, ...): files of different runs then
    align on them, so ``xr.concat`` and ``xr.open_mfdataset`` combine them (a shorter
    dimension padded with NaN), and ``.sel(disc=k)`` works."""
    index = {dim: _index_coordinate(np.arange(ds.sizes[dim], dtype=np.int64), dim)
             for dim in ds.dims if dim not in ds.coords}
    return ds.assign_coords(index) if index else ds


def _index_coordinate(values, dim):
    """The index coordinate of ``dim`` as an ``xr.Variable`` with CF attributes."""
    return xr.Variable(dim, values, {"units": "1", "reduced_units": "1",
                                     "long_name": f"index along {dim}"})


#: the global attribute with the SHA-256 of a file's data (``data_sha256``), written by
#: ``write_dataset`` and checked by ``read_dataset``
DATA_SHA256 = "data_sha256"


def data_sha256(path: str | os.PathLike) -> str:
    """The SHA-256 of the data a NetCDF file stores: each variable's name, type, shape and
    raw values (as stored, no scaling or masking), in name order. Attributes are not in it,
    so that the checksum can be written into the file after its data."""
    import netCDF4

    digest = hashlib.sha256()
    with netCDF4.Dataset(path) as nc:
        nc.set_auto_maskandscale(False)
        for name in sorted(nc.variables):
            values = np.asarray(nc.variables[name][...])
            digest.update(f"{name}\0{values.dtype}\0{values.shape}\0".encode())
            if values.dtype.kind in "OSU":  # strings
                digest.update(repr(values.tolist()).encode())
            else:
                digest.update(np.ascontiguousarray(values).tobytes())
    return digest.hexdigest()


def stamp_checksum(path: str | os.PathLike) -> str:
    """Write the file's ``data_sha256`` into its global attribute ``DATA_SHA256`` (any
    earlier one, carried over from a dataset it was copied from, replaced)."""
    import netCDF4

    digest = data_sha256(path)
    with netCDF4.Dataset(path, "a") as nc:
        nc.setncattr(DATA_SHA256, digest)
    return digest


def open_dataset(path: str | os.PathLike) -> xr.Dataset:
    """``read_dataset``, with every variable's ``units`` set to its reduced unit (the
    file's ``reduced_units``; the file itself keeps CF's ``units = "1"``), so that xarray's
    plots label their axes in the model's units: ``open_dataset(p).kinetic_energy.plot()``
    reads "[k_n d^2]". The dataset read is for looking at, not for writing back."""
    ds = read_dataset(path)
    for var in ds.variables.values():
        if "reduced_units" in var.attrs:
            var.attrs["units"] = var.attrs["reduced_units"]
    return ds


def write_dataset(
    ds: xr.Dataset,
    path: str | os.PathLike,
    config: Mapping,
    seed: int | None,
    step: str,
    parents: Iterable[xr.Dataset | str | os.PathLike] = (),
    *,
    title: str | None = None,
) -> Path:
    """Write ``ds`` to ``path`` (NetCDF4, zlib) with provenance attributes.

    ``parents`` are the inputs of this stage, as datasets or file paths; their ``history``
    lines (and any already on ``ds``) come first, in order, each line once, then this
    stage's line. Other global attributes on ``ds`` are kept unless provenance sets them
    (old ``config.*`` keys are replaced). ``title``: the argument, else ``ds.attrs['title']``,
    else a generic one. Raises ValueError naming every variable that lacks ``units`` or
    ``long_name``. Parent directories are created. Returns the path.
    """
    _check_cf(ds)
    path = Path(path)
    for parent in parents:
        if isinstance(parent, (str, os.PathLike)) and same_file(path, parent):
            raise ValueError(f"write_dataset: {path} is the file of its input {parent}: an "
                             "output never overwrites an input")
    attrs = provenance(config, seed, step, title=title or ds.attrs.get("title"))

    lines: list[str] = []
    for source in [ds, *parents]:
        for line in _history_lines(source):
            if line not in lines:
                lines.append(line)
    if attrs["history"] not in lines:
        lines.append(attrs["history"])
    attrs["history"] = "\n".join(lines)

    kept = {
        k: v for k, v in ds.attrs.items() if k not in attrs and not k.startswith(CONFIG_PREFIX)
    }
    out = with_index_coordinates(ds.copy(deep=False))
    out.attrs = {**attrs, **kept}

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _atomic_temp(path)
    try:
        out.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=_encoding(out))
        stamp_checksum(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it 0600
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def read_dataset(path: str | os.PathLike) -> xr.Dataset:
    """Read a NetCDF file fully into memory and close it (so it can be replaced). A file
    that is not there raises FileNotFoundError; one that cannot be read (truncated,
    damaged, not NetCDF, an attribute that does not decode) or whose data do not match the
    checksum it carries (``DATA_SHA256``, written by ``write_dataset``) DamagedFileError
    naming it. A file without a checksum (written by other tools or before the package
    wrote one) is read as it is."""
    if not os.path.exists(path):
        raise FileNotFoundError(f"no such file: {path}")
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            ds = ds.load()
        saved = ds.attrs.get(DATA_SHA256)
        if saved is not None and saved != data_sha256(path):
            raise ValueError("its data do not match the checksum it carries")
    except (OSError, RuntimeError, ValueError, AttributeError, KeyError,
            UnicodeDecodeError) as err:
        raise DamagedFileError(
            f"cannot read {path} ({err}): the file is damaged or truncated; delete it and "
            "run the rule that makes it again") from None
    return ds


def write_table(frame: pd.DataFrame, path, units_path, units: Mapping, missing: str = "",
                html=None) -> None:
    """Write the table ``frame`` to the CSV ``path`` and its columns' units to the CSV
    ``units_path`` (columns ``column``, ``units``, one row per column of ``frame``, in its
    order): ``units[c]``, or ``missing`` for a column that ``units`` does not name; and, if
    ``html`` is a path, the same table as an HTML page with each column's unit under its
    name (what the Snakemake report shows in place of the CSV, which it cannot)."""
    frame.to_csv(path, index=False)
    column_units = [units.get(c, missing) for c in frame.columns]
    pd.DataFrame({"column": frame.columns, "units": column_units}).to_csv(units_path,
                                                                           index=False)
    if html is not None:
        write_table_html(frame, column_units, html, title=Path(path).name)


def write_table_html(frame: pd.DataFrame, column_units, path, title) -> None:
    """``frame`` as a self-contained HTML page: a header row of column names, a row of
    their units, the values as written to the CSV (numbers to 6 significant digits)."""
    import html as _html

    head = "".join(f"<th>{_html.escape(str(c))}</th>" for c in frame.columns)
    unit_row = "".join(f"<td><i>[{_html.escape(str(u))}]</i></td>" for u in column_units)

    def cell(v):
        if isinstance(v, float):
            return f"{v:.6g}"
        return _html.escape(str(v))

    body = "".join("<tr>" + "".join(f"<td>{cell(v)}</td>" for v in row) + "</tr>"
                   for row in frame.itertuples(index=False))
    page = (f"<!doctype html><html><head><meta charset='utf-8'><title>{_html.escape(title)}"
            "</title><style>body{font-family:sans-serif;font-size:12px}table{border-collapse:"
            "collapse}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}"
            "th{background:#eee}</style></head><body>"
            f"<p>{_html.escape(title)}: {len(frame)} rows; units under each column "
            "(reduced units: d, m, k_n)</p>"
            f"<table><thead><tr>{head}</tr><tr>{unit_row}</tr></thead><tbody>{body}</tbody>"
            "</table></body></html>")
    Path(path).write_text(page)


def file_sha256(path: str | os.PathLike) -> str:
    """SHA-256 of a file's bytes (identifies an input exactly)."""
    with open(path, "rb") as fh:
        return hashlib.sha256(fh.read()).hexdigest()


class DamagedFileError(ValueError):
    """An input file cannot be read or holds values a run cannot start from; the message
    names the file."""


def _atomic_temp(path: Path) -> str:
    """A temporary file next to ``path``, unique to this writer (its process id in the
    name): removes first the temporaries of ``path`` left by writers that no longer run
    (a process killed during a write leaves its temporary behind)."""
    for old in path.parent.glob(f".{path.name}.*.tmp"):
        try:
            pid = int(old.name[len(path.name) + 2:].split(".")[0])
        except ValueError:
            continue
        if pid != os.getpid() and not _alive(pid):
            old.unlink(missing_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.{os.getpid()}.",
                               suffix=".tmp")
    os.close(fd)
    return tmp


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def write_checkpoint(path, state, key):
    """Save a run's state (a ``run_shear`` or ``run_collision`` checkpoint, or a run's end)
    atomically: a temporary file unique to this writer, synced, then ``os.replace``.
    ``key`` identifies the run (inputs and parameters) it belongs to.

    Format: a NetCDF-4 file whose groups follow the state's dicts and lists, with the run
    key (JSON) and a SHA-256 of its contents in its global attributes
    (``crush.statefile``); ``ncdump -h`` shows its layout.
    """
    path = Path(path)
    tmp = _atomic_temp(path)
    try:
        write_state(tmp, state, key, about=f"crush run state, {path.name}")
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def read_checkpoint(path, key, set_aside=True):
    """The state saved at ``path`` if there is one for the run ``key``, else None, with
    the reason as the second value. A damaged checkpoint (not a state file, or its
    checksum not matching) is not used: with ``set_aside`` (a job's own checkpoint) it is
    moved to ``<path>.damaged`` and the run starts from the beginning, and the reason
    (starting ``warning:``) says so; without (a file the user named, ``--restart``) it is
    left where it is and the reason says that."""
    if not os.path.exists(path):
        return None, "no checkpoint"
    try:
        state, saved_key = read_state(path)
    except (StateFileError, OSError) as err:
        if not set_aside:
            return None, f"{path} is damaged ({err}); left where it is, not used"
        aside = f"{path}.damaged"
        os.replace(path, aside)
        return None, (f"warning: checkpoint {path} is damaged ({err}); moved to {aside}, "
                      "the run starts from the beginning")
    if saved_key != key_json(key):
        import json

        saved = json.loads(saved_key)
        if isinstance(saved, dict) and "code" in key and saved.get("code") != key["code"]:
            return None, (f"checkpoint {path} was written by other code (the package's "
                          "source has changed since): not used, the run starts from the "
                          "beginning")
        return None, f"checkpoint {path} is from another run (inputs or parameters changed)"
    return state, f"resuming from {path} at t = {state['sim']['t']:.6g}"


def declared_undefined(var) -> bool:
    """Whether a run file declares its variable ``var`` may be NaN: a scalar whose
    attributes say why (``comment``, e.g. e of a run that never separated) or whose long
    name says what NaN means there (``P_target``: "NaN: volume control")."""
    return var.ndim == 0 and (bool(var.attrs.get("comment"))
                              or "NaN" in str(var.attrs.get("long_name", "")))


def require_finite(ds, names, where=None):
    """Raise ``ValueError`` naming the file, the variable and the first index where one of
    the variables ``names`` of the run ``ds`` (the ones a table or a figure reads) is NaN
    or infinite, unless the file declares it undefined (``declared_undefined``): a damaged
    value stops at its first reader, never reaching a table or a figure. ``where``: the
    file's name (default: the file ``ds`` was read from). Returns ``ds``."""
    where = where or ds.encoding.get("source", "a run dataset")
    for name in names:
        if name not in ds:
            raise ValueError(f"{where}: no variable {name!r} (not a run of this kind?)")
        var = ds[name]
        if var.dtype.kind not in "fc":
            continue
        values = np.asarray(var.values, dtype=np.float64)
        bad = ~np.isfinite(values)
        if not bad.any() or declared_undefined(var):
            continue
        at = tuple(int(i) for i in np.argwhere(bad)[0])
        index = f"[{', '.join(map(str, at))}]" if at else ""
        raise ValueError(f"{where}: {name}{index} = {values[at]} is not finite and the file "
                         "does not declare it undefined: a damaged run file (make the run "
                         "again); no table or figure takes it")
    return ds


def checkpoint_path(output):
    """Where the job writing ``output`` (``results/<path>.nc``) keeps its checkpoint:
    ``results/checkpoints/<path>.ckpt``, beside no output (Snakemake removes a failed
    job's outputs, not this)."""
    rel = Path(output)
    if rel.parts[:1] != ("results",):
        raise ValueError(f"checkpoint_path: {output} is not under results/")
    return str(Path("results", "checkpoints", *rel.parts[1:]).with_suffix(".ckpt"))


def checkpoint_key(inputs, **params):
    """What a checkpoint must match to be resumed: the SHA-256 of each input file (in
    order), the run's parameters, and the package's source (``code_sha256``)."""
    return {"inputs_sha256": [file_sha256(path) for path in inputs], **params,
            "code": code_sha256()}


def run_checkpointed(run, path, key, every_s, log=print, start=None, **args):
    """``run(**args)`` (``crush.shear.run_shear`` or ``crush.collision.run_collision``)
    with its state saved to ``path`` every ``every_s`` seconds of wall time, resumed from
    ``path`` if a checkpoint of the run ``key`` is there (a damaged one is set aside and
    the run starts again), else from ``start`` if given (the end state of a shorter run
    that this one extends) or its beginning. Returns ``(dataset, resumed)``; the caller
    removes the checkpoint (``discard_checkpoint``) once the dataset is written."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    state, why = read_checkpoint(path, key)
    log(why)

    def save(st):
        write_checkpoint(path, st, key)
        log(f"checkpoint at t = {st['sim']['t']:.6g} -> {path}")

    ds = run(**args, restart=start if state is None else state, checkpoint=save,
             checkpoint_every_s=every_s)
    return ds, state is not None


def discard_checkpoint(path):
    """Remove the checkpoint at ``path``, if any (its run has written its output)."""
    if os.path.exists(path):
        os.remove(path)
