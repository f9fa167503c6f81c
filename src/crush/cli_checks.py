"""Checks of command-line arguments, shared by ``python -m crush`` and
``python -m crush.dev.validate_shear``.

The ``type=`` factories (``finite_float``, ``integer``, ``even_int``, ``thread_count``)
turn a value out of range into ``argparse.ArgumentTypeError``: argparse then prints a
one-line error naming the argument and exits with status 2, before anything is computed.
``nan`` and ``inf``, which ``float()`` accepts, are refused by every float argument.
``writable_output`` and ``writable_dir`` check an output path before the computation that
would write it: a folder that does not exist yet counts as writable where the nearest
existing folder above it is (the writers create the missing folders).
"""

import argparse
import math
import os
from pathlib import Path


def _bounds(lo, hi, lo_open, hi_open):
    """``lo``, ``hi`` as words: "> 0", ">= 0 and < 1" ("" without bounds)."""
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '<='} {hi:g}")
    return " and ".join(parts)


def _within(value, lo, hi, lo_open, hi_open):
    if lo is not None and (value <= lo if lo_open else value < lo):
        return False
    return hi is None or (value < hi if hi_open else value <= hi)


def _number(convert, noun, want, lo, hi, lo_open, hi_open):
    """argparse type: ``convert(text)`` (``noun`` in the message when it fails), finite and
    within the bounds (``want`` names what is accepted)."""
    bounds = _bounds(lo, hi, lo_open, hi_open)

    def parse(text):
        try:
            value = convert(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not {noun}: {text!r}") from None
        if not math.isfinite(value) or not _within(value, lo, hi, lo_open, hi_open):
            raise argparse.ArgumentTypeError(
                f"must be {want}" + (f" {bounds}" if bounds else "") + f", got {text}")
        return value

    parse.__name__ = convert.__name__
    return parse


def finite_float(lo=None, hi=None, lo_open=True, hi_open=True):
    """argparse type: a finite float, above ``lo`` and below ``hi`` where given (strictly,
    unless ``lo_open``/``hi_open`` is False)."""
    return _number(float, "a number", "a finite number", lo, hi, lo_open, hi_open)


def integer(lo=None, hi=None):
    """argparse type: an integer within [``lo``, ``hi``] where given."""
    return _number(int, "an integer", "an integer", lo, hi, False, False)


def even_int(lo=2, why="N/2 discs of each size"):
    """argparse type: an even integer >= ``lo`` (``why``: the reason, in the message)."""
    as_int = integer(lo)

    def parse(text):
        try:
            value = as_int(text)
        except argparse.ArgumentTypeError:
            value = None
        if value is None or value % 2:
            raise argparse.ArgumentTypeError(
                f"must be an even integer >= {lo} ({why}), got {text}")
        return value

    parse.__name__ = "even_int"
    return parse


positive_int = integer(lo=1)
non_negative_int = integer(lo=0)


def max_threads():
    """The most threads numba can use in this process, ``numba.config.NUMBA_NUM_THREADS``."""
    import numba

    return int(numba.config.NUMBA_NUM_THREADS)


def thread_count(text):
    """argparse type: a numba thread count, 1 to ``max_threads()``."""
    limit = max_threads()
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or not 1 <= value <= limit:
        raise argparse.ArgumentTypeError(
            f"must be an integer from 1 to {limit} (numba.config.NUMBA_NUM_THREADS, set by "
            f"the environment variable NUMBA_NUM_THREADS), got {text}")
    return value


def writable_dir(path):
    """Raise ``ValueError`` unless ``path`` is a writable folder, or a folder that can be
    created (the nearest existing folder above it is writable). Returns ``path``."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ValueError(f"{path} is not a folder")
    top = p.absolute()
    while not top.exists():
        top = top.parent
    if not top.is_dir():
        raise ValueError(f"cannot create the folder {path}: {top} is not a folder")
    if not os.access(top, os.W_OK | os.X_OK):
        raise ValueError(f"cannot write in {path}: the folder {top} is not writable")
    return path


def writable_output(path):
    """Raise ``ValueError`` unless a file can be written at ``path``: not a folder,
    writable if it exists, in a folder that ``writable_dir`` accepts. Returns ``path``."""
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"{path} is a folder, not a file")
    if p.exists() and not os.access(p, os.W_OK):
        raise ValueError(f"{path} exists and is not writable")
    writable_dir(p.parent)
    return path


def same_file(a, b):
    """Whether paths ``a`` and ``b`` name one file (through links, or one path resolved)."""
    try:
        return os.path.samefile(a, b)
    except OSError:  # one of them does not exist yet
        return Path(a).resolve() == Path(b).resolve()


def distinct_files(inputs, outputs):
    """Raise ``ValueError`` if an output (``{flag: path}``, None for an unset one) names the
    file of an input or of another output, before any work: a run never overwrites what
    it reads, nor writes two products into one file."""
    named = [(flag, path) for flag, path in inputs.items() if path is not None]
    for flag, path in outputs.items():
        if path is None:
            continue
        for other, there in named:
            if same_file(path, there):
                raise ValueError(f"{flag} {path} is the file of {other}: an output never "
                                 "overwrites an input or another output; choose another path")
        named.append((flag, path))


def readable_input(path):
    """Raise ``ValueError`` unless ``path`` is a readable file. Returns ``path``."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{path} is not a file" if p.exists() else f"{path} does not exist")
    if not os.access(p, os.R_OK):
        raise ValueError(f"{path} is not readable")
    return path


def _as_type(check, name):
    def parse(text):
        try:
            return check(text)
        except ValueError as err:
            raise argparse.ArgumentTypeError(str(err)) from None

    parse.__name__ = name
    return parse


#: argparse types: ``writable_output``, ``writable_dir`` and ``readable_input`` at parse time
output_file = _as_type(writable_output, "output_file")
input_file = _as_type(readable_input, "input_file")
output_dir = _as_type(writable_dir, "output_dir")


def plain(text):
    """A docstring as help text: without reStructuredText's double backquotes."""
    return text.replace("``", "")


class DefaultsHelp(argparse.ArgumentDefaultsHelpFormatter):
    """Help that gives each argument's default, where it has one."""

    def _get_help_string(self, action):
        if action.required or action.default in (None, [], False, argparse.SUPPRESS):
            return action.help
        return super()._get_help_string(action)
