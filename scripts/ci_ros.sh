#!/usr/bin/env bash
# Builds and tests the ROS 2 nodes (crates/socnav-ros, a workspace of its own so that the
# DDS stack stays out of the main `cargo test --workspace`), then the Cyclone DDS
# interoperation test unless ROS_CI_SKIP_INTEROP=1. Prints how long each part took.
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$(date +%s)
(cd crates/socnav-ros && cargo test --locked)
t1=$(date +%s)
echo "ci_ros: cargo test $((t1 - t0)) s"
if [ "${ROS_CI_SKIP_INTEROP:-0}" != 1 ]; then
    bash scripts/ros_interop.sh
fi
t2=$(date +%s)
echo "ci_ros: interop $((t2 - t1)) s, total $((t2 - t0)) s"
