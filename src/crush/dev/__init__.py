"""The developers' tools, beside the product: the benchmarks against LAMMPS (``bench``) and
the machine's limits (``roofline``), the LAMMPS reference runs (``lammps_ref``) and the
sheared-stress validation (``validate_shear``), and the reference campaign's store with
its results page (``reference``, ``page``)."""
