#!/usr/bin/env python3
"""Structure checks of the Rust sources (issue 26): import loops, function sizes, the
platform seam. Standard library only, so that it runs anywhere `scripts/test.sh` does.

* **Import loops.** Every file under the source roots is a module. Each `use` tree and each
  qualified path in code (`crate::…`, `super::…`, `auvlab_core::…`, or a path through a name
  a `use` brought in) is resolved to the deepest module it names, following `pub use`
  re-exports. Within each module, its direct children (each with everything below it) form a
  graph; a cycle among siblings is an import loop. A child using its own parent's items is
  not a loop (the parent is the namespace it lives in), unless the item is re-exported from a
  sibling, which is then the edge.
  Test modules (`#[cfg(test)] mod … { }`) are left out: they are not part of the build.
* **Function sizes.** Every `fn` with a body, from its signature to its closing brace; over
  `--max-fn-lines` lines fails unless the line before carries `// structure: data table`.
* **Platform seam.** At most `--max-cfg` `cfg(target_arch …)` lines under `src/app/`.

Usage: scripts/structure.py [--max-fn-lines 80] [--max-cfg 5] [--report]
Exit status 1 when a check fails; `--report` also lists the largest functions.
"""

import argparse
import os
import re
import sys
from collections import defaultdict

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
# (crate name as other crates write it, directory, file of the crate root)
CRATES = [
    ("auvlab_core", "crates/auvlab-core/src", "crates/auvlab-core/src/lib.rs"),
    ("auvlab", "src", "src/lib.rs"),
]
DATA_TABLE_MARK = "structure: data table"


def strip_comments_and_strings(text):
    """Blanks out comments, string and char literals, keeping newlines (line numbers)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:i + 10]) and not re.match(r"\w", text[i - 1] if i else " "):
            m = re.match(r'r(#*)"', text[i:])
            end = '"' + m.group(1)
            j = text.find(end, i + len(m.group(0)))
            j = n if j < 0 else j + len(end)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "'":
            m = re.match(r"'(\\.[^']*|[^\\'])'", text[i:])
            if m:
                out.append(" " * len(m.group(0)))
                i += len(m.group(0))
            else:  # a lifetime
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


TEST_MOD_RE = re.compile(r"#\[cfg\(test\)\]\s*(pub(\([^)]*\))?\s+)?mod\s+\w+\s*\{")


def closing_brace(text, i):
    """The index of the `}` that closes the `{` at `i` (comments and strings already blank)."""
    depth = 0
    for j in range(i, len(text)):
        if text[j] == "{":
            depth += 1
        elif text[j] == "}":
            depth -= 1
            if depth == 0:
                return j
    return len(text)


def blank_test_modules(text):
    """Blanks `#[cfg(test)] mod x { … }` blocks: test-only imports are not the build's graph."""
    while True:
        m = TEST_MOD_RE.search(text)
        if not m:
            return text
        j = closing_brace(text, m.end() - 1)
        text = text[:m.start()] + re.sub(r"[^\n]", " ", text[m.start():j + 1]) + text[j + 1:]


class Module:
    def __init__(self, path, file, crate):
        self.path = path  # tuple of names from the crate root, crate name first
        self.file = file
        self.crate = crate
        self.text = ""
        self.aliases = {}  # local name -> absolute path (tuple)
        self.reexports = {}  # name -> absolute path (tuple)
        self.refs = []  # absolute paths (tuples) this module uses


def discover():
    modules = {}
    for crate, root, root_file in CRATES:
        for dirpath, dirnames, filenames in os.walk(os.path.join(ROOT, root)):
            for f in filenames:
                if not f.endswith(".rs"):
                    continue
                file = os.path.join(dirpath, f)
                rel = os.path.relpath(file, os.path.join(ROOT, root))
                parts = rel[:-3].split(os.sep)
                if parts[-1] in ("mod", "lib") and os.path.join(ROOT, root_file) == file:
                    parts = []
                elif parts[-1] == "mod":
                    parts = parts[:-1]
                elif crate == "auvlab" and parts == ["main"]:
                    parts = ["<main>"]
                path = (crate,) + tuple(parts)
                m = Module(path, os.path.relpath(file, ROOT), crate)
                with open(file, encoding="utf-8") as fh:
                    m.raw = fh.read()
                m.text = strip_comments_and_strings(m.raw)
                m.code = blank_test_modules(m.text)
                modules[path] = m
    return modules


