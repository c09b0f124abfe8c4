#!/usr/bin/env bash
# Times ViSP 3.5's 4-point IBVS step (shared/reference/visp/bench) and ours in one run, and prints the ratios.
# Needs `apt-get install -y libvisp-dev cmake g++` and the shared/ folder beside the repo.
set -euo pipefail
cd "$(dirname "$0")/.."
bench_src=${VISP_BENCH_SRC:-../shared/reference/visp/bench}
build=${VISP_BENCH_BUILD:-target/visp-bench}
cmake -S "$bench_src" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 >/dev/null
echo "== ViSP 3.5 (vpServo, 4 points)"
"$build/bench_ibvs" 100000 5 | tee target/visp-bench.txt
echo "== visual-servoing (criterion medians)"
cargo bench --bench ibvs -- --warm-up-time 1 --measurement-time 3 "ibvs 4 points" 2>/dev/null \
  | grep -E "^ibvs 4 points|time:" | paste - - | tee target/ours-bench.txt
