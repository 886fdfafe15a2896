#!/usr/bin/env python3
"""Check every #include of the library against the written layering (cmake/layers.txt).

    scripts/check_layers.py [--root DIR] [--layers FILE]

Scans include/railvib/<layer>/, src/<layer>/, the test code that is a layer of its own
(tests/oracles/: the oracles, kept with the tests and not installed), (if the
layering lists `python`) python/src/, and the two test tiers (tests/CMakeLists.txt):
a file of tests/unit/<sub>/ may include what layer <sub> may (nothing of railvib if
<sub> is no layer, as the CLI's tests, which run the executable) and the oracles; one of
tests/integration/<sub>/ what io may and the oracles. Both may include the tests' own
helpers (tests/support/, tests/unit/**.hpp). An include of "railvib/<layer>/..." belongs to
<layer>; any other quoted include is resolved like the compiler does (the including
file's folder, then src/, include/ and tests/, then a unique file name among the
src/<layer>/ folders) and belongs to the layer of the file it finds. A file may include its own layer and the layers below it
(the transitive closure of layers.txt). Each include against that is reported with
file, line, the include and the rule it breaks; the exit status is then 1 (2 for a
broken layers file or an include that cannot be resolved).
"""
import argparse
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')
SOURCE_SUFFIXES = (".hpp", ".h", ".cpp", ".cc", ".ipp", ".inc")


def read_layers(path):
    """{layer: [direct deps]} in file order; raises ValueError on a malformed file."""
    deps = {}
    with open(path) as f:
        for num, raw in enumerate(f, 1):
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            if ":" not in line:
                raise ValueError(f"{path}:{num}: expected '<layer>: <deps>', got '{raw.strip()}'")
            name, rest = line.split(":", 1)
            name = name.strip()
            if not re.fullmatch(r"[a-z][a-z0-9_]*", name):
                raise ValueError(f"{path}:{num}: bad layer name '{name}'")
            if name in deps:
                raise ValueError(f"{path}:{num}: layer '{name}' listed twice")
            below = rest.split()
            for d in below:
                if d not in deps:
                    raise ValueError(f"{path}:{num}: '{name}' uses '{d}', which is not listed above it "
                                     "(layers are listed bottom first, so this also excludes cycles)")
            deps[name] = below
    return deps


def closure(deps):
    """{layer: set of layers it may include, itself included}."""
    out = {}
    for name, below in deps.items():  # bottom first: every dep's closure is known
        s = {name}
        for d in below:
            s |= out[d]
        out[name] = s
    return out


# Layers whose folder lies under tests/ (test code that `railvib validate` uses too):
# tests/<layer>/, included as "<layer>/...". Every other folder of tests/ is no layer.
TEST_LAYERS = ("oracles",)


def layer_of(root, path):
    """The layer a file belongs to, from its path relative to root, or None."""
    rel = os.path.relpath(path, root).split(os.sep)
    if len(rel) >= 4 and rel[0] == "include" and rel[1] == "railvib":
        return rel[2]
    if len(rel) >= 3 and rel[0] == "tests" and rel[1] in TEST_LAYERS:
        return rel[1]
    if len(rel) >= 3 and rel[0] == "src":
        return rel[1]
    if len(rel) >= 3 and rel[0] == "python" and rel[1] == "src":
        return "python"
    return None


def scanned_files(root, layers):
    dirs = []
    for base in (os.path.join(root, "include", "railvib"), os.path.join(root, "src")):
        if os.path.isdir(base):
            dirs += [os.path.join(base, d) for d in sorted(os.listdir(base)) if os.path.isdir(os.path.join(base, d))]
    dirs += [os.path.join(root, "tests", t) for t in TEST_LAYERS if os.path.isdir(os.path.join(root, "tests", t))]
    if "python" in layers and os.path.isdir(os.path.join(root, "python", "src")):
        dirs.append(os.path.join(root, "python", "src"))
    for d in dirs:
        for dirpath, _, files in os.walk(d):
            for f in sorted(files):
                if f.endswith(SOURCE_SUFFIXES):
                    yield os.path.join(dirpath, f)


def resolve(root, path, inc):
    """The file a quoted include names, or None."""
    candidates = [os.path.join(os.path.dirname(path), inc), os.path.join(root, "src", inc),
                  os.path.join(root, "include", inc), os.path.join(root, "tests", inc)]
    for c in candidates:
        if os.path.isfile(c):
            return os.path.normpath(c)
    src = os.path.join(root, "src")
    found = []
    if os.path.isdir(src) and "/" not in inc:
        for d in sorted(os.listdir(src)):
            c = os.path.join(src, d, inc)
            if os.path.isfile(c):
                found.append(os.path.normpath(c))
    return found[0] if len(found) == 1 else None


