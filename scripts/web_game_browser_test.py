"""The web demonstrations game in a real browser: starts `socnav play --web` on 127.0.0.1,
opens its page in headless Chromium, sends key presses through the DevTools protocol
(`Input.dispatchKeyEvent`, the browser's own input path), waits until the episode ends,
and checks the demonstration file the server wrote: the terminal game's format, the
frames of one finished episode, driven at the speed the keys set.

Usage: python3 scripts/web_game_browser_test.py SOCNAV_BINARY [--chromium PATH] [--screenshot PNG]
Needs `websocket-client` (pip). Exit status 0 when every check holds.
"""

from __future__ import annotations

import argparse
import base64
import json
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import websocket  # websocket-client

ROOT = Path(__file__).resolve().parent.parent
KEYS = {"ArrowUp": 38, "ArrowDown": 40, "ArrowLeft": 37, "ArrowRight": 39}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Page:
    """A minimal DevTools-protocol client for one page."""

    def __init__(self, ws_url: str):
        self.ws = websocket.create_connection(ws_url, timeout=30)
        self.n = 0

    def call(self, method: str, **params):
        self.n += 1
        self.ws.send(json.dumps({"id": self.n, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == self.n:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})

    def eval(self, expr: str):
        return self.call("Runtime.evaluate", expression=expr, returnByValue=True)["result"].get("value")

    def wait(self, expr: str, timeout: float = 60.0):
        end = time.time() + timeout
        while time.time() < end:
            if self.eval(expr):
                return True
            time.sleep(0.05)
        raise TimeoutError(expr)

    def press(self, key: str):
        code = KEYS.get(key, 0)
        for kind in ("rawKeyDown", "keyUp"):
            self.call("Input.dispatchKeyEvent", type=kind, key=key, code=key, windowsVirtualKeyCode=code,
                      nativeVirtualKeyCode=code)


def start_chromium(exe: str, port: int, window: str) -> subprocess.Popen:
    """Headless Chromium with its DevTools on 127.0.0.1:`port`."""
    return subprocess.Popen([exe, "--headless", "--no-sandbox", "--disable-gpu",
                             f"--remote-debugging-port={port}", "--remote-debugging-address=127.0.0.1",
                             f"--window-size={window}", "about:blank"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def open_page(port: int) -> Page:
    """The first page of the Chromium whose DevTools listen on `port`, once they are up,
    with page events enabled."""
    for _ in range(100):
        try:
            targets = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=2))
            target = next(t for t in targets if t["type"] == "page")
            break
        except Exception:
            time.sleep(0.2)
    else:
        raise SystemExit("chromium's DevTools did not come up")
    page = Page(target["webSocketDebuggerUrl"])
    page.call("Page.enable")
    return page


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("socnav", type=Path)
    ap.add_argument("--chromium", default="chromium")
    ap.add_argument("--screenshot", type=Path)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp())
    demos = tmp / "demos.jsonl"
    port, devtools = free_port(), free_port()
    server = subprocess.Popen([str(args.socnav), "play", "--web", "--port", str(port), "--map",
                               str(ROOT / "maps" / "open.toml"), "--episodes", "1", "--frame-ms", "25",
                               "--output", str(demos)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    browser = start_chromium(args.chromium, devtools, "1000,780")
    checks = []
    try:
        p = open_page(devtools)
        for _ in range(100):  # the server may still be starting
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{port}/frame", timeout=2)
                break
            except Exception:
                time.sleep(0.1)
        p.call("Page.navigate", url=f"http://127.0.0.1:{port}/")
        p.wait("document.body && document.body.dataset.ready === '1'")
        p.call("Page.bringToFront")
        p.call("Emulation.setFocusEmulationEnabled", enabled=True)
        for _ in range(4):  # four presses: 1 m/s
            p.press("ArrowUp")
            time.sleep(0.06)
        try:
            p.wait("document.querySelector('#status').textContent.includes('v 1.00')", 10)
        except TimeoutError:
            raise SystemExit("the key presses did not reach the game: " + str(p.eval("document.querySelector('#status').textContent")))
        p.press("ArrowLeft")
        if args.screenshot:
            time.sleep(0.3)
            shot = p.call("Page.captureScreenshot", format="png")["data"]
            args.screenshot.write_bytes(base64.b64decode(shot))
        p.wait("document.body.dataset.finished === 'true'", 90)
        server.wait(timeout=30)
        checks.append(("the server ended with the session", server.returncode == 0))
        lines = [json.loads(x) for x in demos.read_text().splitlines() if x.strip()]
        header, frames = lines[0], lines[1:]
        checks.append(("the file has the demonstration header (source human)", header.get("source") == "human"))
        checks.append(("it holds one episode's frames", len(frames) > 5 and {f["episode"] for f in frames} == {0}))
        checks.append(("the key presses drove it at 1 m/s", max(f["v"] for f in frames) == 1.0))
        checks.append(("a left key turned it", any(f["omega"] > 0 for f in frames)))
        checks.append(("the last frame ends the episode", frames[-1]["outcome"] != "running"))
        print(f"{len(frames)} frames, outcome {frames[-1]['outcome']}")
    finally:
        browser.kill()
        if server.poll() is None:
            server.kill()
    ok = True
    for name, good in checks:
        print(("ok   " if good else "FAIL ") + name)
        ok &= bool(good)
    print(f"{sum(g for _, g in checks)}/{len(checks)} checks hold")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
