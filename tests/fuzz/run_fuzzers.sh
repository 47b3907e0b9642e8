#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds the libFuzzer targets with clang-14 in a separate build directory and runs each for a
# bounded time on a copy of its seed corpus (the repository is never modified). Exit 1 when
# any target finds a crash, a leak, a timeout or an out-of-memory input.
#
# Environment:
#   ASEE_FUZZ_SECONDS    fuzzing time per target [s] (default 60)
#   ASEE_FUZZ_BUILD_DIR  build directory (default <source>/build/fuzz)
#   ASEE_FUZZ_JOBS       build jobs (default 1: the cores are shared)
#   ASEE_FUZZ_TARGETS    space-separated subset of targets (default: all three)
#   CXX_FUZZ             compiler (default clang++-14)
set -u
src="$(cd "$(dirname "$0")/../.." && pwd)"
build="${ASEE_FUZZ_BUILD_DIR:-$src/build/fuzz}"
secs="${ASEE_FUZZ_SECONDS:-60}"
jobs="${ASEE_FUZZ_JOBS:-1}"
targets="${ASEE_FUZZ_TARGETS:-fuzz_perception fuzz_control fuzz_readers}"
cxx="${CXX_FUZZ:-clang++-14}"

if ! command -v "$cxx" > /dev/null 2>&1; then
  echo "fuzz: $cxx not found (apt-get install clang-14 libclang-rt-14-dev)" >&2
  exit 1
fi

echo "fuzz: building $targets with $cxx in $build"
# -O1, as OSS-Fuzz builds: a third of -O2's compile time under the sanitizers, and the
# instrumentation, not the optimizer, decides what a fuzzer finds.
if ! CXX="$cxx" cmake -S "$src" -B "$build" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -DNDEBUG" \
    -DASEE_BUILD_FUZZERS=ON -DASEE_BUILD_TESTS=OFF -DASEE_BUILD_EXAMPLES=OFF -DASEE_BUILD_BENCHMARKS=OFF \
    -DCMAKE_DISABLE_FIND_PACKAGE_PCL=ON > "$build.configure.log" 2>&1; then
  cat "$build.configure.log" >&2
  echo "fuzz: configure failed" >&2
  exit 1
fi
# shellcheck disable=SC2086
if ! cmake --build "$build" -j "$jobs" --target $targets; then
  echo "fuzz: build failed" >&2
  exit 1
fi

# Leak detection on; UBSan findings abort (the targets are built with -fno-sanitize-recover).
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:allocator_may_return_null=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

passed=0
failed=0
for t in $targets; do
  work="$build/run/$t"
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/artifacts"
  if [ -d "$src/tests/fuzz/corpus/$t" ]; then cp -R "$src/tests/fuzz/corpus/$t/." "$work/corpus/"; fi
  log="$work/fuzz.log"
  start=$(date +%s)
  "$build/tests/fuzz/$t" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$work/artifacts/" "$work/corpus" > "$log" 2>&1
  rc=$?
  took=$(( $(date +%s) - start ))
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -n 1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 | grep -o '[0-9]*')
  artifacts=$(find "$work/artifacts" -type f | head -n 5)
  if [ "$rc" -eq 0 ] && [ -z "$artifacts" ]; then
    passed=$((passed + 1))
    echo "fuzz: $t passed: ${runs:-?} runs in ${took} s, coverage ${cov:-?} edges, corpus $(ls "$work/corpus" | wc -l) inputs"
  else
    failed=$((failed + 1))
    echo "fuzz: $t FAILED (exit $rc after ${took} s); last lines of $log:"
    tail -n 40 "$log" | sed 's/^/  | /'
    for a in $artifacts; do echo "fuzz: $t reproducer: $a (rerun: $build/tests/fuzz/$t $a)"; done
  fi
done
echo "fuzz: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
