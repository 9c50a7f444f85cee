#!/usr/bin/env bash
# The whole test suite on an AddressSanitizer + UndefinedBehaviorSanitizer build (issue 13):
# every library, the executable and the tests are built with -fsanitize=address,undefined at -O2,
# and any report (a bad access, a leak, undefined behaviour) fails the test that caused it.
# Too long for CI (a full build and a suite about three times slower: see docs/robustness.md
# for the measured duration); run it before a release and after changing memory handling.
#   scripts/sanitize.sh [build folder, default build-sanitize]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-sanitize}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHEARBAND_SANITIZE=ON \
  -DSHEARBAND_BENCHMARKS=OFF
cmake --build "$build" -j "$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir "$build" -j "$(nproc)" --output-on-failure --timeout 3600
