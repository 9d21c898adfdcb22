# Two commands: `make reproduce` (the main job) and `make test`. Both create .venv first.
PY := .venv/bin/python
OUT ?= results

.PHONY: venv reproduce test bench clean

venv: .venv/.installed

.venv/.installed: pyproject.toml
	python3 -m venv .venv
	$(PY) -m pip install --quiet --upgrade pip==25.3
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

reproduce: venv
	$(PY) -m baselines.ballistic sweep --out $(OUT)/sweep
	$(PY) -m baselines.ballistic sensitivity --out $(OUT)/sensitivity

test: venv
	$(PY) -m pytest -n 2 -q tests

bench: venv
	$(PY) benchmarks/bench_ballistic.py
	$(PY) benchmarks/bench_env.py

clean:
	rm -rf .venv $(OUT)
