#!/usr/bin/env python3
"""Find import cycles between the modules of src/.

Builds the graph of module dependencies from the Rust sources (python3, stdlib only) and
reports every strongly connected component of more than one node, at two granularities:

  top level   between the crate's top-level modules (src/<dir or file>: app, render, vk, ...)
  files       between the files (leaf modules) inside each top-level module
              (app/bench, render/passes/gbuffer, vk/barrier, ...)

A dependency is any path into the crate: `use crate::...` trees, `crate::a::b` / `super::` /
`self::` paths in code, names brought in by a `use` (`use crate::vk; ... vk::barrier::X`),
paths to the file's own submodules, and `yamidama::` in src/main.rs. Comments, strings and
`#[cfg(test)]` items are ignored. A path is charged to the deepest file module it names;
`pub use` re-exports are followed to where the item lives (`crate::vk::Gpu` is vk/device), and
a re-export is not itself a dependency. A module using its own submodules (a mod.rs reaching
into its children) is containment, not a dependency, unless --strict.

Exit status: 0 without cycles, 1 with any, 2 on a usage error.
"""

import argparse
import os
import re
import sys
from collections import defaultdict

# ---------------------------------------------------------------------------------------------
# Lexing: Rust source to (kind, text, line) tokens, without comments, strings and chars.

IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def tokenize(src):
    toks = []
    i, n, line = 0, len(src), 1
    while i < n:
        c = src[i]
        if c == "\n":
            line += 1
            i += 1
        elif c.isspace():
            i += 1
        elif src.startswith("//", i):
            j = src.find("\n", i)
            i = n if j < 0 else j
        elif src.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if src.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif src.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    line += src[i] == "\n"
                    i += 1
        elif c in "rb" and re.match(r"(br|r)#*\"", src[i:i + 260]):
            m = re.match(r"(br|r)(#*)\"", src[i:])
            end = '"' + m.group(2)
            j = src.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
            line += src.count("\n", i, j)
            i = j
        elif c == '"' or (c == "b" and src.startswith('b"', i)):
            i += 1 if c == '"' else 2
            while i < n and src[i] != '"':
                if src[i] == "\\":
                    i += 1
                line += src[i] == "\n"
                i += 1
            i += 1
        elif c == "'":
            # A char literal ('a', '\n', '\u{1F600}') or a lifetime ('a).
            m = re.match(r"'(\\.[^']*|[^\\'])'", src[i:i + 16])
            if m:
                i += m.end()
            else:
                i += 1
                m = IDENT.match(src, i)
                i = m.end() if m else i
        elif c.isalpha() or c == "_":
            m = IDENT.match(src, i)
            toks.append(("id", m.group(), line))
            i = m.end()
        elif c.isdigit():
            m = re.match(r"[0-9][0-9A-Za-z_.]*", src[i:])
            i += m.end()
        elif src.startswith("::", i):
            toks.append(("p", "::", line))
            i += 2
        else:
            toks.append(("p", c, line))
            i += 1
    return toks


# ---------------------------------------------------------------------------------------------
# Modules: each file's module path, its children, and what its `use` items bring in.

def module_path(rel):
    """src-relative file path -> (crate, module path tuple)."""
    parts = rel[:-3].split("/")
    if parts == ["main"]:
        return "main", ()
    if parts == ["lib"]:
        return "lib", ()
    if parts[-1] == "mod":
        parts = parts[:-1]
    return "lib", tuple(parts)


def node_name(crate, path, rel):
    if crate == "main":
        return "main"
    return rel[:-3]


def skip_balanced(toks, i):
    """From toks[i], skip one item: to a `;` at depth 0 or the `}` that closes its first `{`."""
    depth = 0
    while i < len(toks):
        t = toks[i][1]
        if t in "{([":
            depth += 1
        elif t in "})]":
            depth -= 1
            if depth == 0 and t == "}":
                return i + 1
        elif t == ";" and depth == 0:
            return i + 1
        i += 1
    return i


