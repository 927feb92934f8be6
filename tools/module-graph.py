#!/usr/bin/env python3
"""The module graph of vkshade's library, from its `use` paths: a check anyone can run.

    tools/module-graph.py            the numbers: modules, rooms (top-level modules), the
                                     arrows between rooms, and the loops among rooms and files
    tools/module-graph.py --edges    also every arrow between rooms, with the files behind it
    tools/module-graph.py --check    exit 1 if any two rooms, or any two files in different
                                     rooms, reach each other (a loop across folders)

A module is a file (`x.rs`, `x/mod.rs`); a room is a module directly under the crate root
(`src/camera/`, `src/error.rs`); the binary (`src/main.rs`, `src/app/`) is one room, `app`,
that depends on the library through `vkshade::` paths. An arrow is any `crate::`, `super::`
or `vkshade::` path that names another module, in a `use` or in code; comments do not. Unit
tests (`mod tests { }`, `tests.rs`, `*_tests.rs`) may reach any room, as tests in `tests/` do:
their arrows are counted apart.
"""

import os
import re
import sys
from collections import defaultdict

SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src")


def module_of(rel):
    """`camera/spec.rs` -> ("camera", "spec"); `camera/mod.rs` -> ("camera",)."""
    parts = rel[:-3].split(os.sep)
    if parts[-1] == "mod":
        parts.pop()
    if parts == ["lib"]:
        return ()
    if parts == ["main"]:
        return ("app", "main")
    return tuple(parts)


