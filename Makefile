# rdm: two commands do all the set-up (see README).
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
ROBOT   ?= robots/rediestro.yaml

.PHONY: run test bench report clean venv

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade --quiet pip
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	touch $(STAMP)

venv: $(STAMP)

run: $(STAMP)
	$(BIN)/rdm generate $(ROBOT)
	$(BIN)/rdm report $(ROBOT)
	$(BIN)/rdm demo $(ROBOT)

test: $(STAMP)
	$(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/python -m bench.run

clean:
	rm -rf generated/rediestro* generated/.builds runs bench/build
