#!/usr/bin/env python3
"""The layering check (scripts/check_layers.py) on tiny trees: it passes a tree whose
includes follow the layers file and fails, naming file, line, include and rule, on each
kind of include against it (upward, sideways, relative into another layer), on a folder
that is not a layer and on a layers file with a cycle or an unknown layer.

    tests/layering/test_check_layers.py <path to scripts/check_layers.py>
"""
import os
import subprocess
import sys
import tempfile

CHECKER = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "check_layers.py")

LAYERS = """# bottom first
core:
track: core
soil: core
site: track soil
screening: site
timedomain: site
comparison: screening timedomain
io: comparison
oracles: core
validation: comparison oracles
"""

failures = []


def expect(cond, what):
    if not cond:
        failures.append(what)
        print("FAILED: " + what, file=sys.stderr)


def tree(files, layers=LAYERS):
    d = tempfile.mkdtemp(prefix="railvib_layers_")
    os.makedirs(os.path.join(d, "cmake"))
    with open(os.path.join(d, "cmake", "layers.txt"), "w") as f:
        f.write(layers)
    for rel, text in files.items():
        p = os.path.join(d, rel)
        os.makedirs(os.path.dirname(p), exist_ok=True)
        with open(p, "w") as f:
            f.write(text)
    return d


def run(root):
    r = subprocess.run([sys.executable, CHECKER, "--root", root], capture_output=True, text=True)
    return r.returncode, r.stdout + r.stderr


GOOD = {
    "include/railvib/core/types.hpp": "#pragma once\n#include <vector>\n",
    "include/railvib/track/track.hpp": '#pragma once\n#include "railvib/core/types.hpp"\n',
    "include/railvib/site/site.hpp": '#pragma once\n#include "railvib/track/track.hpp"\n#include "railvib/soil/soil.hpp"\n',
    "include/railvib/soil/soil.hpp": "#pragma once\n",
    "include/railvib/screening/screening.hpp": '#pragma once\n#include "railvib/site/site.hpp"\n',
    "src/screening/detail.hpp": "#pragma once\n",
    "src/screening/screening.cpp": '#include "railvib/screening/screening.hpp"\n#include "detail.hpp"\n'
                                   '#include "railvib/core/types.hpp"\n',
    "include/railvib/timedomain/run.hpp": '#pragma once\n#include "railvib/site/site.hpp"\n',
    "src/comparison/compare.cpp": '#include "railvib/screening/screening.hpp"\n#include "railvib/timedomain/run.hpp"\n',
    # A layer kept with the tests (tests/oracles/, included as "oracles/..."), and a layer
    # of private headers only (src/validation/), used from above.
    "tests/oracles/exact.hpp": '#pragma once\n#include "railvib/core/types.hpp"\n',
    "tests/support/runner.hpp": "#pragma once\n",
    "src/validation/runner.hpp": '#pragma once\n#include "oracles/exact.hpp"\n',
    "src/validation/runner.cpp": '#include "validation/runner.hpp"\n#include "railvib/comparison/compare.hpp"\n',
    "include/railvib/io/presets.hpp": '#pragma once\n#include "railvib/comparison/compare.hpp"\n',
    "include/railvib/comparison/compare.hpp": "#pragma once\n",
    # The test tiers: a unit test includes its layer, those below, the oracles and the
    # tests' helpers; an integration test up to io.
    "tests/unit/track/track_util.hpp": '#pragma once\n#include "railvib/track/track.hpp"\n',
    "tests/unit/track/test_track.cpp": '#include "railvib/core/types.hpp"\n#include "railvib/track/track.hpp"\n'
                                       '#include "oracles/exact.hpp"\n#include "support/runner.hpp"\n#include "track_util.hpp"\n',
    "tests/unit/cli/test_cli.cpp": '#include "support/runner.hpp"\n',
    "tests/integration/track/test_track_io.cpp": '#include "railvib/io/presets.hpp"\n#include "unit/track/track_util.hpp"\n',
}

# A tree that follows the layering passes.
rc, out = run(tree(GOOD))
expect(rc == 0, f"a clean tree passes (rc {rc}): {out}")

# Sideways: one path includes the other.
bad = dict(GOOD)
bad["include/railvib/timedomain/run.hpp"] = '#pragma once\n#include <cstdint>\n\n#include "railvib/screening/screening.hpp"\n'
rc, out = run(tree(bad))
expect(rc == 1, f"a sideways include fails with status 1 (rc {rc})")
expect("include/railvib/timedomain/run.hpp:4:" in out, f"it names the file and line: {out}")
expect('#include "railvib/screening/screening.hpp"' in out, f"it names the include: {out}")
expect("sideways from timedomain to screening" in out, f"it names the rule broken: {out}")
expect("'timedomain: site'" in out, f"it quotes the layers line: {out}")

