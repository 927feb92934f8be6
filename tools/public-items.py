#!/usr/bin/env python3
"""Counts the library's public items from rustdoc's JSON output (nightly rustdoc):

    cargo +nightly rustdoc --lib -- -Z unstable-options --output-format json
    tools/public-items.py [target/doc/vkshade.json] [--list]

An item is public when a user can name it: modules, types, functions, constants, statics,
macros, traits, type aliases, enum variants, struct fields and the methods and associated
items of inherent impls, reached from the crate root through public modules and re-exports.
Trait impls (derives, `Display`, `From`) are not counted: they add no names. A re-export is
counted once, where it leads.
"""

import json
import os
import sys
from collections import Counter

here = os.path.dirname(os.path.abspath(__file__))
path = next((a for a in sys.argv[1:] if not a.startswith("--")),
            os.path.join(here, "..", "target", "doc", "vkshade.json"))
doc = json.load(open(path))
index = doc["index"]


def kind_of(item):
    return next(iter(item["inner"])) if isinstance(item["inner"], dict) else item["inner"]


seen = {}


def visit(item_id, where):
    item_id = str(item_id)
    if item_id in seen or item_id not in index:
        return
    item = index[item_id]
    if item.get("crate_id", 0) != 0:
        return
    kind = kind_of(item)
    inner = item["inner"][kind] if isinstance(item["inner"], dict) else {}
    name = item.get("name") or ""
    if kind == "use":
        target = inner.get("id")
        if target is not None:
            visit(target, where)
        return
    if kind == "impl":
        if inner.get("trait") is None:
            for child in inner.get("items", []):
                visit(child, where)
        return
    seen[item_id] = (kind, f"{where}::{name}" if where else name)
    here_path = seen[item_id][1]
    if kind == "module":
        for child in inner.get("items", []):
            visit(child, here_path)
    elif kind == "struct":
        fields = inner.get("kind", {})
        if isinstance(fields, dict):
            plain = fields.get("plain", {})
            for f in plain.get("fields", []) if isinstance(plain, dict) else []:
                visit(f, here_path)
            for f in fields.get("tuple", []) or []:
                if f is not None:
                    visit(f, here_path)
        for i in inner.get("impls", []):
            visit(i, here_path)
    elif kind == "enum":
        for v in inner.get("variants", []):
            visit(v, here_path)
        for i in inner.get("impls", []):
            visit(i, here_path)
    elif kind == "variant":
        vk = inner.get("kind", {})
        if isinstance(vk, dict) and "struct" in vk:
            for f in vk["struct"].get("fields", []):
                visit(f, here_path)
    elif kind == "trait":
        for child in inner.get("items", []):
            visit(child, here_path)
    elif kind == "union":
        for i in inner.get("impls", []):
            visit(i, here_path)


visit(doc["root"], "")
counts = Counter(k for k, _ in seen.values())
modules = sorted(p for k, p in seen.values() if k == "module")
print(f"public items: {len(seen)}")
print("  " + ", ".join(f"{k} {n}" for k, n in counts.most_common()))
print(f"public modules: {len(modules)}: {' '.join(m.split('::', 1)[-1] for m in modules[1:])}")
if "--list" in sys.argv:
    for k, p in sorted(seen.values(), key=lambda x: x[1]):
        print(f"{k:12} {p}")
