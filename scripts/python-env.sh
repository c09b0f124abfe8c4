#!/usr/bin/env bash
# Creates .venv (once) and installs the visual_servoing package from this checkout with its test and plot
# dependencies and the user guide's (Sphinx, myst-parser). Idempotent: re-running rebuilds the wheel from the
# current sources.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q "maturin>=1.9.4,<2" numpy pytest matplotlib mypy tqdm
# The user guide (docs/guide): Sphinx with Markdown sources.
.venv/bin/python -m pip install -q sphinx myst-parser
# The same build `pip install .` does, without its isolated copy of maturin.
.venv/bin/python -m pip install -q --no-build-isolation .
