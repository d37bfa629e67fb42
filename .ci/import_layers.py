#!/usr/bin/env python3
"""Fails on an import circle between the source files of a crate.

For each crate's src/, the module tree is read from the files themselves
(`foo.rs`, `foo/mod.rs`; `mod` declarations say which modules exist), then every
path a file names — `use crate::…`, `use super::…`, `pub use …`, and `crate::…`
or `super::…` written inline in code (comments and strings are skipped) — is
resolved to the file of the deepest module it reaches. A name re-exported by the
crate root (`crate::Load`) is followed to the module it comes from. The root
file itself (lib.rs, main.rs) is the crate's face: it declares and re-exports
everything and is left out of the graph. Each circle found is printed as
`a.rs -> b.rs -> a.rs` with the names that tie it, and the exit status is 1.

    python3 .ci/import_layers.py              # the crates listed below
    python3 .ci/import_layers.py crates/sim   # any crate
    python3 .ci/import_layers.py --self-test  # the checker on fake crates
"""

import os
import re
import sys
import tempfile

# The crates held to it (extend as crates lose their circles).
CRATES = ["crates/sym", "crates/mech", "crates/model", "crates/sim", "crates/pipeline", "crates/analysis", "crates/report", "crates/sweep", "crates/codegen", "crates/cli"]

ROOTS = ("lib.rs", "main.rs")


def strip_comments_and_strings(text):
    """The code of a Rust file with comments and string/char literals blanked."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if text.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif text.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    i += 1
        elif c == "r" and re.match(r'r#*"', text[i:i + 10]) and not (i and (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'r(#*)"', text[i:])
            end = '"' + m.group(1)
            j = text.find(end, i + len(m.group(0)))
            i = n if j < 0 else j + len(end)
            out.append('""')
        elif c == '"':
            i += 1
            while i < n and text[i] != '"':
                i += 2 if text[i] == "\\" else 1
            i += 1
            out.append('""')
        elif c == "'" and re.match(r"'(\\.|[^\\'])'", text[i:i + 4]) or text.startswith("'\\u{", i):
            j = text.find("'", i + 2)
            i = j + 1
            out.append("' '")
        else:
            out.append(c)
            i += 1
    return "".join(out)


def without_test_modules(code):
    """The code without its `#[cfg(test)] mod … { … }` blocks: tests are no layer."""
    while True:
        m = re.search(r"#\[cfg\(test\)\]\s*(?:pub\s+)?mod\s+\w+\s*\{", code)
        if not m:
            return code
        depth, i = 1, m.end()
        while i < len(code) and depth:
            depth += code[i] == "{"
            depth -= code[i] == "}"
            i += 1
        code = code[:m.start()] + code[i:]


def code_of(file):
    """A source file's code: comments, literals and test modules left out."""
    with open(file, encoding="utf-8") as f:
        return without_test_modules(strip_comments_and_strings(f.read()))


def expand_use(tree):
    """`a::{b, c::{d, e}}` -> ['a::b', 'a::c::d', 'a::c::e'] (aliases dropped)."""
    tree = re.sub(r"\s+", "", tree)
    tree = re.sub(r"as\w+", "", tree.replace("::*", ""))
    depth, start = 0, None
    for i, ch in enumerate(tree):
        if ch == "{":
            if depth == 0:
                start = i
            depth += 1
        elif ch == "}":
            depth -= 1
            if depth == 0:
                prefix, inner, rest = tree[:start], tree[start + 1:i], tree[i + 1:]
                parts, d, cur = [], 0, ""
                for c2 in inner:
                    if c2 == "," and d == 0:
                        parts.append(cur)
                        cur = ""
                        continue
                    d += c2 == "{"
                    d -= c2 == "}"
                    cur += c2
                parts.append(cur)
                out = []
                for p in parts:
                    if p:
                        out.extend(expand_use(prefix + p + rest))
                return [o.rstrip(":") for o in out]
    return [tree.rstrip(":")]


