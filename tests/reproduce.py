"""The two real workloads of the reproducibility tests (tests/test_reproducibility.py), run
in the test process or, as ``python tests/reproduce.py CASES OUT``, in a fresh one whose
thread count comes from ``NUMBA_NUM_THREADS``. ``python tests/reproduce.py --digest``
prints a SHA-256 of every variable of both runs: the same lines from two versions of the
code (``PYTHONPATH=<checkout>/src``) say that a change left every bit of them as it was.

* collision: two factory particles of N = 500 (seeds 21 and 22) head-on at V = 0.02
  d sqrt(k_n/m) to t = 2 D/V: 1466 of 1775 bonds survive, and one ulp of one disc's
  position changes which bonds break;
* shear: eight factory particles of N = 160 pressed to phi_M = 0.82, sheared at
  10^-2.5 to strain 2 (15 811 steps, snapshots at strains 0, 1, 2): 2214 bonds -> 667,
  and one ulp changes that count.
"""

import pickle
import re
import sys

import numpy as np

COLLISION = dict(V=0.02, b=0.0, D_over_V=2.0)
SHEAR = dict(rate=10**-2.5, strain_end=2.0, sample_strain=0.01,
             snapshot_strains=(0.0, 1.0, 2.0))


def collision_case():
    from crush.packing import bonded_particle

    return [bonded_particle(500, seed)[:2] for seed in (21, 22)]


def shear_case():
    from crush import shear
    from crush.packing import bonded_particle

    particles = [bonded_particle(160, 100 + k)[:2] for k in range(8)]
    return shear.setup(particles, 0.82, seed=1, settle_time=200.0)


def run_collision(case, nudge=False, **kw):
    """The collision dataset; ``nudge``: disc 0's x one ulp larger; ``kw`` to
    ``run_collision`` (checkpoints, restart)."""
    import dataclasses

    from crush.collision import run_collision as run

    (pa, ba), (pb, bb) = case
    if nudge:
        x = pa.x.copy()
        x[0] = np.nextafter(x[0], np.inf)
        pa = dataclasses.replace(pa, x=x)
    return run(pa, ba, pb, bb, COLLISION["V"], COLLISION["b"],
               t_max=COLLISION["D_over_V"] * pa.D / COLLISION["V"], **kw)


def run_shear(case, nudge=False, **kw):
    """The shear run's dataset; ``nudge``: disc 0's x one ulp larger."""
    from crush import shear

    discs, bonds, springs, side, _ = case
    discs = discs.copy()
    if nudge:
        discs.x[0] = np.nextafter(discs.x[0], np.inf)
    return shear.run_shear(discs, bonds, side, springs=springs, **{**SHEAR, **kw})


PACKED_ARITHMETIC = re.compile(r"\bv(add|sub|mul|div|sqrt|min|max|f?n?m(add|sub)\d*)pd\b")


def packed_arithmetic_of_pair_forces():
    """The packed (SIMD) floating-point arithmetic instructions in the compiled force
    kernel, by name and count; run where Numba compiles afresh (an empty
    ``NUMBA_CACHE_DIR``: a kernel loaded from the cache has no assembly to inspect)."""
    from collections import Counter

    from crush.engine import Discs, Simulation
    from crush.kernels import forces

    discs = Discs.make([0.0, 0.95, 3.0], [0.0, 0.0, 0.0], [1.0, 1.0, 1.4])
    Simulation(discs, bonds=([0], [1], [0.95])).run(2)
    (asm,) = forces.pair_forces.inspect_asm().values()
    return dict(Counter(m.group(0) for m in PACKED_ARITHMETIC.finditer(asm)))


def run_pressure_ramped(case):
    """The shear workload under pressure control (P_yy -> 10^-4 k_n) with a rate ramped up
    over strain 0.05, to strain 0.3: every event of the run loop (barostat, ramp,
    snapshot between samples)."""
    from crush import shear
    from crush.barostat import Barostat

    discs, bonds, springs, side, _ = case
    rate = 10**-2.5
    return shear.run_shear(discs.copy(), bonds, side, rate, 0.3, springs=springs,
                           sample_strain=0.01, snapshot_strains=(0.0, 0.15), ramp_strain=0.05,
                           barostat=Barostat.for_run(1e-4, 50.0, rate, 1e-2, 0.04))


def digest():
    """``case variable sha256`` lines of the workloads' datasets, every variable: the
    collision, the shear run, and the shear run under pressure with a ramp."""
    import hashlib

    shear = shear_case()
    for case, ds in (("collision", run_collision(collision_case())),
                     ("shear", run_shear(shear)),
                     ("shear_pressure_ramped", run_pressure_ramped(shear))):
        for name in sorted(ds.variables):
            a = np.ascontiguousarray(ds[name].values)
            data = repr(a.tolist()).encode() if a.dtype == object else a.tobytes()
            print(case, name, hashlib.sha256(data).hexdigest()[:16])


def main(cases_path, out_path):
    import numba

    with open(cases_path, "rb") as fh:
        cases = pickle.load(fh)
    out = {"threads": numba.get_num_threads(),
           "collision": run_collision(cases["collision"]),
           "shear": run_shear(cases["shear"])}
    with open(out_path, "wb") as fh:
        pickle.dump(out, fh)


if __name__ == "__main__":
    if sys.argv[1] == "--packed":
        print(packed_arithmetic_of_pair_forces())
    elif sys.argv[1] == "--digest":
        digest()
    else:
        main(*sys.argv[1:])
