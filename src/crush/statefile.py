"""A run's state in a NetCDF-4 file: what a checkpoint or a run's end keeps to continue it.

The state of ``run_shear`` and ``run_collision`` (``restart=``) is a tree of dicts, lists
and tuples whose leaves are numpy arrays, Python or numpy scalars, strings and the
``Discs``. It is written as one NetCDF-4 file whose groups follow the tree, so that
``ncdump -h`` shows what a restart holds and any NetCDF reader can take a disc's position
or a bond list out of it:

- a dict is a group, each key a member (a variable or a sub-group of that name);
- a list or tuple is a group named like it with members ``item_0, item_1, ...``, or, when
  every item is a dict with the same keys, each holding scalars of one type or arrays of
  one shape (a run's series of samples), a group of one variable per key along the
  dimension ``record`` (a key whose scalars mix types of one dtype, a Python float and
  np.float64, has beside it ``<key>__crush_type``: each record's type, an index into its
  attribute ``crush_types``); when every item is a number or
  an array of one shape and dtype, one variable with the items along its first dimension;
- an array is a variable (dimensions ``<name>_0, <name>_1, ...``), a scalar a variable of
  no dimension, a string a variable of type string, ``Discs`` a group of its per-disc
  arrays (``crush.engine.Discs``: x, y, vx, vy, w, d, m, inertia, body);
- every group and variable says what it was in the attribute ``crush_kind`` (and a
  scalar its Python type in ``crush_type``), so that reading gives back the same tree,
  values bit for bit.

The global attributes name the format (``crush_state_format``), the run the state belongs
to (``run_key``, JSON) and a SHA-256 (``sha256``) of every variable's name, type, shape and
bytes and every attribute but itself, in the file's order: a file changed on disk, or
written in part, does not match it. The file is written to a temporary beside the target
and moved into place (``crush.io.write_checkpoint``).
"""

from __future__ import annotations

import hashlib
import json

import netCDF4
import numpy as np

#: the version of this layout, in the attribute ``crush_state_format``
STATE_FORMAT = 1

_SCALARS = {"int": int, "float": float, "bool": bool}


class StateFileError(ValueError):
    """A state file that is not one, or whose contents do not match its checksum."""


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} in a run key")


def key_json(key) -> str:
    """The run ``key`` (dicts, lists, numbers, strings) as canonical JSON; two keys are the
    same run exactly when their JSON is the same (tuples read as lists)."""
    return json.dumps(key, sort_keys=True, default=_json_default)


def _is_scalar(v):
    return isinstance(v, (bool, int, float, np.bool_, np.integer, np.floating))


def _scalar_type(v):
    """The name under which a scalar's type is restored."""
    if type(v) in (bool, int, float):  # np.float64 is a float: its dtype below
        return type(v).__name__
    return np.asarray(v).dtype.str  # numpy scalar: its dtype, byte order included


def _put_array(group, name, arr, kind):
    arr = np.asarray(arr, order="C")  # (np.ascontiguousarray makes a 0-d array 1-d)
    dims = []
    for axis, size in enumerate(arr.shape):
        dim = f"{name}_{axis}"
        group.createDimension(dim, size)
        dims.append(dim)
    dtype = np.uint8 if arr.dtype == np.bool_ else arr.dtype
    var = group.createVariable(name, dtype, dims)
    var.set_auto_maskandscale(False)
    if arr.size:
        var[...] = arr.astype(dtype, copy=False)
    var.setncattr("crush_kind", kind)
    var.setncattr("crush_dtype", arr.dtype.str)
    return var


def _column_type(v):
    """How a record's value is kept: a scalar's type name, or ``shape:dtype`` of an
    array (None for anything else)."""
    if _is_scalar(v):
        return _scalar_type(v)
    if isinstance(v, np.ndarray):
        return f"array{list(v.shape)}:{v.dtype.str}"
    return None


#: the numpy dtype in which a Python scalar's value is kept
_PYTHON_DTYPES = {"int": np.dtype(np.int64).str, "float": np.dtype(np.float64).str,
                  "bool": np.dtype(np.bool_).str}


def _scalar_dtype(t):
    """The dtype (its ``str``) that holds the values of scalars of type name ``t``."""
    return _PYTHON_DTYPES.get(t, t)


def _type_variable(key):
    """The name of the variable that holds a mixed column's type per record."""
    return f"{key}__crush_type"


def _column_types(items, key):
    """The distinct type names of the values under ``key`` in the records ``items``, in
    the order they first come, if they can make one column: one type, or scalars whose
    values one dtype holds (a Python float and np.float64); else None."""
    types = list(dict.fromkeys(_column_type(r[key]) for r in items))
    if None in types:
        return None
    if len(types) == 1:
        return types
    scalars = all(not t.startswith("array") for t in types)
    return types if scalars and len({_scalar_dtype(t) for t in types}) == 1 else None