class Crate:
    def __init__(self, path):
        self.src = os.path.join(path, "src")
        self.modules = {}  # module path (tuple) -> file
        root = next((r for r in ROOTS if os.path.exists(os.path.join(self.src, r))), None)
        if root is None:
            raise SystemExit(f"{path}: no src/lib.rs or src/main.rs")
        self.root = os.path.join(self.src, root)
        self.walk((), self.root)
        self.reexports = {}  # name re-exported at the root -> module path
        for path_ in self.uses(self.root):
            parts = path_.split("::")
            if len(parts) >= 2 and parts[0] not in ("std", "core", "alloc"):
                mod = tuple(p for p in parts[:-1] if p != "crate")
                if mod in self.modules:
                    self.reexports[parts[-1]] = mod

    def walk(self, module, file):
        self.modules[module] = file
        code = code_of(file)
        here = os.path.dirname(file)
        if module and os.path.basename(file) not in ("mod.rs",) + ROOTS:
            here = os.path.join(here, module[-1])
        for name in re.findall(r"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+(\w+)\s*;", code, re.M):
            for cand in (os.path.join(here, name + ".rs"), os.path.join(here, name, "mod.rs")):
                if os.path.exists(cand):
                    self.walk(module + (name,), cand)
                    break

    def uses(self, file):
        code = code_of(file)
        out = []
        for m in re.finditer(r"\buse\s+([^;]+);", code):
            out.extend(expand_use(m.group(1)))
        return out

    def inline_paths(self, file):
        code = code_of(file)
        code = re.sub(r"\buse\s+[^;]+;", "", code)
        return [m.group(0) for m in re.finditer(r"\b(?:crate|super|self)(?:::\w+)+", code)]

    def resolve(self, module, is_dir_module, path):
        """The module a path from `module` reaches, and the name it names there."""
        parts = path.split("::")
        if parts[0] == "crate":
            base, parts = (), parts[1:]
        elif parts[0] in ("super", "self"):
            # inside foo.rs / foo/mod.rs, `self` is foo and `super` its parent
            base = module
            while parts and parts[0] in ("super", "self"):
                if parts[0] == "super":
                    base = base[:-1]
                parts = parts[1:]
        else:
            # a path relative to the current module (`use pin::turn` in a mod.rs)
            if module + (parts[0],) in self.modules:
                base = module
            else:
                return None
        reach = base
        for p in parts:
            if reach + (p,) in self.modules:
                reach = reach + (p,)
            else:
                break
        if reach == ():
            name = parts[0] if parts else None
            if name in self.reexports:
                return self.reexports[name], name
            return None
        rest = parts[len(reach) - len(base):] if len(reach) >= len(base) else parts
        return reach, (rest[0] if rest else reach[-1])

    def graph(self):
        edges = {}  # file -> {file: set(names)}
        for module, file in self.modules.items():
            if file == self.root:
                continue
            is_dir = os.path.basename(file) == "mod.rs"
            paths = self.uses(file) + self.inline_paths(file)
            for p in paths:
                first = p.split("::")[0]
                if first in ("std", "core", "alloc") or (first not in ("crate", "super", "self") and module + (first,) not in self.modules):
                    continue
                r = self.resolve(module, is_dir, p)
                if r is None:
                    continue
                target, name = r
                tfile = self.modules.get(target)
                if tfile is None or tfile == file or tfile == self.root:
                    continue
                edges.setdefault(file, {}).setdefault(tfile, set()).add(name)
        return edges


def circles(edges):
    """The strongly connected components with more than one file (Tarjan)."""
    index, low, on, stack, out, counter = {}, {}, set(), [], [], [0]
    nodes = sorted(set(edges) | {t for e in edges.values() for t in e})

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, {})):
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
    for v in nodes:
        if v not in index:
            visit(v)
    return out


