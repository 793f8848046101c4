# The two commands of the README's quick start; both install what is missing first.
.PHONY: run test setup status

run: setup
	.venv/bin/snakemake -j2 all

test: setup
	.venv/bin/python -m pytest -ra --durations=15

setup:
	bash scripts/setup.sh

status:
	.venv/bin/python -m nutshake status
