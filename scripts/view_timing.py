"""How fast a viewer page loads and steps in headless Chromium (Debian's `chromium`),
through the DevTools protocol: loads the page N times and prints, for each load, the time
from navigation start to the first drawn frame (the page's `data-load-ms`), then clicks
"step" 60 times and prints the median and 95th-percentile redraw time of the open panels.
The figures of docs/viewer.md come from it.

Usage: python3 scripts/view_timing.py VIEW.html [--loads N] [--chromium PATH]
Needs `websocket-client` (pip), as scripts/web_game_browser_test.py.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from web_game_browser_test import free_port, open_page, start_chromium  # noqa: E402

STEPS = """(() => {
  const f = document.getElementById('forward'), t = [];
  for (let i = 0; i < 60; i++) { const a = performance.now(); f.click(); t.push(performance.now() - a); }
  t.sort((a, b) => a - b);
  return [t[30], t[57], document.querySelectorAll('.panel').length];
})()"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("view", type=Path)
    ap.add_argument("--loads", type=int, default=2)
    ap.add_argument("--chromium", default="chromium")
    args = ap.parse_args()
    port = free_port()
    browser = start_chromium(args.chromium, port, "1600,1000")
    try:
        page = open_page(port)
        size = args.view.stat().st_size / 1e6
        for k in range(args.loads):
            page.call("Page.navigate", url=f"file://{args.view.resolve()}")
            page.wait("document.body && document.body.dataset.ready === '1'", 120)
            print(f"load {k + 1}: first frame {page.eval('document.body.dataset.loadMs')} ms after navigation start"
                  f" ({size:.1f} MB page)")
        median, p95, panels = page.eval(STEPS)
        print(f"step: {panels} panels redrawn in {median:.1f} ms (median), {p95:.1f} ms (95th percentile)")
    finally:
        browser.terminate()
        browser.wait()
    return 0


if __name__ == "__main__":
    sys.exit(main())
