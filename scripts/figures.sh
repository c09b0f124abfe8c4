#!/usr/bin/env bash
# The main job: builds and installs the visual_servoing package into .venv (scripts/python-env.sh), then
# reproduces the chapter's simulations of the 4-point square (scenario A) as PNGs and summary.csv.
# Usage: ./scripts/figures.sh [OUT_DIR]   (default: figures)
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/python-env.sh
exec .venv/bin/python -m visual_servoing.figures --out "${1:-figures}"