def parse_use_tree(toks, i, prefix, out):
    """Parses a use tree at toks[i] under `prefix` into (path, alias) pairs; returns the index
    after it. A `self` in braces names the prefix itself."""
    path = list(prefix)
    while i < len(toks):
        kind, t, _ = toks[i]
        if t == "{":
            i += 1
            while toks[i][1] != "}":
                i = parse_use_tree(toks, i, path, out)
                if toks[i][1] == ",":
                    i += 1
            return i + 1
        if t == "*":
            out.append((tuple(path) + ("*",), None))
            return i + 1
        if kind != "id":
            break
        path.append(t)
        i += 1
        if i < len(toks) and toks[i][1] == "::":
            i += 1
            continue
        alias = path[-1]
        if path[-1] == "self":
            path.pop()
            alias = path[-1] if path else None
        if i + 1 < len(toks) and toks[i][1] == "as":
            alias = toks[i + 1][1]
            i += 2
        out.append((tuple(path), alias))
        return i
    return i


class File:
    def __init__(self, rel, text):
        self.rel = rel
        self.crate, self.mod = module_path(rel)
        self.node = node_name(self.crate, self.mod, rel)
        self.toks = tokenize(text)
        self.uses = []  # (raw path, alias, is_pub, module context, line)
        self.paths = []  # (raw path, module context, line) found in code
        self.inline = set()  # inline module paths declared here
        self.test_children = set()  # `#[cfg(test)] mod x;`


def scan(f):
    """Collects use items and code paths, tracking inline modules and skipping test items."""
    toks = f.toks
    stack = [(f.mod, None)]  # (module path, brace depth that closes it)
    depth = 0
    i = 0
    while i < len(toks):
        kind, t, line = toks[i]
        ctx = stack[-1][0]
        if t == "#" and i + 1 < len(toks) and toks[i + 1][1] == "[":
            j = skip_balanced(toks, i + 1)
            attr = [x[1] for x in toks[i + 2:j - 1]]
            if attr[:4] == ["cfg", "(", "test", ")"] and len(attr) == 4:
                k = j
                while k < len(toks) and toks[k][1] == "#":
                    k = skip_balanced(toks, k + 1)
                words = [x[1] for x in toks[k:k + 3]]
                if words[:1] == ["pub"]:
                    words = words[1:]
                if words and words[0] in ("mod", "use", "fn", "impl"):
                    if words[0] == "mod" and len(words) > 1:
                        f.test_children.add(words[1])
                    i = skip_balanced(toks, k)
                    continue
            i = j
            continue
        if t == "{":
            depth += 1
        elif t == "}":
            depth -= 1
            if stack[-1][1] == depth:
                stack.pop()
        elif t == "mod" and kind == "id" and i + 2 < len(toks) and toks[i + 2][1] == "{":
            name = toks[i + 1][1]
            stack.append((ctx + (name,), depth))
            f.inline.add(ctx + (name,))
            depth += 1
            i += 3
            continue
        elif t == "use" and kind == "id":
            is_pub = i > 0 and (toks[i - 1][1] == "pub" or (toks[i - 1][1] == ")" and i > 3 and toks[i - 3][1] == "pub")
                                or (toks[i - 1][1] == ")" and i > 5 and toks[i - 5][1] == "pub"))
            out = []
            j = i + 1
            if toks[j][1] == "::":
                j += 1
            j = parse_use_tree(toks, j, (), out)
            for path, alias in out:
                f.uses.append((path, alias, is_pub, ctx, line))
            while j < len(toks) and toks[j][1] != ";":
                j += 1
            i = j + 1
            continue
        elif kind == "id" and not (i > 0 and toks[i - 1][1] == "::"):
            if i + 2 < len(toks) and toks[i + 1][1] == "::" and toks[i + 2][0] == "id":
                path = [t]
                j = i + 1
                while j + 1 < len(toks) and toks[j][1] == "::" and toks[j + 1][0] == "id":
                    path.append(toks[j + 1][1])
                    j += 2
                f.paths.append((tuple(path), ctx, line))
                i = j
                continue
        i += 1


