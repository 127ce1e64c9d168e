#!/usr/bin/env python3
"""Import cycles between the modules (files) of a crate.

Reads every `src/**/*.rs`, takes each path that names another module (`crate::a::b`,
`super::x`, `self::x`, inside `use` trees and in code), resolves names re-exported by a
`pub use` to the module that defines them, and prints the strongly connected components
of the module graph with more than one member (Tarjan). A `pub use` is a
dependency only where the module's own code uses the name (otherwise it is the module's
face, not its use); a `mod` line, a comment or a doc link is none. `#[cfg(test)]` modules are left out: a test may use what it tests.

`--depth N` merges every module into its first N path segments first (`--depth 1`: the
crate's top-level modules, so `report -> cli -> report` shows even where the files
involved differ).

Usage: scripts/module_cycles.py [SRC_DIR] [--depth N] [--edges]   (exit 1 on a cycle)
"""
import os
import re
import sys

args = sys.argv[1:]
depth = None
if "--depth" in args:
    i = args.index("--depth")
    depth = int(args[i + 1])
    del args[i : i + 2]
src = next((a for a in args if not a.startswith("--")), "src")
show_edges = "--edges" in sys.argv


def module_of(path):
    rel = os.path.relpath(path, src)[:-3].split(os.sep)
    if rel[-1] in ("mod", "lib", "main"):
        rel = rel[:-1]
    return tuple(rel)


def strip(text):
    # Comments (line and block) and string literals go; what is left is code.
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r'"(\\.|[^"\\])*"', '""', text)
    # Test modules: from `#[cfg(test)]` to the end of the item that follows.
    out, i = [], 0
    for m in re.finditer(r"#\[cfg\(test\)\]\s*(pub\s+)?mod\s+\w+\s*\{", text):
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


def expand(tree):
    """`a::{b, c::{d, e}}` -> [a::b, a::c::d, a::c::e] (renames and globs kept as names)."""
    tree = re.sub(r"\s+", "", tree)
    m = re.match(r"^(.*?)\{(.*)\}$", tree)
    if not m:
        return [re.sub(r"as\w+$", "", tree)]
    prefix, body = m.groups()
    parts, depth, cur = [], 0, ""
    for ch in body:
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
            continue
        depth += {"{": 1, "}": -1}.get(ch, 0)
        cur += ch
    parts.append(cur)
    return [p for part in parts if part for p in expand(prefix + part)]


files = {}
for root, _, names in os.walk(src):
    for n in names:
        if n.endswith(".rs"):
            p = os.path.join(root, n)
            files[module_of(p)] = strip(open(p, encoding="utf-8").read())
modules = set(files)


def absolute(mod, path):
    """A path as written in module `mod` -> absolute segments, or None (extern crate)."""
    segs = path.split("::")
    if segs[0] == "crate":
        return segs[1:]
    base = list(mod)
    if segs[0] == "self":
        return base + segs[1:]
    if segs[0] == "super":
        while segs and segs[0] == "super":
            base, segs = base[:-1], segs[1:]
        return base + segs
    # A child module named without `self::` (2018 paths).
    if tuple(base + segs[:1]) in modules:
        return base + segs
    return None


# Re-exports: (module, name) -> absolute path of what it names.
reexports = {}
use_re = re.compile(r"\b(pub(\([^)]*\))?\s+)?use\s+([^;]+);")
for mod, text in files.items():
    for m in use_re.finditer(text):
        if not m.group(1):
            continue
        for path in expand(m.group(3)):
            segs = absolute(mod, path)
            if segs:
                reexports[(mod, segs[-1])] = segs


def defining_module(segs, seen=0):
    """Longest module prefix of `segs`, following re-exports of the next name."""
    for k in range(len(segs), -1, -1):
        if tuple(segs[:k]) in modules:
            mod = tuple(segs[:k])
            if k < len(segs) and (mod, segs[k]) in reexports and seen < 8:
                return defining_module(reexports[(mod, segs[k])] + segs[k + 1:], seen + 1)
            return mod
    return None


edges = {m: set() for m in modules}
path_re = re.compile(r"\b(?:crate|super|self)(?:::\w+)+")
for mod, text in files.items():
    paths = []
    code = use_re.sub("", text)
    for m in use_re.finditer(text):
        for path in expand(m.group(3)):
            # A `pub use` is a dependency only where the module's own code uses the name.
            used = re.search(r"\b%s\b" % re.escape(path.split("::")[-1]), code)
            if not m.group(1) or used:
                paths.append(path)
    paths += path_re.findall(code)
    for path in paths:
        segs = absolute(mod, path)
        if segs is None:
            continue
        target = defining_module(segs)
        if target is not None and target != mod:
            edges[mod].add(target)

if depth is not None:
    merged = {}
    for m, targets in edges.items():
        key = m[:depth]
        merged.setdefault(key, set()).update(t[:depth] for t in targets if t[:depth] != key)
    edges = merged
    modules = set(edges)

# Tarjan's strongly connected components.
index, low, stack, on, sccs, counter = {}, {}, [], set(), [], [0]


def visit(v):
    index[v] = low[v] = counter[0]
    counter[0] += 1
    stack.append(v)
    on.add(v)
    for w in sorted(edges[v]):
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
        sccs.append(comp)


sys.setrecursionlimit(10000)
for v in sorted(modules):
    if v not in index:
        visit(v)
name = lambda m: "::".join(m) or "crate"
cycles = [sorted(c) for c in sccs if len(c) > 1]
print(f"{len(modules)} modules, {sum(len(e) for e in edges.values())} edges, {len(cycles)} cycles")
for c in cycles:
    print("cycle:", ", ".join(name(m) for m in c))
    members = set(c)
    for m in c:
        for t in sorted(edges[m] & members):
            print(f"    {name(m)} -> {name(t)}")
if show_edges:
    for m in sorted(modules):
        print(name(m), "->", ", ".join(name(t) for t in sorted(edges[m])))
sys.exit(1 if cycles else 0)
