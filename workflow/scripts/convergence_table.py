"""Rule convergence_table: the time-step convergence of the collision results
(crush.analysis.convergence): per (dt, V) the broken fraction and e with their differences
from the smallest dt paired by sample, and V_c per dt; the units beside each table."""

from crush.job_start import start

start(snakemake)

from crush.analysis import (  # noqa: E402
    THRESHOLD_UNITS,
    collision_table,
    convergence,
    convergence_units,
)
from crush.io import write_table  # noqa: E402

out = snakemake.output
by_speed, thresholds = convergence(collision_table(snakemake.input.runs), snakemake.params.u)
write_table(by_speed, out.table, out.units, convergence_units(by_speed), html=out.html)
write_table(thresholds, out.thresholds, out.thresholds_units,
            {"dt": "sqrt(m/k_n)", **THRESHOLD_UNITS})
print(by_speed.to_string())
print(thresholds[["dt", "V_c", "V_c_err", "break_p", "max_local_slope"]].to_string())
