# Animations: the Fig. 1 collision from t = 0 to the Fig. 1 time and the Fig. 5 shear run
# over its whole strain, each from a run of its own that records movies.frames snapshots
# (the figures' runs keep their two snapshots), written as animated GIF. The shear movie's
# run is made at once: a head's snapshots are those of the figures' run.


use rule collide as movie_collision_run with:
    output:
        run="results/movies/collision_V{V}_b{b}_s{sample}.nc",
        end="results/movies/ends/collision_V{V}_b{b}_s{sample}.ckpt",
    log:
        "results/logs/movies/collide/V{V}_b{b}_s{sample}.log",
    benchmark:
        "results/benchmarks/movies/collide/V{V}_b{b}_s{sample}.tsv"
    params:
        physics=PHYSICS,
        packing=PACKING,
        collision=COLLISION_RUN_KEYS,
        run=movie_collision_params,


use rule shear_run as movie_shear_run with:
    input:
        setup=rules.shear_setup.output.setup,
        volume_runs=matched_volume_runs,
    output:
        run="results/movies/shear_N{N}_{control}_rate{rate}_s{sample}.nc",
        end="results/movies/shear_N{N}_{control}_rate{rate}_s{sample}.end.ckpt",
    log:
        "results/logs/movies/shear/N{N}_{control}_rate{rate}_s{sample}.log",
    benchmark:
        "results/benchmarks/movies/shear/N{N}_{control}_rate{rate}_s{sample}.tsv"
    params:
        physics=PHYSICS,
        run=movie_shear_params,


rule movie_collision:
    input:
        run=fig1_run(rules.movie_collision_run.output.run),
    output:
        gif="results/movies/collision.gif",
        page=report(
            "results/movies/collision.html",
            labels={"movie": "movie of a collision"},
            caption="../report/movie_collision.rst",
            category="Movies",
        ),
    log:
        "results/logs/movie_collision.log",
    conda:
        "../envs/crush.yaml"
    params:
        movies=MOVIES,
    script:
        "../scripts/movie.py"


rule movie_shear:
    input:
        run=fig5_run(rules.movie_shear_run.output.run),
    output:
        gif="results/movies/shear.gif",
        page=report(
            "results/movies/shear.html",
            labels={"movie": "movie of the shear"},
            caption="../report/movie_shear.rst",
            category="Movies",
        ),
    log:
        "results/logs/movie_shear.log",
    conda:
        "../envs/crush.yaml"
    params:
        movies=MOVIES,
    script:
        "../scripts/movie.py"
