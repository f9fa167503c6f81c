"""The same bits on any number of threads and after any resume, on the real workloads
(``reproduce``): factory particles colliding hard enough to break bonds, and a shear run of
factory particles with bonds breaking, each long enough that one ulp of one disc's position
grows into a different set of broken bonds (checked here too, or the comparisons could not
fail). Threads: 1 and 2 in this process (``numba.set_num_threads``) and 1 and 3 in fresh
processes (``NUMBA_NUM_THREADS``, more threads than this machine may have cores). Resume:
a shear run stopped after several checkpoints and neighbour-list rebuilds, resumed from
the checkpoint file, against the run that never stopped."""

import os
import pickle
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np
import pytest
import reproduce
import xarray as xr

from crush import engine, io
from crush.barostat import Barostat

HERE = Path(__file__).parent


@pytest.fixture(scope="module")
def cases():
    return {"collision": reproduce.collision_case(), "shear": reproduce.shear_case()}


def _on_threads(threads, run, *args, **kw):
    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        return run(*args, **kw)
    finally:
        numba.set_num_threads(before)


@pytest.fixture(scope="module")
def in_process(cases):
    """Both workloads on 1 and, where numba has them, 2 threads of this process."""
    counts = [1, 2] if numba.config.NUMBA_NUM_THREADS >= 2 else [1]
    return {n: {"collision": _on_threads(n, reproduce.run_collision, cases["collision"]),
                "shear": _on_threads(n, reproduce.run_shear, cases["shear"])} for n in counts}


