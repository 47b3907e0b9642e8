#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# ros.integration_roscore*: a real roscore on a free loopback port, both nodes started by
# roslaunch from launch/asee.launch, then asee_ros_test_driver with a bounded timeout.
# Everything started here is stopped on exit (trap), whatever the outcome.
# Usage: run_integration_test.sh <roscore> <roslaunch> <build dir with the nodes> <driver> [robot [path]]
# (robot: panda, fr3 or iiwa14, told to both the node and the driver; path: cartesian or joint).
# The session's freshness bounds are set for ROS on a loaded 2-core machine: the driver publishes
# joint_states and the wrench at 500 Hz, but a process may wait tens of milliseconds for a core.
# q_timeout 50 ms and force_timeout 50 ms (25 periods), force_lost 0.3 s; q_frozen_motion 0.02 rad
# (a scan's joints at <= 0.3 rad/s over a 67 ms stall). The stale-q check holds against 50 ms.
set -u
ROSCORE=$1 ROSLAUNCH=$2 NODE_DIR=$3 DRIVER=$4 ROBOT=${5:-panda} CMD_PATH=${6:-cartesian}
Q_TIMEOUT=0.05

WORK=$(mktemp -d "${TMPDIR:-/tmp}/asee_ros_test.XXXXXX")
pids=()
cleanup() {
  for pid in "${pids[@]}"; do
    kill -INT -- "-$pid" 2>/dev/null || kill -INT "$pid" 2>/dev/null  # roslaunch stops its children on SIGINT
  done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL -- "-$pid" 2>/dev/null || kill -KILL "$pid" 2>/dev/null
  done
  rm -rf "$WORK"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# A free TCP port on 127.0.0.1 (bind to port 0, read it back).
PORT=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
export ROS_MASTER_URI=http://127.0.0.1:$PORT ROS_IP=127.0.0.1 ROS_HOSTNAME=127.0.0.1
export ROS_HOME=$WORK/ros_home ROS_LOG_DIR=$WORK/log
export ROS_PACKAGE_PATH=$NODE_DIR${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}
echo "ros test: ROS_MASTER_URI=$ROS_MASTER_URI, work dir $WORK"

setsid "$ROSCORE" -p "$PORT" >"$WORK/roscore.log" 2>&1 &
pids+=($!)
up=0
for _ in $(seq 150); do  # up to 15 s
  if python3 -c "import sys, xmlrpc.client as x; sys.exit(0 if x.ServerProxy('$ROS_MASTER_URI').getPid('/t')[0] == 1 else 1)" 2>/dev/null; then
    up=1; break
  fi
  sleep 0.1
done
if [ $up -ne 1 ]; then echo "ros test: roscore did not answer on $ROS_MASTER_URI"; cat "$WORK/roscore.log"; exit 1; fi
echo "ros test: roscore up"

setsid "$ROSLAUNCH" --wait "$NODE_DIR/launch/asee.launch" robot:="$ROBOT" path:="$CMD_PATH" q_timeout:=$Q_TIMEOUT \
  q_frozen_motion:=0.02 force_timeout:=0.05 force_lost:=0.3 >"$WORK/launch.log" 2>&1 &
pids+=($!)

timeout -s INT 120 "$DRIVER" _timeout:=90.0 _robot:="$ROBOT" _q_timeout:=$Q_TIMEOUT
rc=$?
if [ $rc -ne 0 ]; then
  echo "ros test: driver exit $rc; roslaunch output:"
  cat "$WORK/launch.log"
fi
exit $rc
