"""Rules movie_collision and movie_shear: the animated GIF of the rule's run
(crush.movies), and a page that shows it (the Snakemake report plays a GIF only inside an
HTML page)."""

from crush.job_start import start

start(snakemake)

from crush import movies  # noqa: E402
from crush.io import read_dataset  # noqa: E402

opts = snakemake.params.movies
draw = {"movie_collision": movies.collision_movie, "movie_shear": movies.shear_movie}
draw[snakemake.rule](read_dataset(snakemake.input.run), snakemake.output.gif,
                     fps=opts["fps"], dpi=opts["dpi"])
movies.gif_page(snakemake.output.gif, snakemake.output.page)
print(f"{snakemake.rule}: wrote {snakemake.output.gif} and {snakemake.output.page}")
