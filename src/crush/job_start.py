"""The start of every workflow script (``workflow/scripts``): the job's thread count, its
log, and a log line whenever Numba compiles a kernel. It runs before anything else imports
numba (which reads its thread count once, at import)."""

import os
import sys


def start(snakemake, mode="w"):
    """Run the job's numba kernels on the job's ``threads`` and send stdout and stderr to
    its log (``mode="a"`` appends, for a run that resumes). Call it before importing
    anything that imports numba: numba reads its thread count once, at import."""
    os.environ["NUMBA_NUM_THREADS"] = str(snakemake.threads)
    os.environ.setdefault("MPLBACKEND", "Agg")  # figures are files, never windows
    sys.stdout = sys.stderr = open(snakemake.log[0], mode, buffering=1)
    from .progress import report_compilation  # numba is imported here, after its threads

    report_compilation(sys.stderr)
