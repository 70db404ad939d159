# Two commands on a fresh machine: `make demo` (the main job) and `make test`.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
STAMP := $(VENV)/.installed

.PHONY: setup demo test test-all bench clean

setup: $(STAMP)

LOCK := requirements.lock
PIP_INSTALL = $(VENV)/bin/pip install --quiet --progress-bar off --disable-pip-version-check --no-input
# This machine's pip config names local file:// indexes that lack most projects: one warning each.
PIP_QUIET = 2>&1 | sed "/^WARNING: Location 'file:.*' is ignored: it is neither a file nor a directory/d"

# Exactly the lock, hash-checked, nothing resolved (--no-deps). torch first, from pip's find-links
# only (--no-index): this disk's 2.13.0+cpu file, hash-checked against the lock's torch==2.13.0 entry;
# with PyPI in view pip would prefer PyPI's hashed CUDA wheel (its nvidia-* libraries unlocked).
# Then vglb itself, editable, with no index and no build isolation: it is built by the lock's
# setuptools (isolation would fetch setuptools>=68 unhashed). New dependency: tools/lock.py.
$(STAMP): SHELL := /bin/bash
$(STAMP): .SHELLFLAGS := -o pipefail -c
$(STAMP): $(LOCK) pyproject.toml
	@test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	@sed -n '/^torch==/,/[^\\]$$/p' $(LOCK) > $(VENV)/torch.lock
	@$(PIP_INSTALL) --require-hashes --no-deps --no-index -r $(VENV)/torch.lock $(PIP_QUIET)
	@$(PIP_INSTALL) --require-hashes --no-deps -r $(LOCK) $(PIP_QUIET)
	@$(PIP_INSTALL) --no-deps --no-build-isolation --no-index -e . $(PIP_QUIET)
	@$(VENV)/bin/python tools/lock.py --installed
	@touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/vglb demo --out out/demo

# The default suite (a few minutes, two workers: pyproject's addopts); test-all adds the
# runs marked slow (tens of CPU-minutes of training).
test: $(STAMP)
	$(VENV)/bin/pytest -q

test-all: $(STAMP)
	$(VENV)/bin/pytest -q -m ''

bench: $(STAMP)
	$(VENV)/bin/vglb bench sim --json

clean:
	rm -rf out .pytest_cache
