#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The whole test suite, as CI runs it (.ci/run): the `test` workflow (configure, build and test
# everything in build/, g++ 12), then the `asan` workflow (the library's own unit, law and oracle
# tests again under AddressSanitizer + UBSan in build-asan/, built by g++-11 at C++17 and -O1:
# Debian 12's oldest GCC must take the library's headers too, and one build of those tests
# checks both). Prints "phase <name>: <seconds> s" after each; stops at the first that fails,
# with its exit code.
set -euo pipefail
cd "$(dirname "$0")/.."

phase() {
  local name="$1"
  shift
  local start=$SECONDS rc=0
  "$@" || rc=$?
  echo "phase $name: $((SECONDS - start)) s"
  return "$rc"
}

phase test cmake --workflow --preset test
phase asan cmake --workflow --preset asan
