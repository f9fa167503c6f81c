"""Progress reporting for long runs: a line at a steady wall-clock cadence (for logs),
or a one-line bar redrawn in place when the stream is a terminal."""

import sys
import time


class Progress:
    """Report ``(t, N_bond)`` of a run that goes to ``t_end`` [sqrt(m/k_n)].

    ``every_s``: seconds of wall time between log lines. Each report gives the simulated
    time, steps per second, N_bond and the estimated time left (at the current rate, to
    ``t_end``; the run may stop earlier when its end condition is met).
    """

    def __init__(self, t_end, dt, label="run", stream=None, every_s=10.0):
        self.t_end, self.dt, self.label = float(t_end), float(dt), label
        self.stream = sys.stderr if stream is None else stream
        self.every_s = every_s
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.start = self.last = time.perf_counter()
        self.t_last = 0.0

    def __call__(self, t, n_bond, force=False):
        now = time.perf_counter()
        if not force and now - self.last < (0.5 if self.tty else self.every_s):
            return
        rate = (t - self.t_last) / self.dt / max(now - self.last, 1e-9)
        left = (self.t_end - t) / self.dt / rate if rate > 0 else float("inf")
        self.last, self.t_last = now, t
        frac = min(1.0, t / self.t_end) if self.t_end > 0 else 1.0
        text = (f"{self.label}: t = {t:.4g} / {self.t_end:.4g} sqrt(m/k_n), "
                f"{rate:.3g} steps/s, N_bond = {n_bond}, ~{left:.0f} s left")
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
        self.stream.write(f"{self.label}: finished at t = {t:.4g} in "
                          f"{time.perf_counter() - self.start:.1f} s wall\n")
        self.stream.flush()
