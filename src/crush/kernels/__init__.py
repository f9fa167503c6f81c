"""Numba kernels: small pure functions over flat float64/int arrays.

Nothing here reads files, holds configuration objects or prints. Units are the
project's reduced units (d = m = k_n = 1) unless a docstring says otherwise.
"""
