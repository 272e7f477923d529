# rl687 — build the report, run the checks.
#
#   make report   build the whole report into _build/html (creates .venv first)
#   make pdf      the same, and the report as one PDF, _build/pdf/rl687-report.pdf
#   make test     ruff + pytest (unit, equivalence, notebook and site checks)
#   make bench    time the batched engine
#   make clean    remove the built site, generated notebooks and the results cache

SHELL := /bin/bash
.SHELLFLAGS := -euo pipefail -c
.DEFAULT_GOAL := report

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.stamp
CHROMIUM := /usr/bin/chromium

.PHONY: venv browser report pdf test bench clean

venv: $(STAMP)

# The stamp is newer than both inputs once they are installed, so an unchanged
# tree costs nothing; editing either file reinstalls. The engine is compiled for
# every algorithm and environment of the study and of the report's pages once here,
# so a first run is warm. The pinned requirements are installed by uv (pinned
# itself, installed by pip): the same pins, in 9 s where pip takes 80 to 90 s from
# a warm cache. uv does not byte-compile; the packages are byte-compiled on the
# other core while the engine compiles on this one (compileall reports the odd file
# it cannot compile, such as a package's templates: that is not an error here).
UV_REQUIREMENT := uv==0.13.15

$(STAMP): requirements.txt pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check $(UV_REQUIREMENT)
	$(BIN)/uv pip install --quiet --python $(BIN)/python -r requirements.txt
	$(BIN)/uv pip install --quiet --python $(BIN)/python --no-deps -e .
	( $(BIN)/python -m compileall -q -j 0 "$$($(BIN)/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')" > /dev/null 2>&1 || true ) & \
	$(BIN)/rl687 compile; status=$$?; wait; exit $$status
	@touch $@

# The site tests drive Debian's chromium through playwright; playwright's own
# browser download is never used.
browser:
	@if [ -x $(CHROMIUM) ]; then \
		echo "chromium: $(CHROMIUM)"; \
	else \
		apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y chromium; \
	fi

report: venv
	$(BIN)/rl687 report
	@echo "The report is at $(CURDIR)/_build/html/index.html"

# The site, and the report printed to one PDF by the system chromium; the site
# links the PDF and carries a copy of it.
pdf: venv browser
	$(BIN)/rl687 report --pdf

test: venv browser
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/pytest

bench: venv
	$(BIN)/rl687 bench

clean:
	rm -rf _build book/_generated .rl687-cache
