# Workflow profile for a SLURM cluster, through snakemake-executor-plugin-slurm
# (install it beside Snakemake: pip install snakemake-executor-plugin-slurm).
#   snakemake --workflow-profile profiles/slurm --configfile config/paper.yaml
# Replace the <placeholders> with your cluster's partition and account. Each entry is a
# command-line option (`set-threads: collide: 8` is `--set-threads collide=8`); options
# given on the command line replace the whole entry.
executor: slurm
jobs: 200                 # jobs queued or running at once
latency-wait: 60          # shared file systems can show outputs late
rerun-incomplete: true
printshellcmds: true
retries: 1                # a job that fails (e.g. hits its wall time) is submitted once
                          # more; the packing, collision and shear rules then ask for 2x
                          # runtime, and a shear run resumes from its checkpoint

default-resources:        # for rules that declare none of their own
  slurm_partition: "<partition>"
  slurm_account: "<account>"
  mem_mb: 2000
  runtime: 30             # minutes

set-threads:              # the engine's thread count (NUMBA_NUM_THREADS) is the job's
  relax: 2
  collide: 8
  shear_run: 8

set-resources:
  relax:
    mem_mb: 3000
  collide:
    mem_mb: 4000
    # The collide rule asks for a wall time estimated per run from N, V, dt and the
    # threads (workflow/rules/common.smk: collide_runtime; ~3 h for V = 2e-3 at
    # N = 10^4 on 8 threads, ~20 min at V = 6e-2). A fixed limit replaces the estimate:
    # runtime: 6h
    # slurm_partition: "<long partition>"
  shear_run:
    mem_mb: 4000
    # Estimated per run from M, N, the rate, strain_end and dt (common.smk:
    # shear_run_runtime; strain 10 at 10^-4.5 with M N = 2 x 10^4 is ~1.6e11
    # particle-steps, several hours). It checkpoints every shear.checkpoint_minutes.
