"""Numba kernels: small pure functions over flat float64/int arrays.

Nothing here reads files, holds configuration objects or prints. Units are the
project's reduced units (d = m = k_n = 1) unless a docstring says otherwise.
"""


def prange_only():
    """``parallel=`` of every kernel: parallel loops where the source says ``prange`` and
    nowhere else. By default numba also turns each array expression (``np.zeros``, ``a +=
    b`` on a row, ``a.max()``) into a parallel region of its own, about 0.5 us each, which
    at N = 10^3 discs costs as much as the pair forces. A new dict for each kernel: numba
    empties the one it is given."""
    return {"comprehension": False, "reduction": False, "inplace_binop": False,
            "setitem": False, "numpy": False, "stencil": False, "fusion": False,
            "prange": True}
