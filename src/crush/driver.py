"""The run loop that every experiment shares, written once.

An experiment (a collision, a shear run) is a protocol: what it observes at each sample
(``sample``), what it keeps at each snapshot (``snapshot``), what it does to the system at
steps of its own (``Event``: the barostat's box update, the next piece of a rate ramp),
when it ends before its last step (``end_rule``) and what it continues from (``state``).
``drive`` runs the engine from one stop to the next (the next sample on the grid of
multiples of ``every``, the next snapshot, the next event, the last step) and checkpoints
at a sample once enough wall time has passed. The stops, and so the bits of a run, do not
depend on where it was checkpointed and resumed.
"""

import time
from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class Event:
    """An action of a protocol between samples: ``next_step(n)`` is the first step after
    ``n`` at which it acts (None: not again), ``act(sim)`` what it does to the simulation
    once the engine stands there."""

    next_step: Callable[[int], "int | None"]
    act: Callable[[object], None]


def drive(sim, total, every, snapshot_steps, sample, snapshot=None, events=(),
          end_rule=None, state=None, progress=None, checkpoint=None,
          checkpoint_every_s=600.0):
    """Run ``sim`` (an ``engine.Simulation``) from its step to step ``total``.

    The engine stops at every multiple of ``every`` and at ``total``, where it samples
    (``sample()``, returning the intact bonds for ``progress(t, n_bond)``); at each step of
    ``snapshot_steps`` (ascending; taken ones are removed), where ``snapshot(step)`` is
    called (before that step's sample, and also at the start); and at each event's
    ``next_step``, where the event acts (in the order given), before the sample. A snapshot
    between two samples does not shift the sampling grid. After a sample, ``end_rule()``
    (a reason, or None) may end the run; the snapshots due by then are taken. Otherwise,
    ``checkpoint(state())`` is called at a sample before ``total`` once
    ``checkpoint_every_s`` seconds of wall time have passed since the last one (0: at
    every sample). Returns the end rule's reason, None for a run to ``total``.
    """
    last_ck = time.perf_counter()
    reason = None
    while True:
        while snapshot_steps and snapshot_steps[0] <= sim.steps:
            snapshot(snapshot_steps.pop(0))
        if reason is not None or sim.steps >= total:
            return reason
        due = [event.next_step(sim.steps) for event in events]
        stop = min(total, (sim.steps // every + 1) * every, *snapshot_steps[:1],
                   *(k for k in due if k is not None))
        sim.run(stop - sim.steps)
        for event, k in zip(events, due):
            if k == sim.steps:
                event.act(sim)
        if sim.steps % every and sim.steps != total:
            continue  # stopped for a snapshot or an event only
        n_bond = sample()
        if progress is not None:
            progress(sim.t, n_bond)
        if end_rule is not None:
            reason = end_rule()
            if reason is not None:
                continue
        if (checkpoint is not None and sim.steps < total
                and time.perf_counter() - last_ck >= checkpoint_every_s):
            checkpoint(state())
            last_ck = time.perf_counter()