def cycle_in(comp, edges):
    """One loop through the component, as a list of files from its first."""
    members = set(comp)
    start = comp[0]
    prev = {start: None}
    queue = [start]
    while queue:
        v = queue.pop(0)
        for w in sorted(edges.get(v, {})):
            if w not in members:
                continue
            if w == start:
                path = [v]
                while prev[path[-1]] is not None:
                    path.append(prev[path[-1]])
                return list(reversed(path)) + [start]
            if w not in prev:
                prev[w] = v
                queue.append(w)
    return comp + [start]


def check(crate_dir, out=sys.stdout):
    crate = Crate(crate_dir)
    edges = crate.graph()
    found = circles(edges)
    rel = lambda f: os.path.relpath(f)
    for comp in found:
        loop = cycle_in(comp, edges)
        print(f"{crate_dir}: import circle: " + " -> ".join(rel(f) for f in loop), file=out)
        for a, b in zip(loop, loop[1:]):
            names = ", ".join(sorted(edges[a][b]))
            print(f"    {rel(a)} uses {names} of {rel(b)}", file=out)
        if len(comp) > len(loop) - 1:
            print("    (in one circle with " + ", ".join(rel(f) for f in comp if f not in loop) + ")", file=out)
    return not found


def self_test():
    def crate(files):
        d = tempfile.mkdtemp(prefix="import-layers-")
        for name, text in files.items():
            p = os.path.join(d, "src", name)
            os.makedirs(os.path.dirname(p), exist_ok=True)
            with open(p, "w") as f:
                f.write(text)
        return d

    import io
    quiet = io.StringIO()
    # a -> b -> a through a use and an inline path
    bad = crate({
        "lib.rs": "mod a;\nmod b;\npub use a::Thing;\n",
        "a.rs": "use crate::b::other;\npub struct Thing;\n",
        "b.rs": "pub fn other() -> crate::a::Thing { crate::a::Thing }\n",
    })
    assert not check(bad, quiet), "a two-file circle must fail"
    assert "a.rs -> " in quiet.getvalue() and "b.rs" in quiet.getvalue(), quiet.getvalue()
    # layers: c uses b uses a; a names c only in a comment, a string and a doc link
    good = crate({
        "lib.rs": "mod a;\nmod b;\nmod c;\npub use a::Base;\n",
        "a.rs": "//! see [`c`](crate::c::top)\npub struct Base; // crate::c::top\nconst S: &str = \"crate::c::top\";\n",
        "b.rs": "use crate::Base;\npub fn mid(_: Base) {}\n",
        "c.rs": "use crate::{a::Base, b::mid};\npub fn top() { mid(Base) }\n",
    })
    assert check(good, quiet), quiet.getvalue()
    # a re-export through the crate root still closes a circle; so does super::
    via_root = crate({
        "lib.rs": "mod a;\nmod b;\npub use b::B;\n",
        "a.rs": "pub struct A;\npub fn f(_: crate::B) {}\n",
        "b.rs": "use crate::a::A;\npub struct B(A);\n",
        "k/mod.rs": "",
    })
    assert not check(via_root, quiet)
    nested = crate({
        "lib.rs": "mod outer;\n",
        "outer/mod.rs": "mod inner;\npub use inner::I;\npub fn helper() {}\n",
        "outer/inner.rs": "use super::helper;\npub struct I;\nfn g() { helper() }\n",
    })
    assert not check(nested, quiet), "mod.rs <-> its child through super:: is a circle"
    # a test module may use anything
    tested = crate({
        "lib.rs": "mod a;\nmod b;\n",
        "a.rs": "pub fn a() {}\n#[cfg(test)]\nmod tests {\n    use crate::b::b;\n    fn t() { if true { b() } }\n}\n",
        "b.rs": "use crate::a::a;\npub fn b() { a() }\n",
    })
    assert check(tested, quiet), quiet.getvalue()
    print("import_layers self-test: ok")


def main(argv):
    if argv[1:] == ["--self-test"]:
        self_test()
        return 0
    crates = argv[1:] or CRATES
    here = os.path.dirname(os.path.abspath(__file__))
    os.chdir(os.path.dirname(here))
    ok = all([check(c) for c in crates])
    if ok:
        print("no import circle in " + ", ".join(crates))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
