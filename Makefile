# vislight: `make run` sets up and runs the app, `make test` sets up and runs every test.
# Both create .venv, install the project with its extras and the Debian packages it needs.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
OUT    ?= out

.PHONY: run test sysdeps assets clean

run: sysdeps $(STAMP)
	$(BIN)/vislight compare --mesh torus --left lambert --right oren-nayar --view iso --size 640x480 --out $(OUT)
	@echo "The default comparison (torus, Lambert left, Oren-Nayar right) is in $(OUT)/comparison.png"

test: sysdeps $(STAMP)
	$(BIN)/python -m pytest

sysdeps:
	@sh scripts/sysdeps.sh

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,reference]'
	@touch $@

# Regenerate the built-in asset files (committed; deterministic).
assets: $(STAMP)
	$(BIN)/python scripts/make_assets.py

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache *.egg-info
