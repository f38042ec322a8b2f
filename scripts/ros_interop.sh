#!/usr/bin/env bash
# Interoperation of socnav-ros's nodes with an independent DDS implementation: Eclipse
# Cyclone DDS (the `cyclonedds` package from PyPI) publishes scan, odometry, goal and
# people with ROS 2's type names and checks the Twist the nodes publish back
# (crates/socnav-ros/tests/interop/cyclone_interop.py). Loopback only.
#
#   scripts/ros_interop.sh            # venv in ${ROS_INTEROP_VENV:-target/ros-interop-venv}
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
venv=${ROS_INTEROP_VENV:-target/ros-interop-venv}
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -c "import cyclonedds" 2>/dev/null || "$venv/bin/pip" install -q "cyclonedds==11.0.1"
(cd crates/socnav-ros && cargo build --locked --bin socnav-ros)  # the dev profile: dependencies at opt-level 2, shared with `cargo test`
target=${CARGO_TARGET_DIR:-crates/socnav-ros/target}
bin="$target/debug/socnav-ros"
case "$bin" in /*) ;; *) bin="$PWD/$bin" ;; esac
domain=${ROS_INTEROP_DOMAIN:-$((100 + $$ % 100))}
"$venv/bin/python" crates/socnav-ros/tests/interop/cyclone_interop.py "$bin" "$PWD" "$domain"
echo "ros_interop: $(( $(date +%s) - start )) s"
