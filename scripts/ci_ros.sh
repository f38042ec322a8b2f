#!/usr/bin/env bash
# Builds and tests the ROS 2 nodes (crates/socnav-ros, a workspace of its own so that the
# DDS stack stays out of the main `cargo test --workspace`): format check, the crate's
# tests (closed loops over DDS on 127.0.0.1 included), then the Cyclone DDS interoperation
# test (scripts/ros_interop.sh) unless ROS_CI_SKIP_INTEROP=1; clippy too with
# ROS_CI_CLIPPY=1 (a second, check-mode pass over the dependencies). Prints the time of
# each part. CARGO_TARGET_DIR is honoured (default crates/socnav-ros/target).
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$(date +%s)
(cd crates/socnav-ros && cargo fmt -- --check)
if [ "${ROS_CI_CLIPPY:-0}" = 1 ]; then
    (cd crates/socnav-ros && cargo clippy --all-targets --locked -- -D warnings)
fi
(cd crates/socnav-ros && cargo test --locked)
t1=$(date +%s)
echo "ci_ros: format + cargo test $((t1 - t0)) s"
if [ "${ROS_CI_SKIP_INTEROP:-0}" != 1 ]; then
    bash scripts/ros_interop.sh
fi
t2=$(date +%s)
echo "ci_ros: interop $((t2 - t1)) s, total $((t2 - t0)) s"
