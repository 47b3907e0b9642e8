#!/bin/sh
# SPDX-License-Identifier: MIT
# Compile cost of a consumer's file that runs the default Pipeline<> (tests/consumer/pipeline.cpp;
# SRC=tests/consumer/readme_session.cpp: the README's ScanSession; a relative SRC is taken from
# the checkout's root), as a consumer compiles it: no project flags, -O2. "header-only" links
# asee::asee; "instances" links asee::instances, which adds only -DASEE_USE_INSTANCES
# (include/asee/core/instances.hpp).
# CPU seconds (user + sys, so another job on the machine matters less than for wall time), the
# median of RUNS runs of each, the two alternated. docs/performance.md reports its output.
#   benchmarks/compile_cost.sh [RUNS]    CXX, CXXFLAGS (default -O2), EIGEN_CFLAGS and SRC override
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
runs=${1:-3}
cxx=${CXX:-g++}
flags=${CXXFLAGS:--O2}
eigen=${EIGEN_CFLAGS:-$(pkg-config --cflags eigen3 2>/dev/null || echo -I/usr/include/eigen3)}
src=${SRC:-tests/consumer/pipeline.cpp}
case $src in /*) ;; *) src=$root/$src ;; esac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Appends one run's user + sys CPU seconds to $tmp/$1.
measure() {
  name=$1
  shift
  # shellcheck disable=SC2086  # flags are word lists
  /usr/bin/time -f '%U %S' -o "$tmp/t" "$cxx" -std=c++17 $flags -I"$root/include" $eigen "$@" -c "$src" -o "$tmp/o.o"
  awk '{ printf "%.2f\n", $1 + $2 }' "$tmp/t" >>"$tmp/$name"
}

median() { sort -n "$tmp/$1" | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }

i=0
while [ "$i" -lt "$runs" ]; do
  measure header-only
  measure instances -DASEE_USE_INSTANCES
  i=$((i + 1))
done
before=$(median header-only)
after=$(median instances)
echo "$($cxx --version | head -n 1), $flags, ${src#"$root"/}, CPU s (user + sys), median of $runs:"
echo "  header-only (asee::asee):     $before s   runs: $(tr '\n' ' ' <"$tmp/header-only")"
echo "  asee::instances:              $after s   runs: $(tr '\n' ' ' <"$tmp/instances")"
awk -v b="$before" -v a="$after" 'BEGIN { printf "  ratio: %.2f\n", a / b }'
