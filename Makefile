# The two commands of the README's quick start; both install what is missing first.
.PHONY: run test setup status

run: setup
	.venv/bin/snakemake -j2 all

# The tests two at a time (pytest-xdist, a test file per worker), then those that take both
# cores (two MPI ranks: the MPI-ranks test and the real-SLURM test) alone, then the mutation
# check (one-line changes of the physics that the offline tests must each catch; docs/tests.md).
test: setup
	.venv/bin/python -m pytest -ra -n 2 --dist loadfile --durations=15 -m "not slurm and not alone"
	.venv/bin/python -m pytest -ra --durations=5 -m "alone or slurm"
	.venv/bin/python tests/mutation/run.py

setup:
	bash scripts/setup.sh

status:
	.venv/bin/python -m nutshake status