class Crate:
    def __init__(self, src):
        self.src = src
        self.files = []
        for root, dirs, names in os.walk(src):
            dirs.sort()
            for name in sorted(names):
                if name.endswith(".rs"):
                    full = os.path.join(root, name)
                    rel = os.path.relpath(full, src).replace(os.sep, "/")
                    with open(full, encoding="utf-8") as fh:
                        self.files.append(File(rel, fh.read()))
        for f in self.files:
            scan(f)
        # Module path -> the file that holds it (inline modules map to their file).
        self.modules = {}
        for f in self.files:
            if f.crate == "lib":
                self.modules[f.mod] = f
        for f in self.files:
            for m in f.inline:
                if f.crate == "lib":
                    self.modules.setdefault(m, f)
        # Test-only files (`#[cfg(test)] mod x;`) are left out.
        test_only = set()
        for f in self.files:
            for c in f.test_children:
                test_only.add(f.mod + (c,))
        self.files = [f for f in self.files if not (f.crate == "lib" and f.mod in test_only and f.mod)]
        # Re-exports: module path -> name -> absolute path.
        self.reexports = defaultdict(dict)
        for f in self.files:
            for path, alias, is_pub, ctx, _ in f.uses:
                if is_pub and alias and f.crate == "lib":
                    ab = self.absolute(path, ctx, f, {})
                    if ab is not None:
                        self.reexports[ctx][alias] = ab

    def is_module(self, path):
        return path in self.modules

    def absolute(self, path, ctx, f, aliases):
        """A path as written in module `ctx` of file `f` -> an absolute path in the library
        (a tuple), or None when it leaves the crate (std, ash, ...)."""
        if not path:
            return None
        head, rest = path[0], list(path[1:])
        if f.crate == "main":
            if head == "yamidama":
                return tuple(rest)
            if head in aliases:
                return aliases[head] + tuple(rest)
            return None
        if head == "crate":
            return tuple(rest)
        if head in ("self", "super"):
            base = list(ctx)
            while True:
                if head == "super":
                    if not base:
                        return None
                    base.pop()
                if rest and rest[0] in ("self", "super"):
                    head = rest.pop(0)
                    continue
                break
            return tuple(base) + tuple(rest)
        if ctx + (head,) in self.modules:
            return ctx + path
        if head in aliases:
            return aliases[head] + tuple(rest)
        return None

    def resolve(self, ab, depth=0):
        """Absolute path -> the file holding what it names, following re-exports."""
        k = len(ab)
        while k > 0 and not self.is_module(ab[:k]):
            k -= 1
        mod = ab[:k]
        if k < len(ab) and depth < 8:
            target = self.reexports.get(mod, {}).get(ab[k])
            if target is not None:
                return self.resolve(target + ab[k + 1:], depth + 1)
        return self.modules.get(mod), k == len(ab)


def top_of(f):
    if f.crate == "main":
        return "main"
    if not f.mod:
        return "lib"
    return f.mod[0]


def build_edges(crate, strict):
    """(from node, to node) -> first (file, line, what) that makes it, for file nodes."""
    edges = {}

    def add(f, target, line, what):
        if target is None or target is f:
            return
        if not strict and f.crate == "lib" and target.mod[:len(f.mod)] == f.mod and f.mod:
            return  # a module using its own submodules
        if not strict and f.crate == "lib" and not f.mod:
            return  # lib.rs declares the tree
        key = (f, target)
        if key not in edges:
            edges[key] = (f.rel, line, what)

    for f in crate.files:
        aliases = {}
        for path, alias, is_pub, ctx, line in f.uses:
            ab = crate.absolute(path, ctx, f, aliases)
            if ab is None:
                continue
            if alias:
                aliases[alias] = ab
            if is_pub:
                continue  # a re-export: charged to whoever uses it
            target, whole = crate.resolve(ab if ab[-1:] != ("*",) else ab[:-1])
            if whole and ab[-1:] != ("*",):
                continue  # a module brought into scope: its uses are charged
            add(f, target, line, "use " + "::".join(path))
        for path, ctx, line in f.paths:
            ab = crate.absolute(path, ctx, f, aliases)
            if ab is None:
                continue
            target, _ = crate.resolve(ab)
            add(f, target, line, "::".join(path))
    return edges