def _records(items):
    """``{key: its _column_types}`` if ``items`` is a non-empty list of dicts with the same
    keys whose values under each key are scalars of one dtype (of one type, or Python and
    numpy scalars of it: a column keeps each record's type) or arrays of one shape and
    dtype; else None."""
    if not items or not all(isinstance(r, dict) for r in items):
        return None
    keys = list(items[0])
    if not all(list(r) == keys for r in items):
        return None
    if any(_type_variable(k) in keys for k in keys):
        return None
    columns = {k: _column_types(items, k) for k in keys}
    return None if None in columns.values() else columns


def _stackable(items):
    """True if ``items`` (at least one) are arrays or numbers of one shape, dtype and type."""
    if not items:
        return False
    first = items[0]
    if _is_scalar(first):
        t = _scalar_type(first)
        return all(_is_scalar(v) and _scalar_type(v) == t for v in items)
    if isinstance(first, np.ndarray):
        return all(isinstance(v, np.ndarray) and v.shape == first.shape
                   and v.dtype == first.dtype for v in items)
    return False


def _write(group, name, value):
    from .engine import Discs

    if isinstance(value, dict):
        sub = group.createGroup(name)
        sub.setncattr("crush_kind", "dict")
        sub.setncattr("crush_members", json.dumps(list(value)))  # netCDF lists them apart
        for k, v in value.items():
            if not isinstance(k, str) or not k or "/" in k:
                raise TypeError(f"state key {k!r} under {name!r}: keys are non-empty strings")
            _write(sub, k, v)
    elif isinstance(value, (list, tuple)):
        seq = "tuple" if isinstance(value, tuple) else "list"
        items = list(value)
        columns = _records(items)
        if columns is not None:
            sub = group.createGroup(name)
            sub.setncattr("crush_kind", f"{seq}:records")
            sub.setncattr("crush_keys", json.dumps(list(columns)))
            sub.createDimension("record", len(items))
            for k, types in columns.items():
                arr = np.array([r[k] for r in items])
                if len(types) > 1:  # one dtype (_column_types), each record's type apart
                    arr = arr.astype(_scalar_dtype(types[0]), copy=False)
                    which = sub.createVariable(_type_variable(k), np.uint8, ["record"])
                    which[...] = np.array([types.index(_column_type(r[k])) for r in items],
                                          dtype=np.uint8)
                    which.setncattr("crush_kind", "column types")
                    which.setncattr("crush_types", json.dumps(types))
                dims = ["record"]
                for axis, size in enumerate(arr.shape[1:]):
                    sub.createDimension(f"{k}_{axis + 1}", size)
                    dims.append(f"{k}_{axis + 1}")
                kept = np.uint8 if arr.dtype == np.bool_ else arr.dtype
                var = sub.createVariable(k, kept, dims)
                var.set_auto_maskandscale(False)
                if arr.size:
                    var[...] = arr.astype(kept, copy=False)
                var.setncattr("crush_kind", "column")
                var.setncattr("crush_type", types[0] if len(types) == 1 else "mixed")
        elif _stackable(items):
            arr = np.stack([np.asarray(v) for v in items])
            var = _put_array(group, name, arr, f"{seq}:stack")
            if _is_scalar(items[0]):
                var.setncattr("crush_type", _scalar_type(items[0]))
        else:
            sub = group.createGroup(name)
            sub.setncattr("crush_kind", seq)
            sub.setncattr("crush_length", len(items))
            for k, v in enumerate(items):
                _write(sub, f"item_{k}", v)
    elif isinstance(value, Discs):
        sub = group.createGroup(name)
        sub.setncattr("crush_kind", "Discs")
        for field in _DISC_FIELDS:
            _put_array(sub, field, getattr(value, field), "array")
    elif isinstance(value, np.ndarray):
        _put_array(group, name, value, "array")
    elif _is_scalar(value):
        var = _put_array(group, name, np.asarray(value), "scalar")
        var.setncattr("crush_type", _scalar_type(value))
    elif isinstance(value, str):
        var = group.createVariable(name, str)
        var[0] = value
        var.setncattr("crush_kind", "str")
    elif value is None:
        group.createGroup(name).setncattr("crush_kind", "none")
    else:
        raise TypeError(f"state {name!r}: cannot keep a {type(value).__name__} in a state file")


#: the per-disc arrays that make a ``Discs`` (its constructor's order)
_DISC_FIELDS = ("x", "y", "vx", "vy", "w", "d", "m", "inertia", "body")


def _array(var):
    """The variable's array in the dtype it was written from (no masking: values are
    values)."""
    var.set_auto_maskandscale(False)
    dtype = np.dtype(var.getncattr("crush_dtype"))
    data = np.asarray(var[...]) if var.size else np.empty(var.shape)
    return np.array(data, dtype=dtype).reshape(var.shape)


def _restore_scalar(arr, t):
    """A scalar of the Python type named ``t`` (int, float, bool) or of the numpy dtype
    ``t``."""
    if t in _SCALARS:
        return _SCALARS[t](arr.item())
    return np.asarray(arr, dtype=np.dtype(t))[()]


