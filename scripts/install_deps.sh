#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The one list of Debian 12 packages that asee's build and tests need. Installs those that are
# missing with apt-get (through sudo when it is there; as root it is not needed) and skips the
# rest, so a second run does nothing. Called by scripts/setup.sh and .ci/run.
set -euo pipefail

packages=(
  cmake g++ make ninja-build          # the build (the presets use Ninja)
  g++-11                              # builds the asan phase: Debian 12's oldest GCC, and its libasan6
  libeigen3-dev                       # the library's only dependency
  libpcl-dev                          # PCL adapter, PCL oracle tests, the benchmark's PCL chain
  libgtest-dev libgmock-dev           # the tests
  libbenchmark-dev                    # benchmarks/asee_bench
  libopen3d-dev                       # the benchmark's Open3D chain and its agreement test
  libopencv-dev                       # oracle of the hand-eye test (cv::calibrateHandEye)
  python3-matplotlib                  # the reference app's figures
  clang-14 libclang-rt-14-dev         # the libFuzzer targets (ctest fuzz.all)
  libroscpp-dev libmessage-filters-dev libsensor-msgs-dev libgeometry-msgs-dev
  libstd-msgs-dev libdiagnostic-msgs-dev ros-core   # the ROS 1 nodes and their roscore test
  liborocos-kdl-dev                   # the safety sweep's independent arm model (KDL)
  liburdfdom-dev                      # reads libfranka's fr3.urdf for the kinematics check
  libpoco-dev                         # libfranka 0.9.2, built from ../shared/vendor
  nlohmann-json3-dev                  # asee::io: the rig file and the tools' JSON
  libcli11-dev                        # the tools' command lines
)

missing=()
for p in "${packages[@]}"; do
  status="$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)"
  [ "$status" = "install ok installed" ] || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages are installed"
  exit 0
fi

sudo="$(command -v sudo || true)"
if [ "$(id -u)" -ne 0 ] && [ -z "$sudo" ]; then
  echo "install_deps: not root and no sudo; install these as root: ${missing[*]}" >&2
  exit 1
fi
echo "install_deps: installing ${missing[*]}"
$sudo env DEBIAN_FRONTEND=noninteractive apt-get update -qq
$sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
