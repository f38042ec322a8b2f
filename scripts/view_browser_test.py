"""The episode viewer in a real browser: headless Chromium (Debian's `chromium`) opens the
viewer page at a given frame (`view.html#frame=K`), and the test checks

1. the panel: the DOM Chromium dumps after the script ran shows, for that frame, the step's
   values exactly as the log has them: for a crowd episode the reward, reward vector,
   value, attention and chosen action; for a goal-seeking episode the command (v, omega),
   the reward and every sensor's reading;
2. the canvas: a screenshot's pixel at the robot's position (which the page writes into
   the canvas's data attributes) has the robot's colour.

Usage: python3 scripts/view_browser_test.py VIEW.html EPISODES.jsonl [--frame K] [--chromium PATH]
(the page must show the log's episodes, its first panel the first one; `cargo test -p
socnav-view` with SOCNAV_VIEW_OUT=DIR writes two such pairs: view.html with episodes.jsonl
(crowd) and view-goal.html with goal-episodes.jsonl). Exit status 0 when every check
holds.
"""

from __future__ import annotations

import argparse
import json
import re
import struct
import subprocess
import sys
import tempfile
import zlib
from pathlib import Path

ROBOT_RGB = (240, 180, 0)


def chromium(exe: str, url: str, *extra: str) -> str:
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--window-size=1600,1000",
           "--virtual-time-budget=5000", *extra, url]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    if out.returncode != 0:
        raise SystemExit(f"chromium failed ({out.returncode}): {out.stderr[-2000:]}")
    return out.stdout


def png_pixels(path: Path):
    """Decodes an 8-bit RGB(A) PNG: (width, height, channels, rows of bytes)."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, color = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and color in (2, 6), (depth, color)
            channels = 3 if color == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride, rows, prev = zlib.decompress(idat), width * channels, [], bytearray(width * channels)
    for y in range(height):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b, c = prev[i], prev[i - channels] if i >= channels else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return width, height, channels, rows


def field(dom: str, name: str) -> str:
    m = re.search(rf'data-field="{re.escape(name)}">([^<]*)<', dom)
    if not m:
        raise AssertionError(f"no {name} in the panel")
    return m.group(1)


def crowd_checks(dom: str, step: dict) -> list:
    """The crowd panel's values at the step: reward, reward vector, value, attention, chosen action."""
    checks = [("reward", abs(float(field(dom, "reward")) - step["reward"]) < 5e-5)]
    for name, v in step["reward_vector"].items():
        checks.append((f"reward vector {name}", abs(float(field(dom, f"rv.{name}")) - v) < 5e-5))
    info = step.get("policy_info") or {}
    if "value" in info:
        checks.append(("value", abs(float(field(dom, "value")) - info["value"]) < 5e-5))
    for i, w in enumerate(info.get("attention") or []):
        checks.append((f"attention on human {i}", abs(float(field(dom, f"attention.{i}")) - w) < 5e-4))
    q = info.get("action_values")
    if q:
        chosen = re.search(r'class="panel"[^>]*data-chosen="(-?\d+)"|data-chosen="(-?\d+)"[^>]*class="panel"', dom)
        shown = int(next(g for g in chosen.groups() if g is not None)) if chosen else None
        checks.append(("the chosen action is the best of the 81 values", shown == q.index(max(q))))
    return checks


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("view", type=Path)
    ap.add_argument("log", type=Path)
    ap.add_argument("--frame", type=int, default=12)
    ap.add_argument("--chromium", default="chromium")
    args = ap.parse_args()
    page = args.view.resolve()
    first = json.loads(re.search(r'id="episodes">(.*?)</script>', page.read_text(), re.S).group(1))[0]
    kind = first.get("kind", "crowd")
    key = (lambda r: r["episode"]) if kind == "goal" else (lambda r: r["case"]["case"])
    logs = {key(rec): rec for rec in (json.loads(line) for line in args.log.read_text().splitlines() if line.strip())}
    ident = key(first["log"])
    log = logs[ident]
    k = args.frame
    step = log["steps"][k]
    url = f"file://{page}#frame={k}"
    checks = []

    dom = chromium(args.chromium, url, "--dump-dom")
    frame = re.search(r'<body[^>]*data-frame="(\d+)"', dom)
    checks.append(("the page opened at the frame", frame is not None and int(frame.group(1)) == k))
    if kind == "goal":
        checks.append(("a goal panel", 'data-kind="goal"' in dom))
        checks.append((f"command v = {step['command'][0]:.3f}", abs(float(field(dom, "command.v")) - step["command"][0]) < 5e-4))
        checks.append((f"command omega = {step['command'][1]:.3f}", abs(float(field(dom, "command.omega")) - step["command"][1]) < 5e-4))
        checks.append(("reward", abs(float(field(dom, "reward")) - step["reward"]) < 5e-5))
        for i, r in enumerate(log["frames"][k]["readings"]):
            checks.append((f"sensor {i} reading", abs(float(field(dom, f"reading.{i}")) - r) < 5e-4))
    else:
        checks += crowd_checks(dom, step)

    px = re.search(r'data-robot-page-x="([\d.]+)"\s+data-robot-page-y="([\d.]+)"', dom)
    with tempfile.TemporaryDirectory() as tmp:
        shot = Path(tmp) / "shot.png"
        chromium(args.chromium, url, f"--screenshot={shot}")
        width, height, channels, rows = png_pixels(shot)
        x, y = round(float(px.group(1))), round(float(px.group(2)))
        rgb = tuple(rows[y][x * channels:x * channels + 3])
        checks.append((f"the robot's pixel ({x}, {y}) is the robot's colour {ROBOT_RGB} (got {rgb})", rgb == ROBOT_RGB))
    ok = True
    for name, good in checks:
        print(("ok   " if good else "FAIL ") + name)
        ok &= bool(good)
    what = f"episode {ident}" if kind == "goal" else f"case {ident}"
    print(f"{sum(g for _, g in checks)}/{len(checks)} checks hold ({kind} log, frame {k} of {what})")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
