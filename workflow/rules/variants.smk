# The sensitivity study (rules/sensitivity.smk): one configuration per variant.


def sens_grain(variant, n, seed):
    """A sensitivity particle file: N discs, seed, the variant's rest length."""
    rest = VARIANT[variant]["packing"]["rest_length"]
    return expand(rules.sens_grain.output.particle, rest=rest, N=n, seed=seed)[0]


def sens_collide_inputs(wildcards):
    """The particles of a sensitivity collision: seeds 2s (A) and 2s + 1 (B)."""
    s = int(wildcards.sample)
    return {
        k: sens_grain(wildcards.variant, SENSITIVITY["N"], 2 * s + i)
        for i, k in enumerate("ab")
    }


def sens_shear_setup_inputs(wildcards):
    return [
        sens_grain(wildcards.variant, wildcards.N, seed)
        for seed in grain_seeds(wildcards.sample)
    ]


def sens_shear_params(wildcards):
    """``shear_run_params`` of a sensitivity run: the variant's shear keys and control,
    to sensitivity.strain_end; under pressure control at the variant's shear.pressure
    (the study's runs have no volume-controlled partners to match)."""
    lg = RATE_OF[wildcards.rate]
    end = SENSITIVITY["strain_end"]
    cfg, control = VARIANT[wildcards.variant], VARIANT_CONTROL[wildcards.variant]
    pressure = {}
    if control == "pressure":
        pressure = {
            **keys_used_by(cfg, "shear", "pressure_run"),
            "pressure_target": "setup",
        }
    return {
        "gamma_dot": 10.0**lg,
        "rate_log10": lg,
        "sample": int(wildcards.sample),
        "N": int(wildcards.N),
        "control": control,
        **keys_used_by(cfg, "shear", "shear_run"),
        **pressure,
        "strain_end": end,
        "snapshot_strains": [0.0, end],
    }


def sensitivity_inputs(wildcards):
    """Every variant's runs, by the variant's place in sensitivity.variants:
    ``collision_<k>`` and ``shear_<k>`` for the experiments it reaches."""
    out = {}
    for k, (name, changes) in enumerate(SENSITIVITY["variants"].items()):
        reach = experiments(changes)
        if "collision" in reach:
            out[f"collision_{k}"] = expand(
                rules.sens_collide.output.run,
                variant=name,
                V=[label(v) for v in SENSITIVITY["V"]],
                b=label(SENSITIVITY["b"]),
                sample=range(SENSITIVITY["samples"]),
            )
        if "shear" in reach:
            out[f"shear_{k}"] = expand(
                rules.sens_shear_run.output.run,
                variant=name,
                N=SENSITIVITY["shear_N"],
                rate=[rate_label(x) for x in SENSITIVITY["rates_log10"]],
                sample=range(SENSITIVITY["shear_samples"]),
            )
    return out
