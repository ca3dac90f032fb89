# The two README commands: `make demo` (main job) and `make test` (the tests).
# Both build a local virtual environment from the lock file on a fresh machine.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
LOCK := requirements/lock.txt
STAMP := $(VENV)/.installed
# uv installs the lock; it is itself pinned here (bootstrapped by pip, once per venv)
UV_VERSION := 0.13.15
UV := $(BIN)/uv
EXTRAS := --extra dev --extra ray

.PHONY: demo test _unit check docs lock upgrade-latest lint bench clean

# Bytecode is compiled on first import and kept: with PYTHONDONTWRITEBYTECODE set, every node
# process the tests start would compile rclpy, numpy, scipy and pcrc again, about 2 s of CPU
# each. The install does not compile the whole venv (about 30 s of CPU, most of it for modules
# pcrc never imports); the first imports compile what is used (about 4 s of CPU)
unexport PYTHONDONTWRITEBYTECODE

# The venv is rebuilt from scratch whenever the lock or pyproject changes, so it holds exactly
# the lock's versions (hash-checked) and pcrc itself, editable.
$(STAMP): $(LOCK) pyproject.toml
	rm -rf $(VENV)
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q "uv==$(UV_VERSION)"
	$(UV) pip install -q --python $(BIN)/python --require-hashes -r $(LOCK)
	$(UV) pip install -q --python $(BIN)/python --no-deps -e .
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/pcrc demo

# pytest: the 25 slowest tests printed, JUnit XML under out/test-results/
PYTEST := $(BIN)/pytest -q --durations=25
# the tests that start no DDS participant run on every core (a module's tests that share a
# module-scoped fixture in one worker, so it is built once: tests/conftest.py); the live ones three
# at a time (each on a DDS domain it claims; a file's tests stay in one worker, so a file's live
# cell starts once; the benchmark smoke's DDS stages spread one by one), but those marked solo one
# at a time: they measure a bound on the wall clock, or need the CPU a cell was sized for, against
# a machine that is not also running other live tests (the file says which)
UNIT := -n auto --dist loadgroup --no-loadscope-reorder -m "not dds"
LIVE := -n 3 --dist loadgroup --no-loadscope-reorder -m "dds and not solo"
SOLO := -m "dds and solo"

# The solo phase mostly waits (its cells run at real rate: about a quarter of one core), so
# types, the manual and the unit phase run beside it, at nice 19. That side runs in a session of
# its own, stopped with the solo phase on Ctrl-C, and with SIGINT at its default (a shell's
# background job ignores it, and tests stop commands with it). Where the kernel groups each
# session for the scheduler (autogroup, /proc/self/autogroup, as here), nice counts only inside
# a session's group, and that side's group shares the CPU with the solo phase's as an equal: a
# busy loop on the solo side had 0.73 of a core beside it, not all of one. Setting that group to
# nice 19 as well gave the busy loop 0.95, but the unit side then took 465 s instead of about
# 316, well past the solo phase's 313, so the group is left at nice 0: the solo tests' budgets
# are sized for a machine shared this way. Its output is printed after; the solo phase has a temporary folder of its own (per checkout,
# outside it, wiped by the next run).
SOLO_TMP = $${TMPDIR:-/tmp}/pcrc-solo-$$(echo "$(CURDIR)" | cksum | cut -d' ' -f1)
UNIT_LOG := out/test-results/unit.log

# everything, as CI runs it: lint, types and the whole suite
test: $(STAMP)
	$(BIN)/ruff check .
	@mkdir -p out/test-results
	@setsid env --default-signal=INT nice -n 19 $(MAKE) --no-print-directory _unit > $(UNIT_LOG) 2>&1 & unit=$$!; \
	trap 'kill -TERM -$$unit 2>/dev/null; exit 130' INT TERM HUP; \
	echo "types, manual and unit phase beside the solo phase (output: $(UNIT_LOG))"; \
	$(PYTEST) $(SOLO) --basetemp=$(SOLO_TMP) --junitxml=out/test-results/dds-solo.xml; solo=$$?; \
	wait $$unit; rc=$$?; echo "--- types, manual and unit phase (exit $$rc)"; cat $(UNIT_LOG); \
	test $$solo -eq 0 && test $$rc -eq 0
	$(PYTEST) $(LIVE) --junitxml=out/test-results/dds.xml

# types, the manual and the tests without DDS (the part of `make test` beside the solo phase):
# mypy and mkdocs run on one core each, so they run beside the unit tests, not before them;
# their output is printed after the tests'
_unit: $(STAMP)
	@mkdir -p out/test-results
	@$(BIN)/mypy > out/test-results/types.log 2>&1 & types=$$!; \
	$(MAKE) --no-print-directory docs > out/test-results/docs.log 2>&1 & docs=$$!; \
	$(PYTEST) $(UNIT) --junitxml=out/test-results/unit.xml; rc=$$?; \
	wait $$types; t=$$?; wait $$docs; d=$$?; \
	echo "--- types (exit $$t)"; cat out/test-results/types.log; \
	echo "--- manual (exit $$d)"; cat out/test-results/docs.log; \
	test $$rc -eq 0 && test $$t -eq 0 && test $$d -eq 0

# the manual (mkdocs.yml, docs/), strict: a broken link or a missing page is an error
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict -d out/site

# for iterating: lint, types and the tests that need no DDS and are not slow (under 3 minutes)
check: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/mypy
	$(PYTEST) -n auto --dist loadgroup -m "not dds and not slow" --junitxml=out/test-results/check.xml

# refresh the lock to the newest releases pyproject's ranges allow (commit the result)
lock: $(STAMP)
	$(UV) pip compile pyproject.toml $(EXTRAS) --python-version 3.11 --generate-hashes \
	  --upgrade --custom-compile-command "make lock" -q -o $(LOCK)

# not the CI path: a throw-away venv with the newest releases pyproject allows, to try them
upgrade-latest:
	rm -rf .venv-latest
	$(PY) -m venv .venv-latest
	.venv-latest/bin/pip install -q "uv==$(UV_VERSION)"
	.venv-latest/bin/uv pip install -q --python .venv-latest/bin/python --upgrade -e ".[dev,ray]"
	.venv-latest/bin/ruff check . && .venv-latest/bin/mypy && .venv-latest/bin/pytest -q -m "not dds and not slow"

lint: $(STAMP)
	$(BIN)/ruff check .

bench: $(STAMP)
	$(BIN)/python -m benchmarks

clean:
	rm -rf $(VENV) .venv-latest out
