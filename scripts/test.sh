#!/usr/bin/env bash
# The whole test suite: install what is missing, build, run every test, then build a second tree
# with AddressSanitizer + UndefinedBehaviorSanitizer and run every test again, then build the
# libFuzzer targets with clang (which also checks the lock annotations) and run each for a
# bounded number of inputs. Any failure, sanitizer report or lock-analysis error fails the
# script.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$ROOT/scripts/common.sh"
JOBS=${ELLA_JOBS:-2}

bash "$ROOT/scripts/setup-deps.sh"

start=$(date +%s)
mkdir -p "$ROOT/build"
build_tree "$ROOT/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG"
echo "== build: $(( $(date +%s) - start )) s"
t=$(date +%s)
(cd "$ROOT/build" && ctest --output-on-failure -j "$JOBS")
echo "== tests: $(( $(date +%s) - t )) s"

t=$(date +%s)
mkdir -p "$ROOT/build-asan"
build_tree "$ROOT/build-asan" -DCMAKE_BUILD_TYPE=Debug -DELLA_SANITIZE=ON \
  -DCMAKE_CXX_FLAGS_DEBUG="-g1 -O1"
echo "== sanitizer build: $(( $(date +%s) - t )) s"
t=$(date +%s)
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
(cd "$ROOT/build-asan" && ctest --output-on-failure -j "$JOBS")
echo "== sanitizer tests: $(( $(date +%s) - t )) s"

# Fuzz smoke runs: the libFuzzer targets (clang-14, ASan + UBSan) for a bounded number of
# inputs each; a crash or sanitizer report fails the script. The same clang build compiles the
# engine and the server with -Wthread-safety -Werror=thread-safety: a read of data guarded by
# an absl::Mutex without holding it fails here (memory_engine/README.md, "Locks").
t=$(date +%s)
mkdir -p "$ROOT/build-fuzz"
cmake -S "$ROOT" -B "$ROOT/build-fuzz" -DCMAKE_CXX_COMPILER=clang++-14 -DELLA_FUZZ=ON -DCMAKE_UNITY_BUILD=ON \
  -DELLA_BUILD_TESTS=OFF -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1" \
  > "$ROOT/build-fuzz/configure.log" 2>&1 || { cat "$ROOT/build-fuzz/configure.log"; exit 1; }
cmake --build "$ROOT/build-fuzz" -j "$JOBS" --target request_fuzzer image_fuzzer
echo "== fuzz build: $(( $(date +%s) - t )) s"
t=$(date +%s)
for target in request_fuzzer image_fuzzer; do
  "$ROOT/build-fuzz/fuzz/$target" -runs=20000 -seed=1 2>&1 | tail -n 2
done
echo "== fuzz smoke runs: $(( $(date +%s) - t )) s"
echo "== all done in $(( $(date +%s) - start )) s"
