"""When a collision ends, and what counts as contact between the bodies: the end rule of
``crush.observables.end_state`` on hand-made time series (a gap that closes again, bodies
that approach across a gap, a settled contact, a break in the window), the contact census
of the bodies' largest fragments with debris and never-bonded discs about, and e, e~ at the
end (docs/model.md, Two-body collisions)."""

import numpy as np
import pytest

from crush.engine import Discs, Simulation
from crush.kernels.fragments import label_fragments
from crush.observables import (
    NOT_ENDED,
    SEPARATED,
    SETTLED,
    T_MAX,
    collision_end,
    elastic_state,
    end_state,
    largest_fragment_groups,
    restitution,
)
from crush.params import ContactLaw

WINDOW, TOL = 10.0, 0.02  # [sqrt(m/k_n)], [d sqrt(k_n/m)] (V = 1 below)


def _series(touching, v_n, n_bond=None):
    touching = np.asarray(touching)
    time = np.arange(touching.size, dtype=float)
    n_bond = np.full(touching.size, 100) if n_bond is None else np.asarray(n_bond)
    return time, touching, np.asarray(v_n, float), n_bond


def test_a_gap_that_closes_again_does_not_end_the_collision():
    """Contact, a gap of 5 samples (shorter than the window) in which the bodies drift
    apart, contact again, then a real separation: the end is a window after the last
    contact, not the sample after the first gap, as the last-contact rule read it."""
    touching = [1] * 10 + [0] * 5 + [1] * 10 + [0] * 30
    v_n = [-0.5] * 10 + [0.05] * 5 + [-0.1] * 10 + [0.4] * 30
    k, reason = collision_end(*_series(touching, v_n), WINDOW, TOL)
    assert reason == SEPARATED
    assert k == 25 + int(WINDOW)  # last contact at sample 24, open from 25 for the window
    # the first gap alone (the run cut inside it) ends nothing
    k, reason = collision_end(*_series(touching[:15], v_n[:15]), WINDOW, TOL)
    assert reason == T_MAX and k == 14


def test_bodies_that_approach_across_a_gap_have_not_separated():
    """A gap open for longer than the window while the centres still approach (v_n < 0):
    the bodies meet again, so it is no end, whereas a gap across which they move apart is
    one. Head-on runs that separated therefore cannot give e < 0."""
    touching = [1] * 10 + [0] * 40
    approaching = [-0.3] * 10 + [-0.2] * 40
    assert collision_end(*_series(touching, approaching), WINDOW, TOL)[1] == T_MAX
    apart = [-0.3] * 10 + [0.2] * 40
    assert collision_end(*_series(touching, apart), WINDOW, TOL)[1] == SEPARATED


def test_settled_contact_and_what_keeps_it_open():
    """Touching with v_n steady to the tolerance over the window: settled; v_n swinging by
    more than the tolerance, or a bond breaking in the window: not ended."""
    touching = [1] * 40
    steady = [-0.5] * 10 + [-0.01] * 30
    k, reason = collision_end(*_series(touching, steady), WINDOW, TOL)
    assert reason == SETTLED and k == 10 + int(WINDOW)
    swinging = [-0.5] * 10 + [0.05 * (-1) ** i for i in range(30)]
    assert collision_end(*_series(touching, swinging), WINDOW, TOL)[1] == T_MAX
    breaking = np.arange(40)[::-1] + 100  # a bond breaks every sample
    assert collision_end(*_series(touching, steady, breaking), WINDOW, TOL)[1] == T_MAX
    # no contact of the largest fragments: apart if they move apart, however slowly;
    # resting on each other through debris if at rest along n; not ended if approaching
    assert end_state(*_series([0] * 20, [-0.001] * 10 + [0.001] * 10), WINDOW, TOL) == \
        SEPARATED
    assert end_state(*_series([0] * 20, [-0.001] * 20), WINDOW, TOL) == SETTLED
    assert end_state(*_series([0] * 20, [-0.1] * 20), WINDOW, TOL) == ""


def test_restitution_at_the_end_of_the_collision():
    """e and e~ from the last sample (the end): head-on approach at V = 1 that leaves at 0.5
    along a normal rotated by 90 degrees -> e = 0, e~ = 0.5; a run that reached t_max has
    none, with the reason."""
    time = np.arange(4.0)
    touching = np.array([0, 1, 1, 0])
    com_x = np.array([[[-1, 0], [1, 0]], [[-1, 0], [1, 0]], [[0, 1], [0, -1]],
                      [[0, 1], [0, -1]]], float)
    com_v = np.array([[[0.5, 0], [-0.5, 0]], [[0.5, 0], [-0.5, 0]], [[0, 0.25], [0, -0.25]],
                      [[0, 0.25], [0, -0.25]]], float)
    e, e_t, v_n, t0, t1, note = restitution(time, touching, com_x, com_v, SEPARATED)
    assert v_n == pytest.approx(1.0)
    assert e == pytest.approx(0.0, abs=1e-15)
    assert e_t == pytest.approx(0.5)
    assert (t0, t1, note) == (1.0, 3.0, "")
    e, e_t, v_n, t0, t1, note = restitution(time, touching, com_x, com_v, T_MAX)
    assert np.isnan(e) and np.isnan(e_t) and np.isnan(t1) and note == NOT_ENDED
    assert v_n == pytest.approx(1.0) and t0 == 1.0


def test_debris_and_never_bonded_discs_are_not_the_bodies():
    """Body A: a bonded pair (its largest fragment), a debris disc and a never-bonded disc;
    body B: a bonded triple. The debris disc and the never-bonded disc touch B; A's
    fragment does not. The contact census of the bodies counts two contacts, that of the
    largest fragments none; once A's fragment touches B it counts one."""
    x = [0.0, 1.0, 2.85, 2.9, 3.8, 4.8, 5.8]
    y = [0.0, 0.0, 0.0, 1.8, 0.0, 0.0, 0.0]
    # A: 0-1 bonded, 2 debris (bonded to nothing now), 3 never bonded; B: 4-5-6 bonded
    body = [0, 0, 0, 0, 1, 1, 1]
    discs = Discs.make(x, y, np.ones(7), body=np.array(body, np.int32))
    bi, bj, rest = np.array([0, 4, 5]), np.array([1, 5, 6]), np.array([1.0, 1.0, 1.0])
    sim = Simulation(discs, ContactLaw(), 0.01, bonds=(bi, bj, rest))
    labels, _ = label_fragments(n=7, bi=bi, bj=bj)
    group = largest_fragment_groups(labels, discs.m, discs.body)
    np.testing.assert_array_equal(group, [0, 0, -1, -1, 1, 1, 1])
    st = elastic_state(sim, group)
    assert st["contacts_between_bodies"] == 1  # disc 2 on disc 4 (disc 3 is out of reach)
    assert st["contacts_between_groups"] == 0
    discs.x[3], discs.y[3] = 3.8, 0.95  # the never-bonded disc on B: still no body contact
    sim2 = Simulation(discs, ContactLaw(), 0.01, bonds=(bi, bj, rest))
    st2 = elastic_state(sim2, group)
    assert st2["contacts_between_bodies"] == 2 and st2["contacts_between_groups"] == 0
    discs.x[2] = 10.0  # the debris flies off and A's fragment reaches B
    discs.x[0], discs.x[1] = 1.85, 2.85
    sim3 = Simulation(discs, ContactLaw(), 0.01, bonds=(bi, bj, rest))
    assert elastic_state(sim3, group)["contacts_between_groups"] == 1
