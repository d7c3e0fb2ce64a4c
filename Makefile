# Erazem: the two user commands are `make run` and `make test`.
SHELL := /bin/bash
.DEFAULT_GOAL := help
ENV := source ./env.sh &&
WORLD ?= default
GUI ?= 0
PYTEST_ARGS ?=

READY := .venv/bin/python catkin_ws/devel/setup.bash

.PHONY: help setup run test test-unit test-integration bench report lint format maps models models-faces models-colours rviz-capture clean

help:
	@echo "make setup         install Debian packages, the venv and build catkin_ws (idempotent)"
	@echo "make run           the final task on WORLD=$(WORLD) (GUI=1 for the PyBullet window)"
	@echo "make test          every test: unit (pytest), then every rostest file (integration)"
	@echo "make bench         every benchmark: tables on stdout, JSON under bench/results/"
	@echo "make report        README results table, docs/results.md and docs/architecture.png from bench/results and the code"
	@echo "make lint          ruff + catkin_lint"
	@echo "make maps          regenerate maps/<world>.pgm/.yaml from worlds/*.yaml"
	@echo "make models        retrain the face embedding CNN, face SVMs and the colour classifier"
	@echo "make rviz-capture  rviz with the project's config under Xvfb, saved as PNG"

setup:
	@bash tools/setup.sh

$(READY):
	@bash tools/setup.sh

run: $(READY)
	@$(ENV) python3 tools/run_final_task.py --world "$(WORLD)" $(if $(filter 1,$(GUI)),--gui,)

test: $(READY)
	@bash tools/setup.sh >/dev/null
	@$(ENV) python3 tools/run_tests.py $(PYTEST_ARGS)

test-unit: $(READY)
	@$(ENV) python3 tools/run_tests.py --only unit $(PYTEST_ARGS)

test-integration: $(READY)
	@$(ENV) python3 tools/run_tests.py --only integration $(PYTEST_ARGS)

bench: $(READY)
	@mkdir -p bench/results
	@set -e; $(ENV) for b in bench/bench_*.py; do echo "== $$b"; python3 "$$b"; done

lint: $(READY)
	@$(ENV) ruff check . && ruff format --check . && catkin_lint -W2 --strict catkin_ws/src --ignore missing_directory

format: $(READY)
	@$(ENV) ruff format . && ruff check --fix .

maps: $(READY)
	@$(ENV) python3 -m erazem_world.make_maps --all

models: models-faces models-colours

models-faces: $(READY)
	@$(ENV) python3 -m face_detector.train --world "$(WORLD)"
	@$(ENV) python3 -m face_detector.train --world "$(WORLD)" --add-member --identities 1200 --steps 3000 --refresh --seed 0

report: $(READY)
	@$(ENV) python3 bench/report.py && python3 tools/draw_architecture.py

models-colours: $(READY)
	@$(ENV) python3 bench/colour_samples.py

rviz-capture: $(READY)
	@$(ENV) python3 tools/rviz_capture.py --world "$(WORLD)"

clean:
	rm -rf catkin_ws/build catkin_ws/devel .setup-stamps .ros .pytest_cache .ruff_cache
