#!/usr/bin/env bash
# The browser tests (docs/viewer.md), as CI runs them after `cargo test --workspace`:
#
# 1. Chromium: Debian's `chromium` package, installed with apt-get when it is missing
#    (as root, or through passwordless sudo). Neither available, or the install fails:
#    the script fails, saying so; it never skips a test.
# 2. A throwaway venv with websocket-client (the web-game test's DevTools client).
# 3. The viewer pages: `SOCNAV_VIEW_OUT=DIR cargo test --workspace --test view` (socnav-view's
#    test binary, as `cargo test --workspace` built it: the same feature set, so nothing is
#    rebuilt) writes a crowd page (SARL, with its 81 action values) and a goal-seeking page
#    (the expert on the cluttered map) with their logs.
# 4. scripts/view_browser_test.py on both pages, scripts/web_game_browser_test.py on
#    `socnav play --web` (target/debug/socnav, also built by `cargo test --workspace`).
#
# CARGO_TARGET_DIR is honoured (default ./target). Prints the time of each part.
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$(date +%s)
target="${CARGO_TARGET_DIR:-$PWD/target}"

chromium_bin() { command -v chromium || true; }
if [ -z "$(chromium_bin)" ]; then
    echo "ci_browser: chromium is missing; installing Debian's package"
    if [ "$(id -u)" = 0 ]; then
        as_root=()
    elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
        as_root=(sudo -n)
    else
        echo "ci_browser: FAIL: chromium is not installed and this user ($(id -un)) can neither" \
             "install it as root nor through passwordless sudo; install Debian's chromium package" >&2
        exit 1
    fi
    export DEBIAN_FRONTEND=noninteractive
    "${as_root[@]}" apt-get update -qq
    "${as_root[@]}" apt-get install -y -qq --no-install-recommends chromium
fi
chromium="$(chromium_bin)"
if [ -z "$chromium" ]; then
    echo "ci_browser: FAIL: chromium is still not on PATH after the install" >&2
    exit 1
fi
"$chromium" --version
t1=$(date +%s)

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
python3 -m venv "$tmp/venv"
"$tmp/venv/bin/pip" install --quiet --disable-pip-version-check "websocket-client>=1.6,<2"
t2=$(date +%s)

pages="$tmp/pages"
mkdir -p "$pages"
SOCNAV_VIEW_OUT="$pages" cargo test --workspace --locked -q --test view
t3=$(date +%s)

python3 scripts/view_browser_test.py "$pages/view.html" "$pages/episodes.jsonl" \
    --frame 12 --chromium "$chromium"
python3 scripts/view_browser_test.py "$pages/view-goal.html" "$pages/goal-episodes.jsonl" \
    --frame 20 --chromium "$chromium"
"$tmp/venv/bin/python" scripts/web_game_browser_test.py "$target/debug/socnav" --chromium "$chromium"
t4=$(date +%s)
echo "ci_browser: chromium $((t1 - t0)) s, venv $((t2 - t1)) s, pages $((t3 - t2)) s," \
     "browser tests $((t4 - t3)) s, total $((t4 - t0)) s"
