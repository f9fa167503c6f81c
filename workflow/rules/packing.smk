# The crushable-particle factory, one chain per packing seed: random placement, staged
# inflation relaxed by FIRE inside the confining wall, bond detection. On a cluster a seed's
# three jobs are submitted as one (group packing; a local run ignores groups).


rule place:
    output:
        packing="results/place/seed{seed}.nc",
    log:
        "results/logs/place/seed{seed}.log",
    benchmark:
        "results/benchmarks/place/seed{seed}.tsv"
    group:
        "packing"
    conda:
        "../envs/crush.yaml"
    threads: 1
    resources:
        mem_mb=engine_mem_mb(),
        runtime=10,
    params:
        config=packing_params("N", "phi"),
    script:
        "../scripts/place.py"


rule relax:
    input:
        packing=rules.place.output.packing,
    output:
        packing="results/relax/seed{seed}.nc",
    log:
        "results/logs/relax/seed{seed}.log",
    benchmark:
        "results/benchmarks/relax/seed{seed}.tsv"
    group:
        "packing"
    conda:
        "../envs/crush.yaml"
    threads: 1
    resources:
        mem_mb=engine_mem_mb(),
        runtime=relax_runtime,
    params:
        config=packing_params("N", "phi"),
    script:
        "../scripts/relax.py"


rule bond:
    input:
        packing=rules.relax.output.packing,
    output:
        particle="results/bond/seed{seed}.nc",
    log:
        "results/logs/bond/seed{seed}.log",
    benchmark:
        "results/benchmarks/bond/seed{seed}.tsv"
    group:
        "packing"
    conda:
        "../envs/crush.yaml"
    threads: 1
    resources:
        mem_mb=engine_mem_mb(),
        runtime=10,
    params:
        config=packing_params("N", "phi", "u", "rest_length"),
    script:
        "../scripts/bond.py"
