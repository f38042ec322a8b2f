#!/usr/bin/env python3
"""Lists import cycles between the files of each crate (`use crate::a::...` edges).

A file `src/x.rs` (or `src/x/mod.rs`) is module `x`; `src/x/y.rs` is `x::y`. An edge
a -> b is any `crate::b` path in a's code outside `#[cfg(test)]` modules (tests may use
anything). Exit status 1 if a cycle is found. Usage: scripts/import_cycles.py [crates/...]
"""
import pathlib
import re
import sys


def modules(src: pathlib.Path):
    for f in sorted(src.rglob("*.rs")):
        rel = f.relative_to(src).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "mod":
            parts = parts[:-1]
        if parts in (["lib"], ["main"]):
            continue
        yield "::".join(parts), f


def strip_tests(text: str) -> str:
    # Drop `#[cfg(test)] mod tests { ... }` blocks by brace matching.
    out, i = [], 0
    for m in re.finditer(r"#\[cfg\(test\)\]\s*mod\s+\w+\s*\{", text):
        if m.start() < i:
            continue
        out.append(text[i:m.start()])
        depth, j = 1, m.end()
        while j < len(text) and depth:
            depth += {"{": 1, "}": -1}.get(text[j], 0)
            j += 1
        i = j
    out.append(text[i:])
    return "".join(out)


def edges(crate: pathlib.Path):
    src = crate / "src"
    mods = dict(modules(src))
    names = sorted(mods, key=len, reverse=True)
    graph = {m: set() for m in mods}
    for m, f in mods.items():
        text = strip_tests(f.read_text())
        text = re.sub(r"//[^\n]*", "", text)
        for path in re.findall(r"crate::([A-Za-z_][\w:]*)", text):
            for n in names:
                if path == n or path.startswith(n + "::"):
                    if n != m and not m.startswith(n + "::") and not n.startswith(m + "::"):
                        graph[m].add(n)
                    break
    return graph


def cycles(graph):
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in graph:
        if v not in index:
            visit(v)
    return out


def main():
    root = pathlib.Path(__file__).resolve().parent.parent
    crates = [pathlib.Path(a) for a in sys.argv[1:]] or sorted((root / "crates").iterdir())
    found = False
    for c in crates:
        if not (c / "src").is_dir():
            continue
        for comp in cycles(edges(c)):
            found = True
            print(f"{c.name}: {' <-> '.join(comp)}")
    if not found:
        print("no import cycles between the files of any crate")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
