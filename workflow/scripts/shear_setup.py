"""Rule shear_setup: M crushable particles pressed in the periodic box to shear.pressure
and settled until at rest (crush.shear.setup), ready to shear."""

import time

from crush.script import start

start(snakemake)

from crush import shear  # noqa: E402
from crush.datasets import read_bonds, read_packing, shear_setup_dataset  # noqa: E402
from crush.io import read_dataset, write_dataset  # noqa: E402
from crush.params import ContactLaw  # noqa: E402

params = snakemake.params
sh = params.shear
sample, N = int(snakemake.wildcards.sample), int(snakemake.wildcards.N)
particles = []
for path in snakemake.input.particles:
    ds = read_dataset(path)
    particles.append((read_packing(ds), read_bonds(ds)))
print(f"shear setup: sample {sample}, M = {len(particles)} particles of N = {N} "
      f"(seeds {params.seeds[0]}..{params.seeds[-1]}), pressure = {sh['pressure']:g} k_n, "
      f"compress_speed = {sh['compress_speed']:g}, settle windows {sh['settle_window']:g}")

last = [0.0]


def progress(phi_M, n_bond, P):
    if time.perf_counter() - last[0] > 10.0:
        last[0] = time.perf_counter()
        print(f"{time.strftime('%H:%M:%S')} compression: phi_M = {phi_M:.4f}, N_bond = {n_bond}, "
              f"P = {P:.3g} k_n")


discs, bonds, springs, side, info = shear.setup(
    particles, seed=sample, P_target=sh["pressure"], law=ContactLaw(**params.physics),
    dt=sh["dt"], compress_speed=sh["compress_speed"], barostat_time=sh["barostat_time"],
    barostat_modulus=sh["barostat_modulus"], settle_window=sh["settle_window"],
    settle_tolerance=sh["settle_tolerance"], rest_kinetic=sh["rest_kinetic"],
    settle_max_time=sh["settle_max_time"], phi_quench=sh["phi_start"], progress=progress)
config = {"physics": params.physics, "packing": {"N": N},
          "shear": {**sh, "sample": sample, "seeds": params.seeds}}
write_dataset(shear_setup_dataset(discs, bonds, springs, side, info),
              snakemake.output.setup,
              config, sample, f"shear_setup: sample {sample}, {len(particles)} particles of "
              f"N = {N} pressed to P = {sh['pressure']:g} k_n",
              parents=list(snakemake.input.particles))
print(f"L = {side:.6g} d; random placement quenched at phi_M = {info['phi_M_quenched']:.4f}, "
      f"then {info['compression_time']:.4g} time units of compression and "
      f"{info['settle_time']:.4g} of settling to phi_M = {info['phi_M']:.4f}; bonds "
      f"{info['bonds_initial']} -> "
      f"{info['bonds_after_setup']}; P = {info['P_settled']:.3g} k_n, kinetic energy "
      f"{info['kinetic_settled']:.3g} k_n d^2; largest overlap "
      f"{info['max_overlap']:.3g} d")
