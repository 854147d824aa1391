# auv-torchrl — one-command set-up: `make train` and `make test` install into .venv first when needed.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export MUJOCO_GL ?= egl
export PYOPENGL_PLATFORM ?= egl

.PHONY: install test test-all lint train sweep robust baselines smoke report bench clean

$(STAMP): pyproject.toml setup.py
	@test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e ".[dev,all]"  # all: the wandb, tensorboard, slurm and ray extras
	@touch $(STAMP)

install: $(STAMP)

# pytest-xdist: one worker per core (at most 4), each test file on one worker (its module fixtures built
# once); TEST_JOBS=0 runs in one process
TEST_JOBS ?= auto
XDIST = -n $(TEST_JOBS) --maxprocesses 4 --dist loadfile

test: $(STAMP)
	$(BIN)/pytest -m "not slow" $(XDIST) $(ARGS)

test-all: $(STAMP)
	$(BIN)/pytest $(XDIST) $(ARGS)

lint: $(STAMP)
	$(BIN)/ruff check auv_torchrl tests
	$(BIN)/ruff format --check auv_torchrl tests

train: $(STAMP)
	$(BIN)/auv-train $(ARGS)

# Table 1 as one Hydra multirun (docs/REPORTING.md); rerun the same line to continue an interrupted sweep
sweep: $(STAMP)
	$(BIN)/auv-train -m experiment=table1 current.intensity=0.25,0.5,0.75,1.0 seed=0 $(ARGS)

# one policy for every current, the one that ships (docs/RESULTS.md): SEED=1 for another training seed
robust: $(STAMP)
	$(BIN)/auv-train -m experiment=robust seed=$(or $(SEED),0) $(ARGS)

baselines: $(STAMP)
	$(BIN)/auv-train -m experiment=table1 recipe.policy=los,random current.intensity=0.25,0.5,0.75,1.0 seed=0 $(ARGS)

smoke: $(STAMP)
	$(BIN)/auv-train -m experiment=smoke current.intensity=0.25,1.0 seed=0 $(ARGS) && $(BIN)/auv-report multirun/smoke

report: $(STAMP)
	$(BIN)/auv-report $(or $(DIR),multirun/table1) $(ARGS)

bench: $(STAMP)
	$(BIN)/auv-bench $(ARGS)

clean:
	rm -rf outputs multirun .pytest_cache .ruff_cache
