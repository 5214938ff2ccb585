# vislight: `make run` sets up and runs the app, `make test` sets up and runs every test.
# Both create .venv, install the project with its extras and the Debian packages it needs.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
OUT    ?= out
# pytest workers (pytest-xdist): one per core; `make test JOBS=0` runs the suite in one process.
JOBS   ?= auto

.PHONY: run test sysdeps assets clean

# Opens the app; without a display it runs it under Xvfb and saves the window as a PNG.
run: sysdeps $(STAMP)
	@if [ -n "$$DISPLAY$$WAYLAND_DISPLAY" ]; then \
		$(BIN)/vislight; \
	else \
		mkdir -p $(OUT) && \
		xvfb-run -a -s "-screen 0 1920x1080x24" $(BIN)/vislight --screenshot $(OUT)/vislight-window.png && \
		echo "No display here: vislight ran under Xvfb; the window is saved in $(OUT)/vislight-window.png"; \
	fi

test: sysdeps $(STAMP)
	$(BIN)/ruff check vislight tests scripts benchmarks examples
	$(BIN)/ruff format --check vislight tests scripts benchmarks examples
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -n $(JOBS) --dist worksteal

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