@pytest.fixture(scope="module")
def fresh_processes(cases, tmp_path_factory):
    """Both workloads in a new process for each of NUMBA_NUM_THREADS = 1 and 3."""
    work = tmp_path_factory.mktemp("threads")
    with open(work / "cases.pkl", "wb") as fh:
        pickle.dump(cases, fh)
    out = {}
    for n in (1, 3):
        path = work / f"out{n}.pkl"
        env = {**os.environ, "NUMBA_NUM_THREADS": str(n)}
        done = subprocess.run([sys.executable, str(HERE / "reproduce.py"), work / "cases.pkl",
                               path], env=env, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr
        with open(path, "rb") as fh:
            out[n] = pickle.load(fh)
        assert out[n]["threads"] == n
    return out


@pytest.mark.parametrize("workload", ["collision", "shear"])
def test_one_ulp_changes_the_broken_bonds(cases, in_process, workload):
    """The control: the runs are long and violent enough that a difference of one ulp in
    one position (what an FMA contracted in one thread's chunk and not in another's would
    leave) ends in a different count of intact bonds. So the identities below can fail."""
    base = in_process[1][workload]
    run = reproduce.run_collision if workload == "collision" else reproduce.run_shear
    nudged = run(cases[workload], nudge=True)
    assert int(base.n_bond[0]) > int(base.n_bond[-1])
    assert not np.array_equal(base.n_bond.values, nudged.n_bond.values)


@pytest.mark.parametrize("workload", ["collision", "shear"])
def test_same_bits_on_any_thread_count(in_process, fresh_processes, workload):
    """1 and 2 threads in one process, 1 and 3 in fresh processes: every variable of the
    dataset (time series, break log with times and criteria, fragments, energy ledger)
    bit for bit."""
    runs = {f"{n} threads here": r[workload] for n, r in in_process.items()}
    runs.update({f"NUMBA_NUM_THREADS={n}": r[workload] for n, r in fresh_processes.items()})
    assert len(runs) >= 3
    (ref_name, ref), *others = runs.items()
    assert int(ref.n_bond[0]) - int(ref.n_bond[-1]) > 100  # a real crushing
    for name, other in others:
        try:
            xr.testing.assert_equal(ref, other)
        except AssertionError as err:
            raise AssertionError(f"{ref_name} vs {name}: {err}") from None


def test_force_kernel_is_not_vectorised(tmp_path):
    """What makes the sums independent of threads and of the list's layout on any CPU:
    the compiler does not vectorise the pair loops, so a contracted multiply-add is the
    same for every pair (a vector body and a scalar remainder could contract differently,
    and their split would follow the chunk). Compiled afresh for this machine's CPU."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    done = subprocess.run([sys.executable, str(HERE / "reproduce.py"), "--packed"], env=env,
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "{}", f"packed arithmetic in pair_forces: {done.stdout}"


@pytest.mark.parametrize("control", ["volume", "pressure"])
def test_resume_after_checkpoints_and_list_rebuilds_is_bitwise(cases, tmp_path, monkeypatch,
                                                               control):
    """A shear run to strain 2 checkpointed after every sample and stopped at strain
    0.5 (50 checkpoints and several list rebuilds later), resumed from the file: the whole
    dataset, break log (times included), snapshots and final bond count, equals the run
    that never stopped, although the resumed run builds its list at the checkpoint and so
    rebuilds it at other steps; bonds break after the resume. With pressure control the
    box height changes every 20 steps."""
    builds = []
    original = engine.PairList.build

    def counting_build(self, *args):
        builds.append(1)
        return original(self, *args)

    monkeypatch.setattr(engine.PairList, "build", counting_build)
    baro = (None if control == "volume"
            else Barostat(5e-5, 50.0, reproduce.SHEAR["rate"], 1e-2, 20))
    whole = reproduce.run_shear(cases["shear"], barostat=baro)
    path = tmp_path / "run.ckpt"
    key = {"run": control}
    saved = []

    def checkpoint(state):
        io.write_checkpoint(path, state, key)
        saved.append((state["sim"]["t"], len(builds)))
        if state["sim"]["t"] * reproduce.SHEAR["rate"] >= 0.5:
            raise KeyboardInterrupt

    builds.clear()
    with pytest.raises(KeyboardInterrupt):
        reproduce.run_shear(cases["shear"], barostat=baro, checkpoint=checkpoint,
                            checkpoint_every_s=0.0)
    assert len(saved) >= 50 and saved[-1][1] > 2  # the list was rebuilt before the stop
    state, why = io.read_checkpoint(path, key)
    assert state is not None, why
    t_resume = float(state["sim"]["t"])
    builds.clear()
    resumed = reproduce.run_shear(cases["shear"], barostat=baro, restart=state)
    assert len(builds) > 2
    xr.testing.assert_identical(resumed, whole)
    late = whole.break_time.values > t_resume
    assert late.sum() > 50  # bonds broke after the resume
    assert int(whole.n_bond[-1]) == int(whole.n_bond[0]) - whole.break_time.size
    assert whole.sizes["snapshot"] == 3  # two of them after the resume


def test_collision_resumed_from_a_checkpoint_is_bitwise(cases, in_process, tmp_path):
    """The collision of the thread test checkpointed at every sample and stopped when
    half of its bonds that break have broken, resumed from the checkpoint file: the whole
    dataset (series, break log with times, snapshots, end) equals the run that never
    stopped."""
    whole = in_process[1]["collision"]
    path = tmp_path / "collision.ckpt"
    key = {"run": "collision"}
    half = np.median(whole.break_time.values)

    def checkpoint(state):
        if state["sim"]["t"] >= half:
            io.write_checkpoint(path, state, key)
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        reproduce.run_collision(cases["collision"], checkpoint=checkpoint,
                                checkpoint_every_s=0.0)
    state, why = io.read_checkpoint(path, key)
    assert state is not None, why
    t_resume = float(state["sim"]["t"])
    resumed = reproduce.run_collision(cases["collision"], restart=state)
    xr.testing.assert_identical(resumed, whole)
    assert np.count_nonzero(whole.break_time.values > t_resume) > 100  # after the resume
    assert np.count_nonzero(whole.break_time.values <= t_resume) > 100
