#!/usr/bin/env bash
# Run by Snakemake inside the new conda environment, from its working directory (the
# repository root): install the crush package itself.
set -euo pipefail
pip install --no-deps -e .
