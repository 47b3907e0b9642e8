#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# From a fresh clone to the reference app's results: installs the Debian packages
# (scripts/install_deps.sh), configures the default preset, builds the reference app and runs
# it on the simulated rig. Results (table, CSV logs, PNG figures) go to asee_results/.
# Extra arguments go to the app, e.g. scripts/setup.sh --robot fr3 --path joint.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install_deps.sh
cmake --preset default
cmake --build --preset default --target asee_reference_app
./build/examples/asee_reference_app --out asee_results --json asee_results/summary.json "$@"