# Upward: a physics layer includes the site above it.
bad = dict(GOOD)
bad["src/track/track.cpp"] = '#include "railvib/track/track.hpp"\n#include "railvib/site/site.hpp"\n'
rc, out = run(tree(bad))
expect(rc == 1 and "src/track/track.cpp:2:" in out and "upward from track to site" in out,
       f"an upward include fails (rc {rc}): {out}")

# Sideways within one level: track includes soil.
bad = dict(GOOD)
bad["include/railvib/track/track.hpp"] = '#pragma once\n#include "railvib/soil/soil.hpp"\n'
rc, out = run(tree(bad))
expect(rc == 1 and "sideways from track to soil" in out, f"track -> soil fails (rc {rc}): {out}")

# A relative include into another layer's private header.
bad = dict(GOOD)
bad["src/timedomain/run.cpp"] = '#include "../screening/detail.hpp"\n'
rc, out = run(tree(bad))
expect(rc == 1 and "src/timedomain/run.cpp:1:" in out and "from timedomain to screening" in out,
       f"a relative include into another layer fails (rc {rc}): {out}")

# Only the bad line is reported: two violations, two lines.
bad = dict(GOOD)
bad["src/site/site.cpp"] = ('#include "railvib/site/site.hpp"\n#include "railvib/screening/screening.hpp"\n'
                            '#include "railvib/comparison/compare.hpp"\n')
rc, out = run(tree(bad))
expect(rc == 1 and "src/site/site.cpp:2:" in out and "src/site/site.cpp:3:" in out and "src/site/site.cpp:1:" not in out
       and "2 include(s) against the layering" in out, f"each violation once, the good line not (rc {rc}): {out}")

# A folder that is not in the layering, and an include that resolves to nothing.
bad = dict(GOOD)
bad["src/study/study.cpp"] = '#include "railvib/core/types.hpp"\n'
rc, out = run(tree(bad))
expect(rc == 2 and "'study' is not a layer" in out, f"an unknown folder fails (rc {rc}): {out}")
bad = dict(GOOD)
bad["src/core/x.cpp"] = '#include "nowhere.hpp"\n'
rc, out = run(tree(bad))
expect(rc == 2 and "cannot be resolved" in out, f"an unresolvable include fails (rc {rc}): {out}")

# The oracles are a layer though they live in tests/: one of them including a layer above
# fails, and so does a physics layer including an oracle (found through tests/), or a
# layer including test code that is no layer (tests/support/).
bad = dict(GOOD)
bad["tests/oracles/exact.hpp"] = '#pragma once\n#include "railvib/screening/screening.hpp"\n'
rc, out = run(tree(bad))
expect(rc == 1 and "tests/oracles/exact.hpp:2:" in out and "sideways from oracles to screening" in out,
       f"an oracle including a layer above it fails (rc {rc}): {out}")
bad = dict(GOOD)
bad["src/track/track.cpp"] = '#include "oracles/exact.hpp"\n'
rc, out = run(tree(bad))
expect(rc == 1 and "src/track/track.cpp:1:" in out and "sideways from track to oracles" in out,
       f"the physics including an oracle fails (rc {rc}): {out}")
bad = dict(GOOD)
bad["src/validation/runner.cpp"] = '#include "support/runner.hpp"\n'
rc, out = run(tree(bad))
expect(rc == 2 and "resolves outside the layers" in out, f"an include of tests/support fails (rc {rc}): {out}")

# The test tiers: a unit test reaching a layer beside or above its own fails, naming the
# way out; so does one of a folder that is no layer (the CLI's) including any layer, and
# an integration test reaching above io.
bad = dict(GOOD)
bad["tests/unit/track/test_track.cpp"] = '#include "railvib/track/track.hpp"\n#include "railvib/screening/screening.hpp"\n'
rc, out = run(tree(bad))
expect(rc == 1 and "tests/unit/track/test_track.cpp:2:" in out and "a unit test of 'track'" in out
       and "tests/integration/" in out, f"a unit test including a layer above its own fails (rc {rc}): {out}")
bad = dict(GOOD)
bad["tests/unit/cli/test_cli.cpp"] = '#include "railvib/core/types.hpp"\n'
rc, out = run(tree(bad))
expect(rc == 1 and "tests/unit/cli/test_cli.cpp:1:" in out, f"a CLI unit test including a layer fails (rc {rc}): {out}")
bad = dict(GOOD)
bad["tests/integration/track/test_track_io.cpp"] = '#include "validation/runner.hpp"\n'
rc, out = run(tree(bad))
expect(rc == 1 and "an integration test may include only io" in out,
       f"an integration test including above io fails (rc {rc}): {out}")

# A layers file naming a layer before it is listed (which is also how a cycle shows).
rc, out = run(tree(GOOD, LAYERS.replace("core:\n", "core: comparison\n")))
expect(rc == 2 and "not listed above it" in out, f"a cycle in the layers file fails (rc {rc}): {out}")

if failures:
    print(f"{len(failures)} check(s) failed", file=sys.stderr)
    sys.exit(1)
print("check_layers.py: all checks passed")
