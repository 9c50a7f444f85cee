#!/usr/bin/env bash
# Coverage-guided fuzzing of the configuration reader, the table reader and every model update
# (fuzz/, issue 13) with libFuzzer: a clang build of every layer with ASan and UBSan, then each
# target for SECONDS (default 600) on a copy of its corpus. A finding stops its target and
# leaves the input as crash-* in the target's folder under $out; replay it with
# `build/bin/fuzz_NAME FILE` of the normal build. Needs clang (Debian package clang).
#   scripts/fuzz.sh [seconds per target] [build folder, default build-fuzz]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
build=${2:-build-fuzz}
out=${OUT:-$build/runs}
CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHEARBAND_FUZZ=ON \
  -DSHEARBAND_BENCHMARKS=OFF
cmake --build "$build" -j "$(nproc)" --target fuzz_config_loader fuzz_table_loader \
  fuzz_model_update
bin=$(cd "$build" && pwd)/bin
run() {
  local name=$1
  shift
  mkdir -p "$out/$name/corpus"
  for seed in "$@"; do cp -r "$seed"/. "$out/$name/corpus/"; done
  (cd "$out/$name" && "$bin/fuzz_$name" -max_total_time="$seconds" -timeout=10 corpus) \
    2>&1 | tail -n 5
}
run config_loader examples/drive fuzz/corpus/config
run table_loader fuzz/corpus/table
run model_update fuzz/corpus/model_update
