#!/usr/bin/env bash
# A real two-node Ray cluster on this machine's loopback: a head node and a second node
# started as separate processes (`ray start`), each with one CPU, run a 4-trial SARL vs
# SARL_f grid (2 densities x 2 methods, a tiny schedule) through `python -m socnav.ray
# --address`. It prints which node ran which trial, then runs the same grid on a
# single-node Ray and checks that the models and results are identical.
#
# Usage: scripts/ray_multinode.sh [PYTHON] [OUTPUT]
#   PYTHON: a Python with socnav[ray] installed (default: python3)
#   OUTPUT: results directory (default: a temporary one)
# Needs 2 free cores; takes about two minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
py="${1:-python3}"
out="${2:-$(mktemp -d)}"
mkdir -p "$out"
ray="$(dirname "$("$py" -c 'import sys; print(sys.executable)')")/ray"
port=$(( 20000 + RANDOM % 20000 ))
schedule="$PWD/crates/socnav-py/tests/data/tiny-experiment.toml"
# One CPU per node and per trial, so the four trials spread over both nodes (a training
# computes its gradients on batch_parts = 2 threads either way; the results do not depend
# on the CPUs Ray gives it).
grid=(--humans 2,3 --config "$schedule" --test-episodes 20 --cpus-per-trial 1)

cleanup() { "$ray" stop --force >/dev/null 2>&1 || true; }
trap cleanup EXIT
cleanup

echo "== head node on 127.0.0.1:$port (1 CPU), second node (1 CPU)"
"$ray" start --head --node-ip-address 127.0.0.1 --port "$port" --num-cpus 1 \
    --include-dashboard false --disable-usage-stats >/dev/null
"$ray" start --address "127.0.0.1:$port" --node-ip-address 127.0.0.1 --num-cpus 1 \
    --disable-usage-stats >/dev/null
"$py" - "$port" <<'EOF'
import sys, ray
ray.init(address=f"127.0.0.1:{sys.argv[1]}", log_to_driver=False)
alive = [n for n in ray.nodes() if n["Alive"]]
print(f"{len(alive)} nodes:", ", ".join(f"{n['NodeID'][:12]} at {n['NodeManagerAddress']} ({n['Resources'].get('CPU', 0):.0f} CPU)" for n in alive))
assert len(alive) == 2, alive
EOF

echo "== the grid on the two-node cluster"
SECONDS=0
"$py" -m socnav.ray experiment sarl-f --address "127.0.0.1:$port" "${grid[@]}" --output "$out/multi" \
    > "$out/multi.md" 2> "$out/multi.log"
multi_s=$SECONDS
grep -E "^trial " "$out/multi.log"
nodes=$(grep -E "^trial " "$out/multi.log" | awk '{print $4}' | sort -u | wc -l)
echo "trials ran on $nodes distinct node(s) in ${multi_s} s"
cleanup

echo "== the same grid on a single-node Ray (2 CPUs)"
"$py" -m socnav.ray experiment sarl-f --num-cpus 2 "${grid[@]}" --output "$out/single" \
    > "$out/single.md" 2> "$out/single.log"

echo "== identical results"
status=0
for f in "$out"/multi/train/*/model.safetensors "$out"/multi/train/*/reward_model.safetensors; do
    g="$out/single/${f#"$out/multi/"}"
    if cmp -s "$f" "$g"; then echo "same: ${f#"$out/multi/"}"; else echo "DIFFERENT: ${f#"$out/multi/"}"; status=1; fi
done
if cmp -s "$out/multi/results.json" "$out/single/results.json"; then
    echo "same: results.json"
else
    echo "DIFFERENT: results.json"; status=1
fi
[ "$nodes" -ge 2 ] || { echo "the trials did not spread over both nodes"; status=1; }
echo "results in $out"
exit $status
