# Software of every rule (their `conda:` directive). Used only with `--sdm conda`; by
# default the rules run in the environment Snakemake itself runs in, built from
# environment.txt, whose pins these are. crush.post-deploy.sh installs the package.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python =3.11
  - pip
  - pip:
      - numpy==2.4.6
      - numba==0.68.1
      - llvmlite==0.50.0
      - xarray==2026.9.0
      - netCDF4==1.7.5.1.post1
      - pandas==3.1.2
      - matplotlib==3.11.2
