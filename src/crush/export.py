"""Snapshots of a run for particle viewers: extended XYZ for OVITO (written by ``ase.io``)
and VTK for ParaView (written by ``meshio``, one ``.vtu`` file per snapshot, the intact
bonds as lines). Each disc carries its position and velocity [d, d sqrt(k_n/m)] (z = 0),
radius [d], spin [sqrt(k_n/m)], the crushable particle it was built into (``body``) and
its fragment at the snapshot. A shear run's frames carry its box (L x L_y, periodic in x
and y; Lees-Edwards images are not unfolded). ``crush export RUN.nc --format xyz|vtk -o
OUT``."""

from pathlib import Path

import numpy as np

#: the formats and their file endings
FORMATS = {"xyz": ".xyz", "vtk": ".vtu"}


def frames(ds):
    """The snapshots of a collision or shear dataset as a list of dicts: ``position`` and
    ``velocity`` (n, 3), ``radius``, ``spin``, ``body``, ``fragment`` (n), ``bonds`` (m, 2),
    ``clock`` (time or strain of the snapshot) and ``box`` ((L_x, L_y) or None)."""
    if ds.sizes.get("snapshot", 0) == 0:
        raise ValueError("the run has no snapshots (collision: collision.snapshots, or the "
                         "Fig. 1 run; shear: shear.snapshot_strains)")
    for name in ("snap_vx", "snap_bond_i"):
        if name not in ds:
            raise ValueError(f"the run's snapshots lack {name}: it was made by an older "
                             "version of crush; run it again")
    n = ds.sizes["disc"]
    counts = ds.snap_n_bond.values.astype(np.int64)
    starts = np.concatenate([[0], np.cumsum(counts)])
    bi, bj = ds.snap_bond_i.values.astype(np.int64), ds.snap_bond_j.values.astype(np.int64)
    shear = "strain" in ds and "snapshot_strain" in ds
    clocks = ds.snapshot_strain.values if shear else ds.snapshot_time.values
    out = []
    for k in range(ds.sizes["snapshot"]):
        zeros = np.zeros(n)
        box = None
        if shear:  # the box height at the snapshot's strain (changes under pressure control)
            at = int(np.argmin(np.abs(ds.strain.values - clocks[k])))
            box = (float(ds.L), float(ds.L_y.values[at]))
        out.append({
            "position": np.column_stack([ds.snap_x.values[k], ds.snap_y.values[k], zeros]),
            "velocity": np.column_stack([ds.snap_vx.values[k], ds.snap_vy.values[k], zeros]),
            "radius": 0.5 * ds.diameter.values, "spin": ds.snap_w.values[k],
            "body": ds.body.values.astype(np.int64),
            "fragment": ds.fragment.values[k].astype(np.int64),
            "bonds": np.column_stack([bi[starts[k]:starts[k + 1]], bj[starts[k]:starts[k + 1]]]),
            "clock": float(clocks[k]), "box": box})
    return out


def write_xyz(ds, path):
    """All snapshots of ``ds`` as one extended XYZ file (a frame each) at ``path``."""
    import ase
    import ase.io

    images = []
    for f in frames(ds):
        atoms = ase.Atoms(symbols=["X"] * len(f["radius"]), positions=f["position"],
                          velocities=f["velocity"])
        if f["box"] is not None:
            atoms.set_cell([f["box"][0], f["box"][1], 1.0])
            atoms.set_pbc([True, True, False])
        for name in ("radius", "spin", "body", "fragment"):
            atoms.new_array(name, f[name])
        atoms.info["clock"] = f["clock"]
        images.append(atoms)
    ase.io.write(path, images, format="extxyz")
    return [Path(path)]


def write_vtk(ds, path):
    """Each snapshot of ``ds`` as a VTK unstructured grid, ``<stem>_<k>.vtu`` beside
    ``path``: the discs as vertices with their data, the intact bonds as lines."""
    import meshio

    path = Path(path)
    written = []
    for k, f in enumerate(frames(ds)):
        n = len(f["radius"])
        mesh = meshio.Mesh(
            f["position"], [("vertex", np.arange(n).reshape(-1, 1)), ("line", f["bonds"])],
            point_data={"velocity": f["velocity"], "radius": f["radius"], "spin": f["spin"],
                        "body": f["body"], "fragment": f["fragment"]})
        out = path.with_name(f"{path.stem}_{k}{FORMATS['vtk']}")
        meshio.write(out, mesh, file_format="vtu")
        written.append(out)
    return written


def export(ds, path, fmt):
    """Write the snapshots of ``ds`` in format ``fmt`` (``FORMATS``); returns the files."""
    if fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r}: one of {', '.join(FORMATS)}")
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    return {"xyz": write_xyz, "vtk": write_vtk}[fmt](ds, path)
