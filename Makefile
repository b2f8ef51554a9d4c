# rdm: two commands do all the set-up (see README).
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
ROBOT   ?= rediestro

.PHONY: run test bench report clean venv chromium

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || { echo "setup: creating the virtual environment $(VENV)/"; $(PY) -m venv $(VENV); }
	@echo "setup: upgrading pip in $(VENV)/"
	@$(BIN)/python -m pip install --upgrade --quiet pip
	@echo "setup: installing rdm (editable) and the dependencies pinned in pyproject.toml [test,bench] into $(VENV)/ (about a minute the first time)"
	@$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	@touch $(STAMP)

venv: $(STAMP)

run: $(STAMP)
	$(BIN)/rdm generate $(ROBOT)
	$(BIN)/rdm report $(ROBOT)
	$(BIN)/rdm demo $(ROBOT)

# tests/test_replay.py renders the HTML replay in headless Chromium (Debian's `chromium`): installed here
# when missing if we are root with apt-get (as .ci/run installs clang); otherwise the test is skipped
# (it fails instead when CI is set).
chromium:
	@command -v chromium >/dev/null || { \
	    if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	        echo "setup: installing Debian's chromium (apt-get) for tests/test_replay.py"; \
	        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; \
	    else \
	        echo "setup: chromium is missing: tests/test_replay.py will be skipped (install it: sudo apt-get install chromium)"; \
	    fi; }

test: $(STAMP) chromium
	$(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/python -m bench.run

clean:
	find generated -mindepth 1 -maxdepth 1 ! -name README.md -exec rm -rf {} +
	rm -rf runs bench/build
