# Input functions and params of the threshold against N, the time-step study, the movies
# and the shear (rules/threshold_n.smk, convergence.smk, movies.smk, shear.smk).


def evenly_spaced(end, n):
    """``n`` values from 0 to ``end``, the last exactly ``end``."""
    return [end * k / (n - 1) for k in range(n - 1)] + [end]


def movie_collision_params(wildcards):
    """``run_params`` with movies.frames snapshots from t = 0 to the Fig. 1 time."""
    times = evenly_spaced(FIG1["t_snapshot_d_over_V"], MOVIES["frames"])
    return {**run_params(wildcards), "snapshots_d_over_V": times}


def collide_n_inputs(wildcards):
    """The particles of a threshold_n sample: seeds 2s (A) and 2s + 1 (B) of size N."""
    s = int(wildcards.sample)
    return {
        k: expand(rules.grain_n.output.particle, N=wildcards.N, seed=2 * s + i)[0]
        for i, k in enumerate("ab")
    }


def run_params_no_snapshots(wildcards):
    """``run_params`` without snapshots (the threshold_n and ablation runs)."""
    return {**run_params(wildcards), "snapshots_d_over_V": []}


def collide_n_runtime(wildcards, threads, attempt):
    """Wall-time request of a threshold_n collision [minutes]."""
    return collide_runtime(wildcards, threads, attempt, int(wildcards.N))


def threshold_n_runs():
    """The threshold_n collision files: every N of threshold_n.N, speed, sample."""
    return expand(
        rules.collide_n.output.run,
        N=THRESHOLD_N["N"],
        V=[label(v) for v in COLLISION["V"]],
        b=label(THRESHOLD_N["b"]),
        sample=range(THRESHOLD_N["samples"]),
    )


def convergence_runs():
    """The time-step study's collision files: every dt, speed and sample."""
    return expand(
        rules.collide_dt.output.run,
        N=CONVERGENCE["N"],
        dt=list(DT_OF),
        V=[label(v) for v in CONVERGENCE["V"]],
        b=label(CONVERGENCE["b"]),
        sample=range(CONVERGENCE["samples"]),
    )


def convergence_collision(wildcards):
    """The collision section with the run's own time step and the study's longest run."""
    return {
        **COLLISION_RUN_KEYS,
        "dt": DT_OF[wildcards.dt],
        "t_max_D_over_V": CONVERGENCE["t_max_D_over_V"],
    }


def convergence_runtime(wildcards, threads, attempt):
    """Wall-time request of a time-step study's collision [minutes]: a grid run's, scaled
    by its smaller time step and its longer t_max."""
    scale = (COLLISION["dt"] / DT_OF[wildcards.dt]) * (
        CONVERGENCE["t_max_D_over_V"] / COLLISION["t_max_D_over_V"]
    )
    return collide_runtime(wildcards, threads, attempt, int(wildcards.N)) * math.ceil(
        scale
    )


def grain_seeds(sample):
    """Particle seeds of shear sample s: seed_base + s M ... seed_base + s M + M - 1."""
    first = SHEAR["seed_base"] + int(sample) * SHEAR["M"]
    return list(range(first, first + SHEAR["M"]))


def shear_setup_inputs(wildcards):
    return expand(
        rules.grain.output.particle, N=wildcards.N, seed=grain_seeds(wildcards.sample)
    )


def shear_run_params(wildcards):
    """What identifies one shear run: gamma_dot* [sqrt(k_n/m)] and its log10, the sample,
    what the box holds (volume or pressure) and the run keys of the shear section (with
    those of the pressure control for a pressure-controlled run)."""
    lg = RATE_OF[wildcards.rate]
    pressure = PRESSURE_RUN_KEYS if wildcards.control == "pressure" else {}
    return {
        "gamma_dot": 10.0**lg,
        "rate_log10": lg,
        "sample": int(wildcards.sample),
        "N": int(wildcards.N),
        "control": wildcards.control,
        **SHEAR_RUN_KEYS,
        **pressure,
    }