# ---------------------------------------------------------------------------------------------
# Strongly connected components (Tarjan) and a cycle to show for each.

def sccs(nodes, succ):
    index, low, on, stack, out = {}, {}, set(), [], []
    counter = [0]

    def visit(v):
        work = [(v, iter(sorted(succ.get(v, ()))))]
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        while work:
            node, it = work[-1]
            advanced = False
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(succ.get(w, ())))))
                    advanced = True
                    break
                if w in on:
                    low[node] = min(low[node], index[w])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == node:
                        break
                out.append(sorted(comp))

    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


def longest_cycle(comp, succ):
    """The longest simple cycle through the component's first node (small components only)."""
    members = set(comp)
    start = comp[0]
    best = []
    budget = [20000]

    def dfs(path, seen):
        nonlocal best
        budget[0] -= 1
        if budget[0] < 0:
            return
        for w in sorted(succ.get(path[-1], ())):
            if w == start and len(path) > len(best):
                best = list(path)
            elif w in members and w not in seen:
                seen.add(w)
                path.append(w)
                dfs(path, seen)
                path.pop()
                seen.discard(w)

    dfs([start], {start})
    return best


def report(title, edges, out):
    succ = defaultdict(set)
    nodes = set()
    for (a, b) in edges:
        succ[a].add(b)
        nodes.update((a, b))
    cycles = [c for c in sccs(nodes, succ) if len(c) > 1]
    cycles.sort()
    out.append(f"{title}: {len(cycles)} cycle{'s' if len(cycles) != 1 else ''}")
    for comp in cycles:
        cyc = longest_cycle(comp, succ)
        if len(cyc) == 2:
            out.append(f"  {cyc[0]} <-> {cyc[1]}")
        else:
            out.append("  " + " -> ".join(cyc + [cyc[0]]))
        if len(cyc) < len(comp):
            out.append(f"    (the component also holds {', '.join(n for n in comp if n not in cyc)})")
        for a in comp:
            for b in sorted(succ[a]):
                if b in comp:
                    rel, line, what = edges[(a, b)]
                    out.append(f"    {a} -> {b}: src/{rel}:{line} {what}")
    return len(cycles)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog=__doc__.split("\n\n", 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--src", default=os.path.join(os.path.dirname(here), "src"),
                    help="the crate's source folder (default: src/ beside tools/)")
    ap.add_argument("--level", choices=("top", "files", "both"), default="both",
                    help="which granularity to report (default: both)")
    ap.add_argument("--strict", action="store_true",
                    help="count a module's uses of its own submodules as dependencies too")
    ap.add_argument("--edges", action="store_true",
                    help="also print every dependency found, with the line that makes it")
    args = ap.parse_args()
    if not os.path.isdir(args.src):
        ap.error(f"{args.src}: not a folder")

    crate = Crate(args.src)
    file_edges = build_edges(crate, args.strict)

    top_edges, inner_edges = {}, {}
    for (a, b), ev in file_edges.items():
        ta, tb = top_of(a), top_of(b)
        if ta != tb:
            if "lib" not in (ta, tb):
                top_edges.setdefault((ta, tb), ev)
        else:
            inner_edges.setdefault((a.node, b.node), ev)

    out = []
    total = 0
    if args.level in ("top", "both"):
        total += report("between top-level modules", top_edges, out)
    if args.level in ("files", "both"):
        total += report("between files inside a top-level module", inner_edges, out)
    if args.edges:
        out.append("dependencies:")
        for (a, b), (rel, line, what) in sorted(((a.node, b.node), ev) for (a, b), ev in file_edges.items()):
            out.append(f"  {a} -> {b}: src/{rel}:{line} {what}")
    out.append(f"{total} cycle{'s' if total != 1 else ''}" if total else "no cycles")
    print("\n".join(out))
    return 1 if total else 0


if __name__ == "__main__":
    sys.exit(main())
