#!/usr/bin/env bash
# Mutation check of vs-core's hot modules (outside CI: a full run takes hours on 2 cores). Installs
# cargo-mutants if needed and runs one shard (default 0/3) of the mutants of the point feature, the gain,
# the stack and the velocity limits, with vs-core's tests, one job at a time:
#   ./scripts/mutants.sh [SHARD] [OUT]      e.g. ./scripts/mutants.sh 1/3 /tmp/mutants
# Survivors are listed in OUT/mutants.out/missed.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo-mutants > /dev/null || cargo install cargo-mutants --locked
SHARD=${1:-0/3}
OUT=${2:-target/mutants}
cargo mutants -p vs-core \
  --file crates/vs-core/src/features/point.rs --file crates/vs-core/src/gain.rs \
  --file crates/vs-core/src/stack.rs --file crates/vs-core/src/limits.rs \
  --shard "$SHARD" -j 1 --timeout 120 --output "$OUT"
