# The two Quick-start commands: `make run` and `make test`; each sets up .venv itself.
# `make test` also installs Debian's chromium, postgresql, redis-server, nginx and nodejs when
# missing. `make check` is the inner loop: lint, the JS unit tests and every test not marked
# slow, browser, services or deploy (tests/conftest.py, CONTRIBUTING.md).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test check lint bench setup browser services

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

setup: $(STAMP)

run: $(STAMP)
	$(BIN)/termscope serve --host 127.0.0.1 --port 8000

# Debian's chromium for the browser tests (no browser download works here).
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq chromium >/dev/null; \
	  else sudo apt-get update -qq && sudo apt-get install -y -qq chromium >/dev/null; fi; }

# The page's pure modules (static/js) under node's built-in test runner: tests/js, no packages;
# Debian's nodejs when node is missing.
.PHONY: js-test
js-test:
	@command -v node >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq nodejs >/dev/null; \
	  else sudo apt-get update -qq && sudo apt-get install -y -qq nodejs >/dev/null; fi; }
	node --test tests/js/

# Debian's PostgreSQL, Redis and nginx for the tests that start their own (tests/services.py;
# nginx: tests/deploy). The tests run the programs themselves; on a machine with systemd,
# Debian's nginx package also starts its own site on port 80 (`systemctl disable --now nginx`).
services:
	@{ ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1 && command -v redis-server >/dev/null 2>&1 \
	  && { command -v nginx || test -x /usr/sbin/nginx; } >/dev/null 2>&1; } || { \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq postgresql redis-server nginx >/dev/null; \
	  else sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq postgresql redis-server nginx >/dev/null; fi; }

test: $(STAMP) browser services js-test
	$(BIN)/ruff check app tests benchmarks deploy
	$(BIN)/pytest -n 2 --dist loadgroup -q

check: $(STAMP) js-test
	$(BIN)/ruff check app tests benchmarks deploy
	$(BIN)/pytest -n 2 --dist loadgroup -q -m "not (slow or browser or services or deploy)"

lint: $(STAMP)
	$(BIN)/ruff check app tests benchmarks deploy

bench: $(STAMP)
	$(BIN)/python -m benchmarks.run
