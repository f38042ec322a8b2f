#!/usr/bin/env bash
# Fuzzes every socnav parser and loader for a fixed time (not run in CI; run it before
# stopping work on a parser). Usage: scripts/fuzz.sh [SECONDS_PER_TARGET] (default 60).
# Findings go to fuzz-findings/<target>/{crash,hang,abort}-<hash> with a .txt description;
# replay one with:
#   target/release/socnav-fuzz --replay fuzz-findings/<target>/crash-<hash> --target <target>
# Each target runs in its own process, so an abort (stack overflow, out of memory) in one
# is kept as abort-<hash> and the others still run. Exit status 1 when anything was found.
set -u
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET="${1:-60}"
OUT="${FUZZ_OUT:-fuzz-findings}"
SEED="${FUZZ_SEED:-$(date +%s)}"
cargo build --release -p socnav-fuzz --bin socnav-fuzz || exit 2
BIN=target/release/socnav-fuzz
mkdir -p "$OUT"
status=0
summary="$OUT/summary.txt"
: > "$summary"
echo "fuzzing every target for ${SECONDS_PER_TARGET} s, seed ${SEED}, findings in ${OUT}/"
for t in $("$BIN" --list | awk '{print $1}'); do
    log="$OUT/.$t.log"
    err="$OUT/.$t.err"
    "$BIN" --target "$t" --seconds "$SECONDS_PER_TARGET" --seed "$SEED" --out "$OUT" >"$log" 2>"$err"
    rc=$?
    # The table row (and any distinct-location lines) of this target.
    sed -n '2,$p' "$log" | grep -v 'finding(s) under' >> "$summary"
    cat "$err"
    if grep -q '^stopping: a hung input' "$err"; then
        echo "$t  HANG (run stopped) -- see $OUT/$t/hang-*.txt" >> "$summary"
        rm -f "$OUT/$t/.current"
    fi
    if [ "$rc" -ne 0 ]; then
        status=1
        cur="$OUT/$t/.current"
        if [ "$rc" -ne 1 ] && [ -f "$cur" ]; then
            h=$(sha256sum "$cur" | cut -c1-16)
            mv "$cur" "$OUT/$t/abort-$h"
            echo "$t: process died with status $rc (abort: stack overflow / out of memory?) on this input [$(wc -c <"$OUT/$t/abort-$h") bytes]" > "$OUT/$t/abort-$h.txt"
            echo "ABORT $t: status $rc -> $OUT/$t/abort-$h"
            echo "$t  ABORT status $rc -> $OUT/$t/abort-$h" >> "$summary"
        fi
    fi
    rm -f "$log" "$err"
done
echo
printf "%-30s %9s %8s %9s %7s %5s %9s %8s\n" target inputs ok err crashes hangs inputs/s distinct
cat "$summary"
if [ "$status" -ne 0 ]; then
    echo "findings under $OUT/ (replay with $BIN --replay FILE --target NAME)"
fi
exit "$status"
