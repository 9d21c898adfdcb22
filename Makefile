# Two commands: `make reproduce` (the main job) and `make test`. Both create .venv first.
# `make test PYTHON=python3.12 VENV=.venv312`: the suite on another interpreter (PyBullet then compiles from source)
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
OUT ?= results
# PPO budget of `make reproduce` (gait steps); `make reproduce FULL=1` trains the full residual run,
# the from-scratch study (3 seeds x 1M steps, passive: the biped alone is out of PPO's reach, README; train.study)
# and the robust-scratch study (5 seeds x 3M steps, 47 min here; train.seed_report)
TIMESTEPS ?= $(if $(FULL),200000,10000)
EPISODES ?= $(if $(FULL),20,5)

.PHONY: venv reproduce test docs bench clean

venv: $(VENV)/.installed

# every extra plus the test and docs tools, at the versions of constraints.txt
$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip==25.3
	$(PY) -m pip install --quiet -c constraints.txt -e '.[all,test,docs]'
	$(PY) -m exo_envs.warmup
	touch $@

reproduce: venv
	$(PY) -m baselines.ballistic sweep --out $(OUT)/sweep
	$(PY) -m baselines.ballistic sensitivity --out $(OUT)/sensitivity
	$(PY) -m baselines.assist histogram --out $(OUT)/assist
	$(PY) -m baselines.assist branches --out $(OUT)/assist
	$(PY) -m baselines.zmp walk --out $(OUT)/zmp
	$(PY) -m train.ppo --env-kwargs device=passive --timesteps $(TIMESTEPS) --seed 0 --out $(OUT)/runs
	$(PY) -m train.evaluate --run $$(ls -td $(OUT)/runs/*/ | head -n 1) --episodes $(EPISODES) --expert-episodes 2 --compare expert linear_expert --record --out $(OUT)/report
	$(if $(FULL),$(PY) -m train.study --train --devices passive --seeds 0 1 2 --timesteps 1000000 --runs-residual $$(ls -td $(OUT)/runs/*/ | head -n 1) --out $(OUT)/study)
	$(if $(FULL),$(PY) -m train.study --train --preset robust-scratch --seeds 0 1 2 3 4 --timesteps 3000000 --select validation --baselines expert --out $(OUT)/scratch)
	$(if $(FULL),$(PY) -m train.seed_report --study $(OUT)/scratch)

test: venv docs
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(PY) -m pytest -n 2 -q --durations=15 tests

# the documentation site in site/ (mkdocs-material; --strict: a broken link or page fails)
docs: venv
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --quiet

bench: venv
	$(PY) benchmarks/bench_ballistic.py
	$(PY) -m benchmarks.bench_env
	$(PY) -m benchmarks.bench_ppo
	$(PY) benchmarks/bench_exo3d.py

clean:
	rm -rf $(VENV) $(OUT) site
