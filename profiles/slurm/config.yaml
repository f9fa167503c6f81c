# Workflow profile for a SLURM cluster, through snakemake-executor-plugin-slurm (README,
# "On a SLURM cluster"). It holds no placeholders: leave this tracked file as it is (an
# edit marks the git commit recorded in every output `+dirty`) and give your cluster's
# values on the command line, e.g.
#   .venv/bin/snakemake --workflow-profile profiles/slurm --configfile config/paper.yaml \
#       --max-threads 8 --default-resources slurm_partition=long slurm_account=myproj
# Each entry is a command-line option (`max-threads: 2` is `--max-threads 2`); an option
# given on the command line replaces the whole entry here.
executor: slurm
jobs: 200                 # jobs queued or running at once
latency-wait: 60          # shared file systems can show outputs late
rerun-incomplete: true
printshellcmds: true
retries: 1                # a job that fails (e.g. hits its wall time) is submitted once
                          # more; the rules' own wall-time estimates then double, and a
                          # shear run resumes from its checkpoint
slurm-status-command: squeue  # works with and without accounting (without it, the
                          # default sacct fails and the run waits forever on finished
                          # jobs); needs MinJobAge >= 120 s (default 300 s; see
                          # `scontrol show config | grep MinJobAge`)

# No partition and no account: the plugin submits to the cluster's default partition and
# with no -A (your default account, if the cluster has accounts). Set them with
# --default-resources slurm_partition=NAME slurm_account=NAME (every rule that runs on
# the cluster declares its own mem_mb and runtime, so nothing else is lost).
default-resources:        # for rules that declare none of their own
  mem_mb: 2000
  runtime: 30             # minutes

max-threads: 2            # no job asks for more than 2 cores, which every node has; on
                          # nodes of 8 cores or more: --max-threads 8. A job asking for
                          # more cores (or memory) than any node has pends forever
                          # (squeue reason PartitionConfig); `sinfo -o "%P %c %m"` lists
                          # the nodes' cores and memory [MB].
set-threads:              # the engine's thread count (NUMBA_NUM_THREADS) is the job's,
  relax: 2                # capped by max-threads
  collide: 8
  collide_other_reading: 8
  collide_n: 8
  collide_dt: 8
  sens_collide: 8
  movie_collision_run: 8
  shear_head: 8
  shear_run: 8
  sens_shear_run: 8
  movie_shear_run: 8

set-resources:
  relax:
    mem_mb: 3000
  collide:
    mem_mb: 4000
    # The collide rule asks for a wall time estimated per run from N, V, dt and the
    # threads (workflow/rules/common.smk: collide_runtime; ~3 h for V = 2e-3 at
    # N = 10^4 on 2 threads or more, ~20 min at V = 6e-2), doubled on the retry. A
    # fixed limit here replaces the estimate and does not double on the retry:
    # runtime: 6h
  shear_head:
    mem_mb: 4000
  shear_run:
    mem_mb: 4000
    # Estimated per run from M, N, the rate, strain_end and dt (common.smk:
    # shear_run_runtime; strain 10 at 10^-4.5 with M N = 2 x 10^4 is ~1.6e11
    # particle-steps, several hours). It checkpoints every shear.checkpoint_minutes.