def split_use_tree(tree):
    """Expands `a::{b, c::{d, e as f}}` into [(["a","b"], "b"), (["a","c","d"], "d"), …]."""
    tree = re.sub(r"\s+as\s+", " as ", re.sub(r"\s+", " ", tree))
    tree = re.sub(r"\s*([{},:])\s*", r"\1", tree).strip()
    results = []

    def expand(prefix, s):
        depth, start, items = 0, 0, []
        for i, ch in enumerate(s):
            if ch == "{":
                depth += 1
            elif ch == "}":
                depth -= 1
            elif ch == "," and depth == 0:
                items.append(s[start:i])
                start = i + 1
        items.append(s[start:])
        for item in items:
            if not item:
                continue
            if "{" in item:
                head, rest = item.split("{", 1)
                head_parts = [p for p in head.split("::") if p]
                expand(prefix + head_parts, rest[:-1])
            else:
                alias = None
                if " as " in item:
                    item, alias = item.split(" as ", 1)
                parts = prefix + [p for p in item.split("::") if p]
                if parts and parts[-1] == "self":
                    parts = parts[:-1]
                if parts:
                    results.append((parts, alias or parts[-1]))

    expand([], tree)
    return results


def absolute(module, parts):
    """Turns a path written in `module` into an absolute tuple, or None if external."""
    if not parts:
        return None
    head = parts[0]
    base = list(module.path)
    if head == "crate":
        return tuple([module.crate] + parts[1:])
    if head in ("auvlab_core", "auvlab"):
        return tuple(parts)
    if head in ("self", "super"):
        i = 0
        # A file module's `self` is itself; `super` its parent.
        while i < len(parts) and parts[i] in ("self", "super"):
            if parts[i] == "super":
                base = base[:-1]
            i += 1
        return tuple(base + parts[i:])
    if module.aliases.get(head) is not None:
        return tuple(list(module.aliases[head]) + parts[1:])
    child = tuple(base + [head])
    return child if child in MODULES else None


def resolve(path, depth=0):
    """The deepest module `path` lives in, after following re-exports."""
    if path is None:
        return None
    if path[:2] == ("auvlab", "core"):
        path = ("auvlab_core",) + path[2:]
    best = None
    for k in range(len(path), 0, -1):
        if path[:k] in MODULES:
            best = path[:k]
            break
    if best is None:
        return None
    rest = path[len(best):]
    if rest and depth < 8:
        target = MODULES[best].reexports.get(rest[0])
        if target is not None and target != best + (rest[0],):
            return resolve(target + rest[1:], depth + 1)
    return best


USE_RE = re.compile(r"\b(pub(?:\([^)]*\))?\s+)?use\s+([^;]+);")
PATH_RE = re.compile(r"(?<![\w:])((?:[A-Za-z_]\w*)(?:::[A-Za-z_]\w*)+)")


def collect(modules):
    for m in modules.values():
        for mt in USE_RE.finditer(m.code):
            is_pub = mt.group(1) is not None
            for parts, alias in split_use_tree(mt.group(2)):
                if parts == ["*"] or parts[-1] == "*":
                    continue
                # Resolved later (aliases may refer to each other); keep raw for now.
                m.aliases.setdefault(alias, None)
                m.__dict__.setdefault("raw_uses", []).append((parts, alias, is_pub))
    # Aliases: resolve in order, a few passes for chains.
    for _ in range(3):
        for m in modules.values():
            for parts, alias, is_pub in getattr(m, "raw_uses", []):
                saved = m.aliases.get(alias)
                m.aliases.pop(alias, None)
                a = absolute(m, parts)
                m.aliases[alias] = a if a is not None else saved
                if is_pub and a is not None:
                    m.reexports[alias] = a
    for m in modules.values():
        for key in [k for k, v in m.aliases.items() if v is None]:
            del m.aliases[key]
        for parts, _alias, _pub in getattr(m, "raw_uses", []):
            m.refs.append(absolute(m, parts))
        code = USE_RE.sub(lambda mt: re.sub(r"[^\n]", " ", mt.group(0)), m.code)
        for mt in PATH_RE.finditer(code):
            m.refs.append(absolute(m, mt.group(1).split("::")))


