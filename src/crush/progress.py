"""Progress reporting for long runs: a line at a steady wall-clock cadence (for logs),
or a one-line bar redrawn in place when the stream is a terminal."""

import sys
import time


def report_compilation(stream=None):
    """Say in ``stream`` (default stderr) when Numba compiles a kernel: the first call of
    each after the code changed, or on a machine without its cache, takes seconds to
    minutes with no step taken (a kernel loaded from the cache says nothing). Returns the
    listener (``numba.core.event.unregister("numba:compile", it)`` stops it)."""
    from numba.core import event

    out = sys.stderr if stream is None else stream
    seen = []

    class Compiling(event.Listener):
        def on_start(self, ev):
            name = ev.data["dispatcher"].py_func.__qualname__
            first = "" if seen else " (Numba, once per kernel; cached for the next runs)"
            seen.append(name)
            out.write(f"{time.strftime('%H:%M:%S')} compiling {name}{first}\n")
            out.flush()

        def on_end(self, ev):
            pass

    listener = Compiling()
    event.register("numba:compile", listener)
    return listener


class Progress:
    """Report ``(t, N_bond)`` of a run that goes to ``t_end`` [sqrt(m/k_n)].

    ``every_s``: seconds of wall time between log lines. Each report gives the simulated
    time (or ``measure``: ``(name, unit, function of t)``, e.g. the strain of a shear run),
    steps per second, N_bond and the estimated time left at the current rate to
    ``t_end``; with ``may_end_early`` (a run that stops when its end condition is met)
    that estimate is a bound and says so.
    """

    def __init__(self, t_end, dt, label="run", stream=None, every_s=10.0, measure=None,
                 may_end_early=False):
        self.t_end, self.dt, self.label = float(t_end), float(dt), label
        self.stream = sys.stderr if stream is None else stream
        self.every_s = every_s
        self.measure = ("t", "sqrt(m/k_n)", lambda t: t) if measure is None else measure
        self.may_end_early = may_end_early
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.start = self.last = time.perf_counter()
        self.t_last = None

    def __call__(self, t, n_bond, force=False):
        now = time.perf_counter()
        if self.t_last is None:  # the first report (after any compilation): rates from here
            self.t_last, self.last = t, now
        if not force and now - self.last < (0.5 if self.tty else self.every_s):
            return
        rate = (t - self.t_last) / self.dt / max(now - self.last, 1e-9)
        left = max(0.0, self.t_end - t) / self.dt / rate if rate > 0 else float("inf")
        self.last, self.t_last = now, t
        frac = min(1.0, t / self.t_end) if self.t_end > 0 else 1.0
        name, unit, of = self.measure
        bound = "at most " if self.may_end_early else ""
        text = (f"{self.label}: {name} = {of(t):.4g} / {of(self.t_end):.4g}"
                f"{' ' + unit if unit else ''}, {rate:.3g} steps/s, N_bond = {n_bond}, "
                f"{bound}~{left:.0f} s left")
        if self.tty:
            bar = "#" * int(30 * frac) + "." * (30 - int(30 * frac))
            self.stream.write(f"\r[{bar}] {100 * frac:5.1f}% {text}  ")
        else:
            self.stream.write(f"{time.strftime('%H:%M:%S')} {text}\n")
        self.stream.flush()

    def done(self, t, n_bond):
        self(t, n_bond, force=True)
        if self.tty:
            self.stream.write("\n")
        name, unit, of = self.measure
        self.stream.write(f"{self.label}: finished at {name} = {of(t):.4g}"
                          f"{' ' + unit if unit else ''} in "
                          f"{time.perf_counter() - self.start:.1f} s wall\n")
        self.stream.flush()
