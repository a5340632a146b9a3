# panto_ros: the two commands README shows are `make demo` and `make test`; each runs the
# whole set-up first (tools/setup.sh is idempotent and fast when nothing changed).
SHELL := /bin/bash
.DEFAULT_GOAL := test
PYTEST_ARGS ?=

.PHONY: setup test demo lint clean distclean figures

setup:
	tools/setup.sh

test: setup
	tools/run.sh python -m pytest test/ -ra $(PYTEST_ARGS)

demo: setup
	tools/run.sh python -m panto_ros.demo

# Regenerate the committed figures in docs/figures/ (README "Figures"); about a minute.
figures: setup
	tools/run.sh python -m panto_ros.analysis.make_docs_figures

lint: setup
	tools/run.sh ruff check .

# Build products only; the venv stays (distclean removes it too).
clean:
	rm -rf build install log .pytest_cache .ruff_cache .hypothesis
	find . -path ./.venv -prune -o -name __pycache__ -type d -exec rm -rf {} +
	rm -rf *.egg-info

distclean: clean
	rm -rf .venv
