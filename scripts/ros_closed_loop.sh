#!/usr/bin/env bash
# The acceptance run: `socnav-ros sim` + a node as separate processes over DDS on the
# loopback interface, 100 episodes each, against the in-process run of the same episodes
# (and socnav's own evaluations of them):
#   goal seeking: models/goal-dqn.safetensors on maps/cluttered.toml, seeds 0..99
#   crowd: SARL (models/sarl.safetensors), 5 humans, CrowdNav test cases 0..99
# Records go to ${OUT:-target/ros-closed-loop}; the commands of every episode are
# compared, and the script fails on any difference.
set -euo pipefail
cd "$(dirname "$0")/.."
episodes=${EPISODES:-100}
out=${OUT:-target/ros-closed-loop}
mkdir -p "$out"
(cd crates/socnav-ros && cargo build --locked --bin socnav-ros)  # the dev profile: dependencies at opt-level 2, shared with `cargo test`
target=${CARGO_TARGET_DIR:-crates/socnav-ros/target}
bin="$target/debug/socnav-ros"
domain=$((150 + $$ % 50))
sed "s/^domain_id = 0/domain_id = $domain/" crates/socnav-ros/configs/sim.toml > "$out/node.toml"
cfg="$out/node.toml"

run() { # name, node args..., --, world args...
    local name=$1; shift
    local node=() world=()
    while [ "$1" != -- ]; do node+=("$1"); shift; done; shift
    world=("$@")
    local t0; t0=$(date +%s)
    "$bin" "${node[@]}" --config "$cfg" 2> "$out/$name-node.err" &
    local pid=$!
    "$bin" sim "${world[@]}" --episodes "$episodes" --config "$cfg" --output "$out/$name-dds.jsonl" > "$out/$name-dds.json"
    kill -TERM $pid; wait $pid
    local t1; t1=$(date +%s)
    echo "$name over DDS ($((t1 - t0)) s): $(cat "$out/$name-dds.json")"
}

run goal goal --model models/goal-dqn.safetensors --map maps/cluttered.toml -- --map maps/cluttered.toml --seed 0
t0=$(date +%s)
"$bin" eval --policy dqn --model models/goal-dqn.safetensors --map maps/cluttered.toml --seed 0 \
    --episodes "$episodes" --config "$cfg" --output "$out/goal-inproc.jsonl" > "$out/goal-inproc.json"
echo "goal in process ($(( $(date +%s) - t0 )) s): $(cat "$out/goal-inproc.json")"

run crowd crowd --policy sarl --model models/sarl.safetensors -- --humans 5 --seed 0
t0=$(date +%s)
"$bin" eval --policy sarl --model models/sarl.safetensors --humans 5 --seed 0 \
    --episodes "$episodes" --config "$cfg" --output "$out/crowd-inproc.jsonl" > "$out/crowd-inproc.json"
echo "crowd in process ($(( $(date +%s) - t0 )) s): $(cat "$out/crowd-inproc.json")"

for name in goal crowd; do
    if cmp -s "$out/$name-dds.jsonl" "$out/$name-inproc.jsonl"; then
        echo "$name: DDS and in-process records identical (outcomes and every command, $episodes episodes)"
    else
        echo "$name: DDS and in-process records DIFFER"; exit 1
    fi
done
