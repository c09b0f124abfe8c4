#!/usr/bin/env bash
# Runs every check and test of the project (what CI runs): formatting, clippy, the Rust tests, the no_std
# build of vs-core, and, once the Python package exists, its wheel, pytest and the user guide (docs/guide).
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n==> %s\n' "$*"; }

step "cargo fmt --check"
cargo fmt --all -- --check
step "cargo clippy -D warnings"
cargo clippy --workspace --all-targets -- -D warnings
step "cargo doc -D warnings"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --workspace
step "vs-core no_std build"
cargo build -p vs-core --no-default-features
cargo build -p vs-core --no-default-features --features serde
step "cargo test --workspace"
cargo test --workspace
if [ -f pyproject.toml ]; then
  step "Python package: build, install, pytest"
  ./scripts/python-env.sh
  .venv/bin/python -m pytest -q tests/python
  step "user guide (Sphinx, warnings as errors)"
  .venv/bin/python -m sphinx -W --keep-going -b html docs/guide target/guide
fi
