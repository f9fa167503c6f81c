"""crush: a 2D discrete-element pipeline for crushable granular particles.

Reproduces and extends Ishikawa & Takada's study of crushable particles (clusters of
bonded bidisperse discs). Units throughout: small-disc diameter d = 1, small-disc mass
m = 1, normal stiffness k_n = 1 (see ``docs/model.md``).
"""

__version__ = "0.1.0"