def shear_head_params(wildcards):
    """``shear_run_params`` of the volume-controlled run whose head this is, to
    HEAD_STRAIN, with the snapshots it reaches (``crush.plan.head_strain``)."""
    run = shear_run_params(
        SimpleNamespace(
            N=wildcards.N,
            rate=wildcards.rate,
            sample=wildcards.sample,
            control="volume",
        )
    )
    return {
        **run,
        "strain_end": HEAD_STRAIN,
        "snapshot_strains": head_snapshots(run["snapshot_strains"], HEAD_STRAIN),
    }


def shear_run_head(wildcards):
    """The head a volume-controlled run extends, where there are heads (HEAD_STRAIN): its
    end state (``head``) and its run (``head_run``, for the provenance); none for a
    pressure-controlled run."""
    if wildcards.control != "volume" or HEAD_STRAIN is None:
        return {}
    files = rules.shear_head.output
    return {
        name: expand(
            pattern, N=wildcards.N, rate=wildcards.rate, sample=wildcards.sample
        )
        for name, pattern in (("head", files.end), ("head_run", files.run))
    }


def matched_volume_runs(wildcards):
    """The volume-controlled runs whose P_yy a pressure-controlled run holds
    (shear.pressure_target volume_runs): every sample at the same N and rate, as their
    heads where there are heads (HEAD_STRAIN); none for a volume-controlled run or a
    target of shear.pressure."""
    if wildcards.control != "pressure" or SHEAR["pressure_target"] != "volume_runs":
        return []
    if HEAD_STRAIN is None:
        return shear_runs([wildcards.N], [RATE_OF[wildcards.rate]], ["volume"])
    return expand(
        rules.shear_head.output.run,
        N=wildcards.N,
        rate=wildcards.rate,
        sample=range(shear_samples(SHEAR, int(wildcards.N), "volume")),
    )


def movie_shear_params(wildcards):
    """``shear_run_params`` with movies.frames snapshots from strain 0 to the end."""
    frames = evenly_spaced(SHEAR["strain_end"], MOVIES["frames"])
    return {**shear_run_params(wildcards), "snapshot_strains": frames}


def shear_runs(sizes, rates, controls=None):
    """Shear run files for every (N, control, rate, sample) with N in ``sizes``, rates as
    log10, controls those of the shear section unless given, the samples of each N and
    control (``crush.plan.shear_samples``)."""
    return [
        path
        for n in sizes
        for control in (SHEAR["controls"] if controls is None else controls)
        for path in expand(
            rules.shear_run.output.run,
            N=n,
            control=control,
            rate=[rate_label(x) for x in rates],
            sample=range(shear_samples(SHEAR, n, control)),
        )
    ]


def fig5_run(pattern=None):
    """The Fig. 5 run's file (of rule shear_run, or of the output ``pattern``)."""
    return expand(
        pattern or rules.shear_run.output.run,
        N=FIG5["N"],
        control=FIG5["control"],
        rate=rate_label(FIG5["rate_log10"]),
        sample=FIG5["sample"],
    )[0]


def regime_run_params(wildcards):
    """``shear_run_params`` of a regime run: pressure control at the grid's P [k_n] (not
    the setup's shear.pressure), to the grid's strain_end, with the shear section's
    snapshots it reaches and one at its end."""
    end = REGIME_RUNS[
        (int(wildcards.N), wildcards.P, wildcards.rate, int(wildcards.sample))
    ]
    run = shear_run_params(SimpleNamespace(**dict(wildcards), control="pressure"))
    return {
        **run,
        "pressure_target": "regime",
        "pressure": P_OF[wildcards.P],
        "strain_end": end,
        "snapshot_strains": sorted(
            {g for g in SHEAR["snapshot_strains"] if g < end} | {end}
        ),
    }


def regime_run_files(pattern=None):
    """The regime study's run files (of rule regime_run, or of the output ``pattern``),
    grid by grid."""
    return [
        expand(pattern or rules.regime_run.output.run, N=n, P=p, rate=rate, sample=s)[0]
        for n, p, rate, s in REGIME_RUNS
    ]