def _read_var(var):
    kind = var.getncattr("crush_kind")
    if kind == "str":
        return str(var[0])
    if kind == "array":
        return _array(var)
    if kind == "scalar":
        return _restore_scalar(_array(var), var.getncattr("crush_type"))
    seq, _, how = kind.partition(":")
    if how == "stack":
        arr = _array(var)
        if "crush_type" in var.ncattrs():
            items = [_restore_scalar(a, var.getncattr("crush_type")) for a in arr]
        else:
            items = [a.copy() for a in arr]
        return tuple(items) if seq == "tuple" else items
    raise StateFileError(f"variable {var.name}: unknown kind {kind!r}")


def _read_group(group):
    from .engine import Discs

    kind = group.getncattr("crush_kind")
    if kind == "dict":
        out = {}
        for name in _member_order(group):
            out[name] = _read_member(group, name)
        return out
    if kind in ("list", "tuple"):
        items = [_read_member(group, f"item_{k}") for k in range(group.getncattr("crush_length"))]
        return tuple(items) if kind == "tuple" else items
    if kind.endswith(":records"):
        keys = json.loads(group.getncattr("crush_keys"))
        cols = {}
        for k in keys:
            var = group.variables[k]
            var.set_auto_maskandscale(False)
            arr = np.asarray(var[...]) if var.size else np.empty(var.shape)
            t = var.getncattr("crush_type")
            if t.startswith("array"):
                dtype = np.dtype(t.split(":", 1)[1])
                cols[k] = [np.array(a, dtype=dtype) for a in arr]
            elif t == "mixed":
                which = group.variables[_type_variable(k)]
                which.set_auto_maskandscale(False)
                names = json.loads(which.getncattr("crush_types"))
                cols[k] = [_restore_scalar(np.asarray(a), names[i])
                           for a, i in zip(arr, np.asarray(which[...]))]
            else:
                cols[k] = [_restore_scalar(np.asarray(a), t) for a in arr]
        items = [{k: cols[k][n] for k in keys} for n in range(len(group.dimensions["record"]))]
        return tuple(items) if kind.startswith("tuple") else items
    if kind == "Discs":
        return Discs(*(_array(group.variables[f]) for f in _DISC_FIELDS))
    if kind == "none":
        return None
    raise StateFileError(f"group {group.path}: unknown kind {kind!r}")


def _member_order(group):
    """A dict group's members in the order they were written (``crush_members``)."""
    return json.loads(group.getncattr("crush_members"))


def _read_member(group, name):
    if name in group.groups:
        return _read_group(group.groups[name])
    if name in group.variables:
        return _read_var(group.variables[name])
    raise StateFileError(f"{group.path}: no member {name!r}")


def _digest(ds):
    """SHA-256 over every group's attributes (but ``sha256``), its variables' names, types,
    shapes and bytes and its sub-groups, in the file's order."""
    h = hashlib.sha256()

    def walk(group):
        h.update(f"group {group.path}\n".encode())
        for a in group.ncattrs():
            if a != "sha256":
                h.update(f"attr {a}={group.getncattr(a)!r}\n".encode())
        for name, var in group.variables.items():
            h.update(f"var {name} {var.dtype} {var.shape}\n".encode())
            for a in var.ncattrs():
                h.update(f"attr {a}={var.getncattr(a)!r}\n".encode())
            if var.dtype is str:
                h.update(str(var[0]).encode())
            elif var.size:
                var.set_auto_maskandscale(False)
                h.update(np.ascontiguousarray(var[...]).tobytes())
        for sub in group.groups.values():
            walk(sub)

    walk(ds)
    return h.hexdigest()


def write_state(path, state, key, about=""):
    """Write ``state`` (a dict: the tree above) for the run ``key`` to ``path`` (a new
    file; the caller makes it atomic). ``about``: one line saying what it is."""
    if not isinstance(state, dict):
        raise TypeError("a run's state is a dict")
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        ds.setncattr("crush_state_format", STATE_FORMAT)
        ds.setncattr("title", about or "crush run state")
        ds.setncattr("run_key", key_json(key))
        ds.setncattr("crush_kind", "dict")
        ds.setncattr("crush_members", json.dumps(list(state)))
        for k, v in state.items():
            _write(ds, k, v)
        ds.setncattr("sha256", _digest(ds))


def read_state(path):
    """``(state, key_json)`` of the state file at ``path``; StateFileError if it is not one
    or its contents do not match its checksum."""
    try:
        ds = netCDF4.Dataset(path, "r")
    except OSError as err:
        raise StateFileError(f"not a NetCDF file ({err})") from None
    with ds:
        if "crush_state_format" not in ds.ncattrs():
            raise StateFileError("not a crush state file (no attribute crush_state_format)")
        if int(ds.getncattr("crush_state_format")) != STATE_FORMAT:
            raise StateFileError(f"state format {ds.getncattr('crush_state_format')}, this "
                                 f"code reads {STATE_FORMAT}")
        try:
            digest = _digest(ds)
        except (RuntimeError, OSError) as err:
            raise StateFileError(f"unreadable contents ({err})") from None
        if digest != ds.getncattr("sha256"):
            raise StateFileError("its SHA-256 does not match the one written (changed on disk)")
        return _read_group(ds), ds.getncattr("run_key")
