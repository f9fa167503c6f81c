"""crush: a 2D discrete-element pipeline for crushable granular particles.

Reproduces and extends Ishikawa & Takada's study of crushable particles (clusters of
bonded bidisperse discs). Units throughout: small-disc diameter d = 1, small-disc mass
m = 1, normal stiffness k_n = 1 (see ``docs/model.md``).

The public API, imported on first use (so that ``import crush`` stays light)::

    import crush

    a, bonds_a, _ = crush.bonded_particle(500, seed=0)    # a crushable particle
    b, bonds_b, _ = crush.bonded_particle(500, seed=1)
    run = crush.run_collision(a, bonds_a, b, bonds_b, V=0.02, b=0.3)   # an xarray Dataset
    crush.write_dataset(run, "collision.nc", {}, 0, "a collision")

    grains = [crush.bonded_particle(200, seed=k)[:2] for k in range(8)]
    discs, bonds, springs, side, _ = crush.shear_setup(grains, seed=1, P_target=5e-5)
    sheared = crush.run_shear(discs, bonds, side, rate=10**-2.5, strain_end=0.5,
                              springs=springs)
"""

from importlib import import_module

__version__ = "0.1.0"

#: public name -> (module, attribute)
API = {
    "ContactLaw": ("params", "ContactLaw"),
    "bonded_particle": ("packing", "bonded_particle"),
    "run_collision": ("collision", "run_collision"),
    "shear_setup": ("shear", "setup"),
    "run_shear": ("shear", "run_shear"),
    "Barostat": ("barostat", "Barostat"),
    "Simulation": ("engine", "Simulation"),
    "read_dataset": ("io", "read_dataset"),
    "open_dataset": ("io", "open_dataset"),
    "write_dataset": ("io", "write_dataset"),
    "collision_table": ("analysis", "collision_table"),
    "shear_table": ("analysis", "shear_table"),
    "threshold": ("analysis", "threshold"),
    "check_config": ("config", "check"),
}
__all__ = ["__version__", *API]


def __getattr__(name):
    if name not in API:
        raise AttributeError(f"module 'crush' has no attribute {name!r}")
    module, attr = API[name]
    value = getattr(import_module(f".{module}", __name__), attr)
    globals()[name] = value
    return value


def __dir__():
    return sorted(__all__)