# The test tiers (tests/CMakeLists.txt): the layer whose closure an integration test may
# include, and the test code every test may include.
INTEGRATION_TOP = "io"
TEST_HELPERS = ("support", "unit")


def test_files(root):
    """(path, tier, subsystem) of the tests of tests/unit/<sub>/ and tests/integration/<sub>/."""
    for tier in ("unit", "integration"):
        base = os.path.join(root, "tests", tier)
        if not os.path.isdir(base):
            continue
        for sub in sorted(os.listdir(base)):
            d = os.path.join(base, sub)
            if not os.path.isdir(d):
                continue
            for dirpath, _, files in os.walk(d):
                for f in sorted(files):
                    if f.endswith(SOURCE_SUFFIXES):
                        yield os.path.join(dirpath, f), tier, sub


def is_test_helper(root, path):
    rel = os.path.relpath(path, root).split(os.sep)
    return len(rel) >= 3 and rel[0] == "tests" and rel[1] in TEST_HELPERS and path.endswith((".hpp", ".h"))


def check(root, layers_file):
    """Returns (violations, problems): lists of messages."""
    deps = read_layers(layers_file)
    allowed = closure(deps)
    violations, problems = [], []
    files = [(path, layer_of(root, path), None) for path in scanned_files(root, deps)]
    for path, tier, sub in test_files(root):
        may = set(allowed.get("oracles", set()))
        if tier == "unit" and sub not in deps:
            may = set()  # e.g. the CLI's tests: they link no layer
            rule = f"a unit test of '{sub}' (no layer) may include no layer"
        elif tier == "unit":
            may |= allowed.get(sub, set())
            rule = f"a unit test of '{sub}' may include only {sub}, the layers below it and the oracles"
        else:
            may |= allowed.get(INTEGRATION_TOP, set())
            rule = f"an integration test may include only {INTEGRATION_TOP}, the layers below it and the oracles"
        files.append((path, f"tests/{tier}/{sub}", (may, rule)))
    for path, own, test_rule in files:
        rel = os.path.relpath(path, root)
        if test_rule is None and own not in deps:
            problems.append(f"{rel}: folder '{own}' is not a layer of {os.path.relpath(layers_file, root)}")
            continue
        with open(path, errors="replace") as f:
            for num, line in enumerate(f, 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                kind, inc = m.groups()
                parts = inc.split("/")
                if parts[0] == "railvib" and len(parts) >= 3:
                    target = parts[1]
                elif kind == "<":
                    continue  # a system or third-party header
                else:
                    found = resolve(root, path, inc)
                    if found is None:
                        problems.append(f"{rel}:{num}: #include \"{inc}\" cannot be resolved to a file")
                        continue
                    if test_rule is not None and is_test_helper(root, found):
                        continue
                    target = layer_of(root, found)
                    if target is None:
                        problems.append(f"{rel}:{num}: #include \"{inc}\" resolves outside the layers "
                                        f"({os.path.relpath(found, root)})")
                        continue
                if target not in deps:
                    problems.append(f"{rel}:{num}: #include \"{inc}\": '{target}' is not a layer")
                    continue
                if test_rule is not None:
                    if target not in test_rule[0]:
                        violations.append(f"{rel}:{num}: #include \"{inc}\" reaches layer {target}: {test_rule[1]} "
                                          "(move the test to tests/integration/, or include less)")
                    continue
                if target in allowed[own]:
                    continue
                how = "upward" if own in allowed[target] else "sideways"
                may = ", ".join(sorted(allowed[own] - {own})) or "nothing else"
                violations.append(f"{rel}:{num}: #include \"{inc}\" goes {how} from {own} to {target}: "
                                  f"{own} may include only itself and {may} "
                                  f"({os.path.relpath(layers_file, root)}: '{own}: {' '.join(deps[own])}')")
    return violations, problems


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=os.path.dirname(here), help="the source tree (default: this script's ..)")
    ap.add_argument("--layers", help="the layers file (default: <root>/cmake/layers.txt)")
    a = ap.parse_args()
    layers_file = a.layers or os.path.join(a.root, "cmake", "layers.txt")
    try:
        violations, problems = check(a.root, layers_file)
    except (OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for m in problems + violations:
        print(m, file=sys.stderr)
    if problems:
        return 2
    if violations:
        print(f"{len(violations)} include(s) against the layering", file=sys.stderr)
        return 1
    print("layering: every include follows " + os.path.relpath(layers_file, a.root))
    return 0


if __name__ == "__main__":
    sys.exit(main())