def strip_comments(text):
    """The code without comments, and with every string and char literal emptied."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            i = text.find("\n", i)
            i = n if i < 0 else i
        elif text.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if text.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif text.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    i += 1
        elif (m := re.match(r'b?r(#*)"', text[i:i + 260])) and (i == 0 or not text[i - 1].isalnum()):
            end = text.find('"' + m.group(1), i + m.end())
            out.append('""')
            i = n if end < 0 else end + 1 + len(m.group(1))
        elif c == '"':
            i += 1
            while i < n and text[i] != '"':
                i += 2 if text[i] == "\\" else 1
            out.append('""')
            i += 1
        elif c == "'" and (m := re.match(r"'(\\.[^']*|[^\\'])'", text[i:i + 12])):
            out.append("' '")
            i += m.end()
        else:
            out.append(c)
            i += 1
    return "".join(out)


IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def parse_tree(text, i, prefix, out):
    """Reads a use tree at text[i:] (after `crate::`), appending each full path to out."""
    while i < len(text) and text[i].isspace():
        i += 1
    if i < len(text) and text[i] == "{":
        i += 1
        while True:
            while i < len(text) and text[i] in " \t\n,":
                i += 1
            if i >= len(text) or text[i] == "}":
                return i + 1
            i = parse_tree(text, i, prefix, out)
    m = IDENT.match(text, i)
    if not m:
        out.append(prefix)
        return i
    path = prefix + [m.group(0)]
    i = m.end()
    if text.startswith("::", i):
        return parse_tree(text, i + 2, path, out)
    out.append(path)
    return i


def inline_mods(text, name=r"[A-Za-z_][A-Za-z0-9_]*"):
    """The (start, end) of every inline `mod name { ... }` body."""
    spans = []
    for m in re.finditer(r"\bmod\s+" + name + r"\s*\{", text):
        depth, i = 1, m.end()
        while i < len(text) and depth:
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
        spans.append((m.end(), i))
    return spans


def paths_in(text):
    """Every path starting at `crate::`, `super::` or `vkshade::`, with the number of inline
    modules around it (a `super::` inside `mod tests { }` names the file's own module)."""
    found = []
    spans = inline_mods(text)
    tests = inline_mods(text, "tests")
    for m in re.finditer(r"\b(crate|vkshade|super)::", text):
        depth = sum(1 for a, b in spans if a <= m.start() < b)
        in_tests = any(a <= m.start() < b for a, b in tests)
        start = [m.group(1)]
        i = m.end()
        # `super::super::x`
        while text.startswith("super::", i):
            start.append("super")
            i += len("super::")
        out = []
        parse_tree(text, i, start, out)
        found.extend((depth, in_tests, p) for p in out)
    return found


def resolve(path, here, modules):
    """The longest module that path names, or None."""
    if path[0] in ("crate", "vkshade"):
        base, rest = (), path[1:]
    else:
        base, rest = here, path
        while rest and rest[0] == "super":
            base = base[:-1]
            rest = rest[1:]
    best = None
    cur = base
    if cur in modules:
        best = cur
    for seg in rest:
        cur = cur + (seg,)
        if cur in modules:
            best = cur
        else:
            break
    return best


def room(module):
    return module[0] if module else "lib"


def sccs(nodes, edges):
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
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
    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


def main():
    files = {}
    for dirpath, _, names in os.walk(SRC):
        for name in names:
            if name.endswith(".rs"):
                rel = os.path.relpath(os.path.join(dirpath, name), SRC)
                files[module_of(rel)] = rel
    app_prefix = ("app",)
    modules = set(files)
    file_edges = defaultdict(set)
    test_edges = set()
    room_edges = defaultdict(lambda: defaultdict(set))
    for mod, rel in files.items():
        with open(os.path.join(SRC, rel), encoding="utf-8") as f:
            text = strip_comments(f.read())
        in_app = mod[:1] == app_prefix
        test_file = os.path.basename(rel) == "tests.rs" or rel.endswith("_tests.rs")
        for depth, in_tests, path in paths_in(text):
            if in_app and path[0] == "crate":
                path = ["crate", "app"] + path[1:]
            target = resolve(path, mod + ("<inline>",) * depth, modules)
            if target is None or target == mod or target == ():
                continue
            a, b = room(mod), room(target)
            if in_tests or test_file:
                if a != b:
                    test_edges.add((a, b))
                continue
            file_edges[mod].add(target)
            if a != b:
                room_edges[a][b].add(rel)

    rooms = {room(m) for m in modules if m}
    room_graph = {a: set(bs) for a, bs in room_edges.items()}
    room_loops = sccs(rooms, room_graph)
    # Loops among files in different rooms (a loop inside one folder is that folder's business).
    cross = {m: {t for t in ts if room(t) != room(m)} for m, ts in file_edges.items()}
    file_loops = [c for c in sccs(modules, file_edges) if len({room(m) for m in c}) > 1]
    inner_loops = [c for c in sccs(modules, file_edges) if len({room(m) for m in c}) == 1]
    flat = sorted(r for r in files.values() if os.sep not in r)
    n_edges = sum(len(bs) for bs in room_edges.values())

    print(f"modules (files): {len(modules)}")
    print(f"files flat in src/: {len(flat)} ({', '.join(flat)})")
    print(f"rooms (top-level modules, app included): {len(rooms)}")
    print(f"arrows between rooms: {n_edges}")
    print(f"arrows between files: {sum(len(t) for t in file_edges.values())}"
          f" ({sum(len(t) for t in cross.values())} across rooms)")
    print(f"arrows from unit tests between rooms (not counted above: tests sit above the house): {len(test_edges)}")
    print(f"loops among rooms: {len(room_loops)}"
          + "".join(f"\n  {' <-> '.join(c)}" for c in room_loops))
    print(f"loops among files across rooms: {len(file_loops)}"
          + "".join(f"\n  {' <-> '.join('::'.join(m) for m in c)}" for c in file_loops))
    print(f"loops among files inside one room: {len(inner_loops)}"
          + "".join(f"\n  {' <-> '.join('::'.join(m) for m in c)}" for c in inner_loops))
    if not room_loops:
        # Tiers: a room's tier is one above the highest room it uses.
        tier = {}

        def tier_of(r):
            if r not in tier:
                tier[r] = 1 + max((tier_of(b) for b in room_graph.get(r, ())), default=-1)
            return tier[r]

        for r in rooms:
            tier_of(r)
        for t in range(max(tier.values()) + 1):
            print(f"  tier {t}: {' '.join(sorted(r for r in rooms if tier[r] == t))}")
    if "--edges" in sys.argv:
        for a in sorted(room_edges):
            for b in sorted(room_edges[a]):
                print(f"{a} -> {b}: {', '.join(sorted(room_edges[a][b]))}")
    if "--check" in sys.argv and (room_loops or file_loops):
        sys.exit(1)


if __name__ == "__main__":
    main()
