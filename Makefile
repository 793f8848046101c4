# The two commands of the README's quick start; both install what is missing first.
.PHONY: run test setup status

run: setup
	.venv/bin/snakemake -j2 all

# The tests two at a time (pytest-xdist, a test file per worker), then those that take both
# cores (two MPI ranks: the MPI-ranks test and the real-SLURM test) alone.
test: setup
	.venv/bin/python -m pytest -ra -n 2 --dist loadfile --durations=15 -m "not slurm and not alone"
	.venv/bin/python -m pytest -ra --durations=5 -m "alone or slurm"

setup:
	bash scripts/setup.sh

status:
	.venv/bin/python -m nutshake status
