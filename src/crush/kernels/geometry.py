"""Pair geometry under the supported boundaries.

A boundary is encoded as a float64 array ``box`` of length 5 so that one force kernel
serves every geometry:

=====  =================  ==========================================================
kind   name               box[1:5]
=====  =================  ==========================================================
0      open space         unused
1      circular wall      centre x, centre y, radius R [d], wall stiffness [k_n]
2      Lees-Edwards       L_x [d], L_y [d], image offset gamma_dot L_y t mod L_x [d],
                          velocity jump gamma_dot L_y [d sqrt(k_n/m)]
=====  =================  ==========================================================

Kind 1 acts on single discs (``forces.wall_forces``); pairs see open space there.
Kind 2 is periodic in x and y with the images above/below shifted by the offset
(Lees & Edwards 1972); kind 2 with zero offset and jump is plain periodic.
"""

import numpy as np
from numba import njit

OPEN = 0
CIRCULAR_WALL = 1
LEES_EDWARDS = 2


def make_box(kind=OPEN, a=0.0, b=0.0, c=0.0, e=0.0):
    """Return the ``box`` array for a boundary (see module docstring)."""
    return np.array([float(kind), a, b, c, e], dtype=np.float64)


@njit(inline="always", cache=True)
def min_image_le(dx, dy, sheared, lx, ly, offset, jump):
    """``min_image`` with the box unpacked into scalars (``sheared``: kind 2), for hot
    loops where the compiler cannot prove that ``box`` is not written."""
    if not sheared:
        return dx, dy, 0.0
    shift = np.floor(dy / ly + 0.5)
    dx -= shift * offset
    dy -= shift * ly
    dx -= np.floor(dx / lx + 0.5) * lx
    return dx, dy, -shift * jump


@njit(inline="always", cache=True)
def min_image(dx, dy, box):
    """Separation x_i - x_j under the boundary ``box``.

    Returns ``(dx, dy, dvx)``: the minimum-image separation [d] and the x velocity that
    must be added to v_i - v_j [d sqrt(k_n/m)] because j's nearest image lies across a
    sheared boundary (zero unless kind 2).
    """
    if box[0] != LEES_EDWARDS:
        return dx, dy, 0.0
    lx = box[1]
    ly = box[2]
    shift = np.floor(dy / ly + 0.5)
    dx -= shift * box[3]
    dy -= shift * ly
    dx -= np.floor(dx / lx + 0.5) * lx
    return dx, dy, -shift * box[4]


def min_image_array(dx, dy, box):
    """``min_image`` for numpy arrays of separations (diagnostics, not hot loops)."""
    if box[0] != LEES_EDWARDS:
        return dx, dy
    shift = np.floor(dy / box[2] + 0.5)
    dx = dx - shift * box[3]
    dy = dy - shift * box[2]
    return dx - np.floor(dx / box[1] + 0.5) * box[1], dy
