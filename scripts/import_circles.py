#!/usr/bin/env python3
"""Find import circles between the top-level modules of a Rust crate.

Usage:
    python3 scripts/import_circles.py SRC_DIR [--edges]

SRC_DIR is a crate's `src` folder (e.g. `crates/cueing/src`). Each top-level module is a node:
`foo.rs`, or `foo/mod.rs` with everything under `foo/` (its submodules belong to it); `lib.rs`
is the crate root. Module `a` has an edge to module `b` when a source file of `a` names
`crate::b` (in a path or a `use crate::{b, …}` list), or names an item the crate root
re-exports from `b` (`crate::Name` with `pub use b::Name` in `lib.rs`: going through the root
does not hide the dependency).

What is not counted: lines that start with `//` (comments, and `///` / `//!` doc comments, so
intra-doc links are not dependencies), and everything from the first `#[cfg(test)]` of a file
on (unit-test modules sit at the end of a file). A path in a string literal (a serde attribute
such as `skip_serializing_if = "crate::config::f"`) is counted: it is a real reference.

Prints every strongly connected component of more than one module (a circle: each module of
it depends, directly or not, on every other), one per line with its size, then, with
`--edges`, every module's edges. Exit status: 0 when the module graph is a DAG, 1 when there
is a circle, 2 on a usage error.

CI runs it on `crates/cueing/src` (`.ci/run`): the modules of `mca-cueing` form layers,
recording → platform parameters → plant → reference → envelope → controllers → closed loop →
metrics → reports (CONTRIBUTING.md "Layout"), and no module may depend on a higher one.
"""

import os
import re
import sys

USE_LIST = re.compile(r"use crate::\{([^}]*)\}")
CRATE_PATH = re.compile(r"crate::(\w+)")
ROOT_REEXPORT = re.compile(r"pub use (\w+)::(\{[^}]*\}|\w+)\s*;")


def module_of(src_dir, path):
    """The top-level module a file belongs to (`lib` for the crate root)."""
    parts = os.path.relpath(path, src_dir)[: -len(".rs")].split(os.sep)
    if parts[-1] in ("mod", "lib"):
        parts = parts[:-1]
    return parts[0] if parts else "lib"


def code_of(text):
    """The text that counts: no comment lines, nothing from the first `#[cfg(test)]` on."""
    text = text.split("#[cfg(test)]", 1)[0]
    return "\n".join(l for l in text.splitlines() if not l.strip().startswith("//"))


def root_reexports(src_dir):
    """Item name → module, for the crate root's `pub use module::{…}` re-exports."""
    lib = os.path.join(src_dir, "lib.rs")
    if not os.path.exists(lib):
        return {}
    names = {}
    with open(lib, encoding="utf-8") as f:
        code = code_of(f.read())
    for m in ROOT_REEXPORT.finditer(code):
        for name in re.findall(r"\w+", m.group(2)):
            if name != "self":
                names[name] = m.group(1)
    return names


def module_graph(src_dir):
    """Module → set of the modules it depends on."""
    files = {}
    for folder, _, names in os.walk(src_dir):
        for name in names:
            if name.endswith(".rs"):
                path = os.path.join(folder, name)
                files.setdefault(module_of(src_dir, path), []).append(path)
    reexports = root_reexports(src_dir)

    def target(name):
        if name in files:
            return name
        return reexports.get(name)

    graph = {}
    for module, paths in files.items():
        deps = set()
        for path in paths:
            with open(path, encoding="utf-8") as f:
                code = code_of(f.read())
            names = [m.group(1) for m in CRATE_PATH.finditer(code)]
            for m in USE_LIST.finditer(code):
                names += re.findall(r"(?:^|,)\s*(\w+)", m.group(1))
            for name in names:
                t = target(name)
                if t is not None and t != module:
                    deps.add(t)
        graph[module] = deps
    return graph


def circles(graph):
    """The strongly connected components of more than one node (Tarjan, iterative)."""
    index, low, on_stack, stack, found = {}, {}, set(), [], []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            v, children = work[-1]
            pushed = False
            for w in children:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                    pushed = True
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            if pushed:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    found.append(sorted(comp))
    return sorted(found)


def main(argv):
    args = [a for a in argv[1:] if a != "--edges"]
    if len(args) != 1 or not os.path.isdir(args[0]):
        print(__doc__.strip().split("\n\n")[1], file=sys.stderr)
        return 2
    graph = module_graph(args[0])
    found = circles(graph)
    for comp in found:
        print(len(comp), comp)
    if "--edges" in argv:
        for module in sorted(graph):
            print(module, "->", sorted(graph[module]))
    if found:
        print(f"{args[0]}: {len(found)} import circle(s)", file=sys.stderr)
        return 1
    print(f"{args[0]}: no import circle ({len(graph)} modules)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
