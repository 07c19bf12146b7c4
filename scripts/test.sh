#!/usr/bin/env bash
# The whole test suite: install what is missing, build, run every test, then build a second tree
# with AddressSanitizer + UndefinedBehaviorSanitizer and run every test again. Any failure or
# sanitizer report fails the script.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$ROOT/scripts/common.sh"
JOBS=${ELLA_JOBS:-2}

bash "$ROOT/scripts/setup-deps.sh"

start=$(date +%s)
mkdir -p "$ROOT/build"
build_tree "$ROOT/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo
echo "== build: $(( $(date +%s) - start )) s"
t=$(date +%s)
(cd "$ROOT/build" && ctest --output-on-failure -j "$JOBS")
echo "== tests: $(( $(date +%s) - t )) s"

t=$(date +%s)
mkdir -p "$ROOT/build-asan"
build_tree "$ROOT/build-asan" -DCMAKE_BUILD_TYPE=Debug -DELLA_SANITIZE=ON \
  -DCMAKE_CXX_FLAGS_DEBUG="-g -O1"
echo "== sanitizer build: $(( $(date +%s) - t )) s"
t=$(date +%s)
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
(cd "$ROOT/build-asan" && ctest --output-on-failure -j "$JOBS")
echo "== sanitizer tests: $(( $(date +%s) - t )) s"
echo "== all done in $(( $(date +%s) - start )) s"
