"""Pair geometry under the supported boundaries.

A boundary is a float64 array ``box`` of ``BOX_SIZE`` slots, so that one force kernel
serves every geometry; slot ``KIND`` says which boundary it is and the others are read by
the names below (the constructors ``open_space``, ``circular_wall`` and ``lees_edwards``
fill them). It is an array, not a tuple, because a run changes it: the Lees-Edwards image
offset advances every step, and a barostat moves the sides.

=====  =================  ==========================================================
kind   name               slots
=====  =================  ==========================================================
0      open space         none
1      circular wall      ``CENTRE_X, CENTRE_Y`` [d], ``RADIUS`` R [d], ``K_WALL``
                          wall stiffness [k_n]
2      Lees-Edwards       ``LX, LY`` sides [d], ``OFFSET`` image offset gamma_dot L_y t
                          mod L_x [d], ``JUMP`` velocity jump gamma_dot L_y
                          [d sqrt(k_n/m)]
=====  =================  ==========================================================

Kind 1 acts on single discs (``forces.wall_forces``); pairs see open space there.
Kind 2 is periodic in x and y with the images above/below shifted by the offset
(Lees & Edwards 1972); kind 2 with zero offset and jump is plain periodic.
"""

from collections import namedtuple

import numpy as np
from numba import njit

OPEN = 0
CIRCULAR_WALL = 1
LEES_EDWARDS = 2

BOX_SIZE = 5  #: slots of a ``box`` array
KIND = 0  #: slot of the boundary's kind
LX, LY, OFFSET, JUMP = 1, 2, 3, 4  #: slots of a Lees-Edwards box
CENTRE_X, CENTRE_Y, RADIUS, K_WALL = 1, 2, 3, 4  #: slots of a circular wall


def open_space():
    """The ``box`` of open space (no boundary)."""
    box = np.zeros(BOX_SIZE)
    box[KIND] = OPEN
    return box


def circular_wall(centre_x, centre_y, radius, k_wall):
    """The ``box`` of a rigid circular wall of radius ``radius`` [d] centred at
    ``(centre_x, centre_y)`` [d], pushing discs back with stiffness ``k_wall`` [k_n]."""
    box = open_space()
    box[KIND] = CIRCULAR_WALL
    box[CENTRE_X], box[CENTRE_Y], box[RADIUS], box[K_WALL] = centre_x, centre_y, radius, k_wall
    return box


def lees_edwards(lx, ly, offset=0.0, jump=0.0):
    """The ``box`` of a periodic ``lx`` x ``ly`` [d] cell whose images above and below are
    shifted by ``offset`` [d] and move at ``jump`` [d sqrt(k_n/m)] (plain periodic with
    both zero)."""
    box = open_space()
    box[KIND] = LEES_EDWARDS
    box[LX], box[LY], box[OFFSET], box[JUMP] = lx, ly, offset, jump
    return box


#: a Lees-Edwards box read into scalars for a hot loop (``image_of``): ``sheared`` (kind 2,
#: else open space), the sides ``lx, ly`` [d], the image ``offset`` [d] and velocity
#: ``jump`` [d sqrt(k_n/m)]
Image = namedtuple("Image", ["sheared", "lx", "ly", "offset", "jump"])


@njit(inline="always", cache=True)
def image_of(box):
    """The pair geometry of ``box`` as an ``Image`` of scalars (a circular wall's pairs see
    open space)."""
    return Image(box[KIND] == LEES_EDWARDS, box[LX], box[LY], box[OFFSET], box[JUMP])


#: below this share of a period a coordinate is certainly nearer than half a period to its
#: nearest image and inside the period from 0: ``periods_to_nearest`` and ``periods_below``
#: give 0 there without a division (the divisions' rounding cannot carry 0.49 or 0.99 to
#: the next integer, so the result is the formula's, bit for bit)
NEAR = 0.49
INSIDE = 0.99


@njit(inline="always", cache=True)
def periods_to_nearest(a, length):
    """``floor(a/length + 0.5)``: how many periods ``length`` [d] the separation ``a`` [d]
    lies from its nearest image (0 for most pairs, which are closer than half a period:
    then without the division)."""
    if abs(a) < NEAR * length:
        return 0.0
    return np.floor(a / length + 0.5)


@njit(inline="always", cache=True)
def periods_below(a, length):
    """``floor(a/length)``: the periods to take off coordinate ``a`` [d] to bring it into
    [0, length) (0 for a coordinate already well inside: then without the division)."""
    if 0.0 < a < INSIDE * length:
        return 0.0
    return np.floor(a / length)


@njit(inline="always", cache=True)
def min_image_le(dx, dy, image):
    """``min_image`` under an ``Image`` read once from the box, for hot loops where the
    compiler cannot prove that ``box`` is not written."""
    if not image.sheared:
        return dx, dy, 0.0
    if is_own_image(dx, dy, image):
        # what ``far_image`` gives then (no shift; the zero products kept for the signs
        # of zeros), in one branch where it takes two and a chain of multiply-adds (a
        # third of the shear workload's pair forces)
        return dx - 0.0 * image.offset, dy, -0.0 * image.jump
    return far_image(dx, dy, image)


@njit(inline="always", cache=True)
def is_own_image(dx, dy, image):
    """Whether a separation (dx, dy) [d] in the sheared box ``image`` is nearer than
    ``NEAR`` of a period both ways, as nearly all pairs' are: then it is its own nearest
    image (``far_image`` shifts it by nothing)."""
    return abs(dy) < NEAR * image.ly and abs(dx) < NEAR * image.lx


@njit(inline="always", cache=True)
def far_image(dx, dy, image):
    """The minimum image of a separation (dx, dy) [d] in the sheared box ``image`` by
    the periods it lies from it, and the x velocity jump [d sqrt(k_n/m)] of that image
    (``min_image``, for any separation)."""
    shift = periods_to_nearest(dy, image.ly)
    dx -= shift * image.offset
    dy -= shift * image.ly
    dx -= periods_to_nearest(dx, image.lx) * image.lx
    return dx, dy, -shift * image.jump


@njit(inline="always", cache=True)
def min_image(dx, dy, box):
    """Separation x_i - x_j under the boundary ``box``.

    Returns ``(dx, dy, dvx)``: the minimum-image separation [d] and the x velocity that
    must be added to v_i - v_j [d sqrt(k_n/m)] because j's nearest image lies across a
    sheared boundary (zero unless kind 2).
    """
    return min_image_le(dx, dy, image_of(box))


def min_image_array(dx, dy, box):
    """``min_image`` for numpy arrays of separations (diagnostics, not hot loops)."""
    if box[KIND] != LEES_EDWARDS:
        return dx, dy
    shift = np.floor(dy / box[LY] + 0.5)
    dx = dx - shift * box[OFFSET]
    dy = dy - shift * box[LY]
    return dx - np.floor(dx / box[LX] + 0.5) * box[LX], dy
