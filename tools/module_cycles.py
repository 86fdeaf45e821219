#!/usr/bin/env python3
"""Lists import cycles between the modules of each crate of the workspace.

A module `a` imports `b` when `a`'s source names `crate::b` (in a `use` or a path) or,
inside a directory module, `super::b`. Prints each cycle found and exits 1 if there is
one, 0 otherwise. Run from the workspace root: `python3 tools/module_cycles.py`.
"""
import pathlib
import re
import sys

ROOTS = sorted(
    p.parent
    for p in [*pathlib.Path(".").glob("*/src/lib.rs"), *pathlib.Path(".").glob("benches/*/src/lib.rs")]
) + [pathlib.Path("src")]


def modules(src: pathlib.Path) -> dict:
    """Module path (e.g. `pgk::twist`) → source text, for every file under `src`."""
    out = {}
    for f in src.rglob("*.rs"):
        rel = f.relative_to(src).with_suffix("")
        parts = [p for p in rel.parts if p not in ("lib", "main", "mod")]
        out["::".join(parts)] = f.read_text()
    return out


def reexports(root_text: str) -> dict:
    """Names the crate root re-exports (`pub use error::{Error, Result};`) → their module."""
    out = {}
    for module, names in re.findall(r"pub use (\w+)::\{?([\w, ]+)\}?;", root_text):
        for name in names.split(","):
            out[name.strip()] = module
    return out


def edges(mods: dict) -> dict:
    names = set(mods)
    via_root = reexports(mods.get("", ""))
    graph = {m: set() for m in mods}
    for m, text in mods.items():
        # Strip comments, so prose that mentions a path is no import.
        code = re.sub(r"//[^\n]*", "", text)
        paths = re.findall(r"\bcrate::((?:\w+::)*\w+)", code)
        for group in re.findall(r"\bcrate::\{([^}]*)\}", code):
            paths.extend(p.strip().split("::")[0] for p in group.split(","))
        for path in paths:
            parts = path.split("::")
            if parts[0] in via_root:
                parts[0] = via_root[parts[0]]
            for k in range(len(parts), 0, -1):
                target = "::".join(parts[:k])
                if target in names and target != m and not m.startswith(target + "::"):
                    graph[m].add(target)
                    break
        parent = m.rsplit("::", 1)[0] if "::" in m else ""
        for name in re.findall(r"\bsuper::(\w+)", code):
            target = f"{parent}::{name}" if parent else name
            if target in names and target != m:
                graph[m].add(target)
    return graph


def cycles(graph: dict) -> list:
    found, state, stack = [], {}, []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for t in sorted(graph[n]):
            if state.get(t) == 1:
                found.append(stack[stack.index(t):] + [t])
            elif t not in state:
                visit(t)
        stack.pop()
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n)
    return found


def main() -> int:
    bad = 0
    for root in ROOTS:
        for c in cycles(edges(modules(root))):
            print(f"{root}: import cycle: {' → '.join(c)}")
            bad += 1
    if not bad:
        print(f"no import cycle in {len(ROOTS)} crates' modules")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
