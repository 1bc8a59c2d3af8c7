#!/usr/bin/env python3
"""check_layers.py - the library's layers and the absence of cycles, checked.

    python3 scripts/check_layers.py SRCDIR [BUILDDIR]

1. Includes: a file in src/LAYER/ includes only headers of its own layer or
   of an earlier one (LAYERS below, earliest first), always as "layer/x.h";
   cli/ includes only the public header and its own headers.
2. Symbols (with BUILDDIR): from `nm` of the compiled objects, file A
   depends on file B when A uses a global symbol that B defines.  The graph
   of the library's files and the graph of the program's files must each be
   free of cycles (a strongly connected component of more than one file is
   reported with its edges), and a dependency must not point to a later
   layer either.
3. Prefixes (with BUILDDIR): a global symbol the library defines that is not
   in the public header (LG_API) must not begin with the prefix of a public
   object (lg_system_, lg_modes_, lg_flutter_, ...: the first two words of
   the LG_API names), so that the API and the internals never share a name
   space.

Exit 0 when all holds, 1 with one line per finding otherwise.
docs/internals.md explains the layers; keep LAYERS and it in step.
"""
import collections
import os
import re
import subprocess
import sys

# Earliest first: a layer may use itself and those before it.
LAYERS = ["base", "num", "sym", "model", "mech", "lang", "exec", "api"]
RANK = {name: i for i, name in enumerate(LAYERS)}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def source_files(root, sub, exts=(".c", ".h", ".inc")):
    top = os.path.join(root, sub)
    for dirpath, _, names in os.walk(top):
        for name in sorted(names):
            if name.endswith(exts):
                yield os.path.join(dirpath, name)


def layer_of(srcdir, path):
    rel = os.path.relpath(path, os.path.join(srcdir, "src"))
    parts = rel.split(os.sep)
    return parts[0] if len(parts) == 2 else None


def check_includes(srcdir):
    problems = []
    for path in source_files(srcdir, "src"):
        rel = os.path.relpath(path, srcdir)
        layer = layer_of(srcdir, path)
        if layer not in RANK:
            problems.append(f"{rel}: not in a layer folder ({', '.join(LAYERS)})")
            continue
        with open(path, encoding="utf-8", errors="replace") as fh:
            text = fh.read()
        for inc in INCLUDE.findall(text):
            if inc == "lagrange.h":
                continue
            head = inc.split("/")[0]
            if "/" not in inc or head not in RANK:
                problems.append(f'{rel}: #include "{inc}" is not "layer/header.h"')
            elif RANK[head] > RANK[layer]:
                problems.append(f'{rel}: #include "{inc}": layer {layer} may not use '
                                f"the later layer {head}")
    for path in source_files(srcdir, "cli"):
        rel = os.path.relpath(path, srcdir)
        with open(path, encoding="utf-8", errors="replace") as fh:
            for inc in INCLUDE.findall(fh.read()):
                if "/" in inc or not (inc == "lagrange.h" or
                                      os.path.exists(os.path.join(srcdir, "cli", inc))):
                    problems.append(f'{rel}: #include "{inc}": the program sees only '
                                    "include/lagrange.h and cli/")
    return problems


def objects(builddir, target, srcdir, sub):
    """{source path relative to srcdir: object path} for one CMake target."""
    found = {}
    top = os.path.join(builddir, "CMakeFiles", target + ".dir")
    for dirpath, _, names in os.walk(top):
        for name in names:
            if name.endswith(".c.o"):
                obj = os.path.join(dirpath, name)
                rel = os.path.relpath(obj, top)[:-2]      # drop ".o"
                # An object whose source is gone (a renamed module) is stale
                # in an old build tree: not part of the library any more.
                if rel.startswith(sub + os.sep) and os.path.exists(os.path.join(srcdir, rel)):
                    found[rel] = obj
    return found


