# Two-body collisions (paper section 3.1): one run per (V, b, sample), sample s colliding
# the bonded particles of seeds 2s (A) and 2s + 1 (B).


rule collide:
    input:
        unpack(collide_inputs),
    output:
        run="results/collision/V{V}_b{b}_s{sample}.nc",
        end="results/collision/ends/V{V}_b{b}_s{sample}.ckpt",
    log:
        "results/logs/collide/V{V}_b{b}_s{sample}.log",
    benchmark:
        "results/benchmarks/collide/V{V}_b{b}_s{sample}.tsv"
    conda:
        "../envs/crush.yaml"
    threads: 1
    resources:
        mem_mb=engine_mem_mb(2),
        runtime=collide_runtime,
    params:
        physics=PHYSICS,
        packing=PACKING,
        collision=COLLISION_RUN_KEYS,
        run=run_params,
    script:
        "../scripts/collide.py"
