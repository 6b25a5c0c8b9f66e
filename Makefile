# Two entry points: `make run` (service / example) and `make test` (the whole suite, ruff and mypy included).
# Both install from constraints.txt, the versions that passed (`make lock` regenerates it).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
LOCK := constraints.txt
PIP_INSTALL := $(PY) -m pip install -c $(LOCK)
STAMP_RUN := $(VENV)/.installed-run
STAMP_DEV := $(VENV)/.installed-dev
# The browser tests drive Debian's chromium (tests/app/test_page_browser.py).
CHROMIUM := /usr/bin/chromium
DEBIAN_PACKAGE := sh scripts/debian-package

.PHONY: run test chromium lint typecheck pytest bench lock clean
.DELETE_ON_ERROR:

# Debian's python3 makes venvs only with its python3-venv package.
$(PY):
	$(DEBIAN_PACKAGE) python3-venv $(PYTHON) -m venv $(VENV)

$(STAMP_RUN): pyproject.toml $(LOCK) | $(PY)
	$(PIP_INSTALL) pip
	$(PIP_INSTALL) -e .
	touch $@

$(STAMP_DEV): pyproject.toml $(LOCK) | $(PY)
	$(PIP_INSTALL) pip
	$(PIP_INSTALL) -e '.[dev]'
	touch $@ $(STAMP_RUN)

run: $(STAMP_RUN)
	$(PY) -m app

# Installs Debian's chromium when it is missing and this user may (root or passwordless sudo); otherwise
# stops at once with the command to run.
chromium:
	@$(DEBIAN_PACKAGE) chromium test -x $(CHROMIUM)

lint: $(STAMP_DEV)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

typecheck: $(STAMP_DEV)
	$(VENV)/bin/mypy

pytest: $(STAMP_DEV) chromium
	$(PY) -m pytest

# chromium first: a machine that cannot get it stops before anything is installed.
test: chromium lint typecheck pytest

bench: $(STAMP_DEV)
	$(PY) bench/plan_latency.py

# A throwaway venv with every extra of pyproject.toml, then pip check and pip freeze (scripts/lock).
lock:
	sh scripts/lock $(PYTHON)

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache build *.egg-info