def import_loops(modules):
    edges = defaultdict(set)  # (parent, child_a) -> child_b, per parent
    witnesses = {}
    for m in modules.values():
        for ref in m.refs:
            target = resolve(ref)
            if target is None:
                continue
            src = m.path
            # Lowest common ancestor; the edge is between its two children.
            k = 0
            while k < min(len(src), len(target)) and src[k] == target[k]:
                k += 1
            if k == len(target) or k == len(src) or k == 0:
                continue  # into an ancestor (namespace), into a descendant, or across crates
            parent, a, b = src[:k], src[:k + 1], target[:k + 1]
            edges[parent, a].add(b)
            witnesses.setdefault((a, b), set()).add((m.file, "::".join(target)))
    loops = []
    by_parent = defaultdict(dict)
    for (parent, a), bs in edges.items():
        by_parent[parent][a] = bs
    for parent, graph in by_parent.items():
        for scc in tarjan(graph):
            if len(scc) > 1:
                loops.append((parent, sorted(scc)))
    return loops, witnesses, by_parent


def tarjan(graph):
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            scc = []
            while True:
                w = stack.pop()
                on.discard(w)
                scc.append(w)
                if w == v:
                    break
            out.append(scc)

    nodes = set(graph) | {w for ws in graph.values() for w in ws}
    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


FN_RE = re.compile(r"\bfn\s+(\w+)")


def function_sizes(modules):
    sizes = []
    for m in modules.values():
        text = m.text
        raw_lines = m.raw.split("\n")
        for mt in FN_RE.finditer(text):
            # The body starts at the first `{` after the signature (or there is none: `;`).
            i, depth_paren = mt.end(), 0
            while i < len(text):
                ch = text[i]
                if ch in "([<":
                    depth_paren += 1
                elif ch in ")]>" and depth_paren:
                    depth_paren -= 1
                elif ch == ";" and depth_paren == 0:
                    i = -1
                    break
                elif ch == "{" and depth_paren == 0:
                    break
                i += 1
            if i < 0 or i >= len(text):
                continue
            j = closing_brace(text, i)
            first = text.count("\n", 0, mt.start()) + 1
            last = text.count("\n", 0, j) + 1
            marked = first >= 2 and any(
                DATA_TABLE_MARK in raw_lines[k] for k in range(max(0, first - 4), first - 1)
            )
            sizes.append((last - first + 1, m.file, first, mt.group(1), marked))
    return sizes


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--max-fn-lines", type=int, default=80)
    ap.add_argument("--max-cfg", type=int, default=5)
    ap.add_argument("--report", action="store_true")
    args = ap.parse_args()

    global MODULES
    MODULES = discover()
    collect(MODULES)
    failed = False

    loops, witnesses, _ = import_loops(MODULES)
    for parent, scc in loops:
        failed = True
        names = ", ".join("::".join(s) for s in scc)
        print(f"import loop in {'::'.join(parent)}: {names}")
        members = set(scc)
        for a in scc:
            for b in scc:
                if (a, b) in witnesses and b in members:
                    uses = sorted(witnesses[a, b])
                    shown = uses if args.report else uses[:1]
                    print(f"    {'::'.join(a)} -> {'::'.join(b)}: " + "; ".join(f"{f} uses {t}" for f, t in shown))
    if not loops:
        print(f"no import loop among {len(MODULES)} modules")

    sizes = sorted(function_sizes(MODULES), reverse=True)
    over = [s for s in sizes if s[0] > args.max_fn_lines and not s[4]]
    for n, f, line, name, _ in over:
        failed = True
        print(f"function over {args.max_fn_lines} lines: {f}:{line} {name} ({n} lines)")
    if not over:
        print(f"no function over {args.max_fn_lines} lines ({len(sizes)} functions; data tables marked: "
              f"{', '.join(f'{s[3]} {s[0]}' for s in sizes if s[4]) or 'none'})")
    if args.report:
        for n, f, line, name, marked in sizes[:15]:
            print(f"    {n:4d}  {f}:{line} {name}{'  (data table)' if marked else ''}")

    cfg_lines = []
    for m in MODULES.values():
        if m.file.startswith("src/app/"):
            for k, line in enumerate(m.raw.split("\n"), 1):
                if re.search(r"cfg\(.*target_arch", line) and not line.strip().startswith("//"):
                    cfg_lines.append(f"{m.file}:{k}")
    if len(cfg_lines) > args.max_cfg:
        failed = True
        print(f"{len(cfg_lines)} cfg(target_arch) lines in src/app/ (at most {args.max_cfg}):")
        for c in cfg_lines:
            print("    " + c)
    else:
        print(f"{len(cfg_lines)} cfg(target_arch) lines in src/app/ (at most {args.max_cfg})")
    return 1 if failed else 0


MODULES = {}
if __name__ == "__main__":
    sys.exit(main())
