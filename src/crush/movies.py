"""Animations of a collision and of a shear run: discs to scale, coloured by fragment
(connected components of intact bonds; single discs grey), time and strain stamped on each
frame. From the snapshots a run records; written as animated GIF with Pillow (through
matplotlib's ``PillowWriter``).
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402

from .figures import fragment_colours  # noqa: E402


def _colours(labels):
    labels = np.asarray(labels, dtype=np.int64)
    return fragment_colours(labels, np.bincount(labels))


def _animate(path, d, frames, limits, stamp, fps, dpi, title):
    """Write the GIF: ``frames`` is a list of ``(x, y, labels)``, ``stamp(k)`` the text of
    frame k, ``limits`` the axes' ``(x0, x1, y0, y1)`` [d]."""
    if not frames:
        raise ValueError(f"{path}: the run recorded no snapshots to animate")
    width = 5.5
    x0, x1, y0, y1 = limits
    fig, ax = plt.subplots(figsize=(width, width * (y1 - y0) / (x1 - x0) + 0.7))
    x, y, labels = frames[0]
    coll = EllipseCollection(d, d, np.zeros_like(d), units="xy",
                             offsets=np.column_stack([x, y]), offset_transform=ax.transData,
                             facecolors=_colours(labels), edgecolors="none")
    ax.add_collection(coll)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [d]")
    ax.set_ylabel("y [d]")
    ax.set_title(title, fontsize=8)
    text = ax.text(0.02, 0.98, stamp(0), transform=ax.transAxes, va="top", fontsize=8,
                   bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none"})
    fig.tight_layout()

    def draw(k):
        x, y, labels = frames[k]
        coll.set_offsets(np.column_stack([x, y]))
        coll.set_facecolors(_colours(labels))
        text.set_text(stamp(k))
        return coll, text

    anim = FuncAnimation(fig, draw, frames=len(frames), blit=False)
    anim.save(path, writer=PillowWriter(fps=fps), dpi=dpi)
    plt.close(fig)
    return path


def _snapshots(ds):
    """The ``(x, y, labels)`` of every snapshot a run's dataset holds."""
    xs, ys, labels = ds["snap_x"].values, ds["snap_y"].values, ds["fragment"].values
    return [(xs[k], ys[k], labels[k]) for k in range(xs.shape[0])]


def collision_movie(ds, path, fps=8, dpi=60):
    """GIF of a collision run's snapshots (``crush.collision.run_collision``), framed on
    the region every snapshot covers."""
    d = ds["diameter"].values
    xs, ys = ds["snap_x"].values, ds["snap_y"].values
    pad = d.max()
    limits = (xs.min() - pad, xs.max() + pad, ys.min() - pad, ys.max() + pad)
    frames = _snapshots(ds)
    times = ds["snapshot_time"].values
    v = float(ds.V)

    def stamp(k):
        return f"t* = {times[k]:.0f} = {times[k] * v:.0f} d/V"

    title = (f"collision N = {int(ds.N)}, V* = {v:.3g}, b = {float(ds.b):.2g} D; colour: "
             "fragment, grey: single discs")
    return _animate(path, d, frames, limits, stamp, fps, dpi, title)


def shear_movie(ds, path, fps=8, dpi=60):
    """GIF of a shear run's snapshots (``crush.shear.run_shear``) in its periodic box."""
    d = ds["diameter"].values
    side = float(ds.L)
    frames = _snapshots(ds)
    strains = ds["snapshot_strain"].values
    rate = float(ds.gamma_dot)

    def stamp(k):
        return f"strain {strains[k]:.3f}, t* = {strains[k] / rate:.4g}"

    title = (f"shear M = {int(ds.n_particles)}, N = {int(ds.N)}, gamma_dot* = {rate:.3g}; "
             "colour: fragment, grey: single discs")
    return _animate(path, d, frames, (0.0, side, 0.0, side), stamp, fps, dpi, title)


def gif_page(gif, page):
    """An HTML page at ``page`` that shows the GIF ``gif`` (embedded, base64), so that a
    report which shows pages but not GIFs plays it."""
    import base64
    from pathlib import Path

    data = base64.b64encode(Path(gif).read_bytes()).decode("ascii")
    Path(page).write_text("<!doctype html><html><head><meta charset='utf-8'><title>"
                          f"{Path(gif).name}</title></head><body style='margin:0'>"
                          f"<img alt='{Path(gif).name}' style='max-width:100%' "
                          f"src='data:image/gif;base64,{data}'></body></html>")
