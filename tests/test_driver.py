"""The run loop every experiment shares (crush.driver.drive), on a stand-in engine that
records where it was stopped: samples on the grid of multiples of ``every`` and at the
last step, snapshots and events between samples without shifting that grid, an end rule
that stops the run and still takes the snapshots due, checkpoints at samples only, and a
run resumed from a checkpoint that stops where the whole run stops."""

import pytest

from crush.driver import Event, drive


class Engine:
    """Steps only: ``run(n)`` advances ``steps``, ``t`` = steps (dt = 1)."""

    def __init__(self, steps=0):
        self.steps = steps
        self.stops = []

    @property
    def t(self):
        return float(self.steps)

    def run(self, n):
        assert n > 0, "the loop asked for no step"
        self.steps += n
        self.stops.append(self.steps)


def record(sim, total, every, snapshots=(), events=(), end_at=None, checkpoint_every_s=1e9,
           steps=0):
    """Run the loop and return what it did: (stops, samples, snapshots, event steps,
    checkpoints, reason)."""
    sim = Engine(steps) if sim is None else sim
    samples, shots, acted, saved = [], [], [], []
    events = [Event(lambda n, k=k: (n // k + 1) * k, lambda s: acted.append(s.steps))
              for k in events]
    reason = drive(sim, total, every, sorted(snapshots),
                   lambda: samples.append(sim.steps) or 0, lambda step: shots.append(step),
                   events, end_rule=(lambda: "ended" if end_at is not None
                                     and sim.steps >= end_at else None),
                   state=lambda: sim.steps, checkpoint=saved.append,
                   checkpoint_every_s=checkpoint_every_s)
    return sim.stops, samples, shots, acted, saved, reason


def test_samples_on_the_grid_and_at_the_last_step():
    stops, samples, shots, _, _, reason = record(None, 23, 5)
    assert samples == [5, 10, 15, 20, 23] and stops == samples and reason is None
    assert shots == []


def test_a_snapshot_between_samples_does_not_shift_the_grid():
    """A snapshot at step 7 stops the engine there, before the sample at 10; the snapshots
    at 0 and at the last step are taken too, after that step's sample."""
    stops, samples, shots, _, _, _ = record(None, 20, 5, snapshots=(0, 7, 20))
    assert samples == [5, 10, 15, 20]
    assert stops == [5, 7, 10, 15, 20] and shots == [0, 7, 20]


def test_events_act_at_their_steps_before_the_sample():
    """A barostat-like event every 3 steps and one every 4 (a ramp) stop the engine at their
    own steps; the sampling grid is unchanged."""
    stops, samples, _, acted, _, _ = record(None, 12, 6, events=(3, 4))
    assert samples == [6, 12]
    assert stops == [3, 4, 6, 8, 9, 12]
    assert acted == [3, 4, 6, 8, 9, 12, 12]  # at 12 both act, in the order given


def test_the_end_rule_stops_at_a_sample_and_takes_the_snapshots_due():
    stops, samples, shots, _, saved, reason = record(None, 100, 5, snapshots=(12, 80),
                                                     end_at=12, checkpoint_every_s=0.0)
    assert reason == "ended" and samples == [5, 10, 15] and stops[-1] == 15
    assert shots == [12]  # the one due by then; the one at 80 is not reached
    assert saved == [5, 10]  # at samples before the end, none at the sample that ends it


def test_checkpoints_at_samples_before_the_last_step_only():
    _, samples, _, _, saved, _ = record(None, 20, 5, snapshots=(7,), events=(3,),
                                        checkpoint_every_s=0.0)
    assert saved == [5, 10, 15] and set(saved) <= set(samples)


@pytest.mark.parametrize("cut", [5, 10, 15])
def test_a_resumed_run_stops_where_the_whole_run_stops(cut):
    """Resumed from a checkpoint at step ``cut`` (a sample), with the snapshots still to
    take, the loop stops, samples, acts and takes snapshots where the whole run does after
    ``cut``: the bits of a run do not depend on where it was resumed."""
    whole, samples, shots, acted, saved, _ = record(None, 20, 5, snapshots=(7, 20),
                                                    events=(3,), checkpoint_every_s=0.0)
    assert cut in saved
    rest, samples_r, shots_r, acted_r, _, _ = record(
        None, 20, 5, snapshots=[k for k in (7, 20) if k > cut], events=(3,), steps=cut)
    assert rest == [k for k in whole if k > cut]
    assert samples_r == [k for k in samples if k > cut]
    assert acted_r == [k for k in acted if k > cut]
    assert shots_r == [k for k in shots if k > cut]
