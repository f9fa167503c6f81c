# Resource estimates (what a cluster job asks for; a profile may override them). Wall
# time from the engine's speed on one thread (docs/performance.md: ~1.5e7 particle-steps/s),
# at most 2x from more threads, with a safety factor; it doubles on each retry.

ENGINE_RATE = 1.5e7  # particle-steps per second, one thread
RUNTIME_SAFETY = 3.0
STARTUP_MIN = 10  # imports, Numba compilation or cache load, I/O


def collide_runtime(wildcards, threads, attempt, n=None):
    """Wall-time request of a collision run of two particles of ``n`` discs (default
    packing.N) [minutes]."""
    n = PACKING["N"] if n is None else n
    V = V_OF[wildcards.V]
    D = particle_diameter(n, PACKING["phi"])
    t_max = COLLISION["t_max_D_over_V"] * D / V
    if is_fig1_run(wildcards) and n == PACKING["N"]:
        t_max = max(t_max, FIG1["t_snapshot_d_over_V"] / V)
    particle_steps = 2 * n * t_max / COLLISION["dt"]
    seconds = particle_steps / (ENGINE_RATE * min(max(threads, 1), 2))
    return attempt * (STARTUP_MIN + math.ceil(RUNTIME_SAFETY * seconds / 60))


def relax_runtime(wildcards, attempt):
    """Wall-time request of a packing relaxation [minutes]."""
    return attempt * (STARTUP_MIN + math.ceil(PACKING["N"] / 100))


def engine_mem_mb(factor=1):
    """Memory request of an engine job [MB]: interpreter and Numba, plus the discs."""
    return 1000 + math.ceil(factor * PACKING["N"] / 10)


SHEAR_ENGINE_RATE = (
    1.0e7  # particle-steps per second, one thread, bonded shear (docs/performance.md)
)


def shear_run_runtime(wildcards, threads, attempt, strain=None):
    """Wall-time request of a shear run [minutes] to ``strain`` (default shear.strain_end;
    a run that hits it resumes from its checkpoint on the retry)."""
    strain = SHEAR["strain_end"] if strain is None else strain
    steps = strain / (10.0 ** RATE_OF[wildcards.rate] * SHEAR["dt"])
    seconds = (
        SHEAR["M"]
        * int(wildcards.N)
        * steps
        / (SHEAR_ENGINE_RATE * min(max(threads, 1), 2))
    )
    return attempt * (STARTUP_MIN + math.ceil(RUNTIME_SAFETY * seconds / 60))


def shear_head_runtime(wildcards, threads, attempt):
    """Wall-time request of a volume-controlled run's head [minutes]."""
    return shear_run_runtime(wildcards, threads, attempt, HEAD_STRAIN)


def regime_runtime(wildcards, threads, attempt):
    """Wall-time request of a regime run [minutes], to its grid's strain_end."""
    end = REGIME_RUNS[
        (int(wildcards.N), wildcards.P, wildcards.rate, int(wildcards.sample))
    ]
    return shear_run_runtime(wildcards, threads, attempt, end)


def sens_collide_runtime(wildcards, threads, attempt):
    """Wall-time request of a sensitivity collision [minutes] (its variant's time step)."""
    dt = VARIANT[wildcards.variant]["collision"]["dt"]
    return collide_runtime(wildcards, threads, attempt, SENSITIVITY["N"]) * math.ceil(
        COLLISION["dt"] / dt
    )


def sens_shear_runtime(wildcards, threads, attempt):
    """Wall-time request of a sensitivity shear run [minutes]."""
    cfg = VARIANT[wildcards.variant]["shear"]
    steps = SENSITIVITY["strain_end"] / (10.0 ** RATE_OF[wildcards.rate] * cfg["dt"])
    seconds = (
        cfg["M"]
        * int(wildcards.N)
        * steps
        / (SHEAR_ENGINE_RATE * min(max(threads, 1), 2))
    )
    return attempt * (STARTUP_MIN + math.ceil(RUNTIME_SAFETY * seconds / 60))


def shear_mem_mb(wildcards):
    """Memory request of a shear setup or run [MB]."""
    return 1000 + math.ceil(SHEAR["M"] * int(wildcards.N) / 5)