def symbol_table(objs):
    defines, uses = {}, collections.defaultdict(set)
    for src, obj in objs.items():
        out = subprocess.run(["nm", "-P", obj], capture_output=True, text=True,
                             check=True).stdout
        for line in out.splitlines():
            fields = line.split()
            if len(fields) < 2:
                continue
            name, kind = fields[0], fields[1]
            if kind == "U":
                uses[src].add(name)
            elif kind in "TDBRCVW" and kind.isupper():
                defines[name] = src
    graph = collections.defaultdict(set)
    for src, names in uses.items():
        for name in names:
            owner = defines.get(name)
            if owner and owner != src:
                graph[src].add((owner, name))
    return graph


def strongly_connected(nodes, graph):
    """Tarjan's algorithm, iterative; returns the components of > 1 node."""
    index, low, on_stack, stack, result = {}, {}, set(), [], []
    counter = [0]
    for root in sorted(nodes):
        if root in index:
            continue
        work = [(root, iter(sorted(graph.get(root, ()))))]
        index[root] = low[root] = counter[0]; counter[0] += 1
        stack.append(root); on_stack.add(root)
        while work:
            node, edges = work[-1]
            advanced = False
            for succ, _ in edges:
                if succ not in index:
                    index[succ] = low[succ] = counter[0]; counter[0] += 1
                    stack.append(succ); on_stack.add(succ)
                    work.append((succ, iter(sorted(graph.get(succ, ())))))
                    advanced = True
                    break
                if succ in on_stack:
                    low[node] = min(low[node], index[succ])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                comp = []
                while True:
                    top = stack.pop(); on_stack.discard(top); comp.append(top)
                    if top == node:
                        break
                if len(comp) > 1:
                    result.append(sorted(comp))
    return result


def check_symbols(srcdir, builddir, target, sub):
    objs = objects(builddir, target, srcdir, sub)
    if not objs:
        return [f"{builddir}: no objects of target {target} (build first)"]
    graph = symbol_table(objs)
    problems = []
    for comp in strongly_connected(objs.keys(), graph):
        members = set(comp)
        edges = sorted(f"{a} -> {b} ({n})" for a in comp for b, n in graph.get(a, ())
                       if b in members)
        shown = "; ".join(edges[:12]) + (" ..." if len(edges) > 12 else "")
        problems.append(f"cycle among {', '.join(comp)}: {shown}")
    if sub == "src":
        for a in sorted(graph):
            la = a.split(os.sep)[1]
            for b, name in sorted(graph[a]):
                lb = b.split(os.sep)[1]
                if RANK.get(lb, -1) > RANK.get(la, -1):
                    problems.append(f"{a} uses {name} of the later layer {lb} ({b})")
    return problems


PUBLIC_NAME = re.compile(r"\bLG_API\b[^;{]*?\b(lg_[a-z0-9_]+)\s*\(")


def check_prefixes(srcdir, builddir):
    with open(os.path.join(srcdir, "include", "lagrange.h"), encoding="utf-8") as fh:
        public = set(PUBLIC_NAME.findall(fh.read()))
    prefixes = {"_".join(name.split("_")[:2]) + "_" for name in public
                if name.count("_") >= 2}
    objs = objects(builddir, "lagrange_objects", srcdir, "src")
    problems = []
    for src, obj in sorted(objs.items()):
        out = subprocess.run(["nm", "-P", "--defined-only", obj], capture_output=True,
                             text=True, check=True).stdout
        for line in out.splitlines():
            fields = line.split()
            if len(fields) < 2 or not fields[1].isupper() or fields[0] in public:
                continue
            hit = next((p for p in sorted(prefixes) if fields[0].startswith(p)), None)
            if hit:
                problems.append(f"{src}: the internal {fields[0]} has the public prefix "
                                f"{hit} (rename the module's prefix)")
    return problems


def main(argv):
    if len(argv) not in (2, 3):
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    srcdir = argv[1]
    problems = check_includes(srcdir)
    if len(argv) == 3:
        problems += check_symbols(srcdir, argv[2], "lagrange_objects", "src")
        problems += check_symbols(srcdir, argv[2], "lagrange", "cli")
        problems += check_prefixes(srcdir, argv[2])
    for p in problems:
        print("check_layers: " + p)
    print(f"check_layers: {len(problems)} finding(s); layers {' < '.join(LAYERS)}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
