"""Shared fixtures of the Python tests (run from ctest, label `python`; see python/CMakeLists.txt).

ctest sets PYTHONPATH to the build tree's package, RAILVIB_BINARY to the CLI and
RAILVIB_SOURCE_DIR to the source tree. The tests compare the module with the CLI, so both
run in one private Green's-function cache directory per test file (as the C++ CLI tests
do, tests/support/cli_runner.hpp): nothing outside it is read or written, and the CLI's
tables are the ones the module then reads.
"""

import json
import os
import shlex
import shutil
import subprocess
import tempfile

import pytest

_cache = tempfile.mkdtemp(prefix="railvib-pytest-cache-")
os.environ["RAILVIB_CACHE_DIR"] = _cache  # before railvib computes anything

SOURCE_DIR = os.environ.get("RAILVIB_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
BINARY = os.environ.get("RAILVIB_BINARY", os.path.join(SOURCE_DIR, "build", "railvib"))
ONE_BOGIE = os.path.join(SOURCE_DIR, "tests", "data", "thalys_one_bogie.toml")

# Both paths run the same C++ code on the same inputs, and the CLI's JSON and CSV write
# doubles in their shortest round-trip form, so the values agree exactly unless the
# computation differs; 1e-12 (relative) leaves room for summation order alone (e.g. a
# different thread count splitting a parallel reduction), never for a different result.
ROUNDOFF = 1e-12


def pytest_unconfigure(config):
    shutil.rmtree(_cache, ignore_errors=True)


class Cli:
    """Runs the railvib binary with the test's cache directory."""

    def __call__(self, args, check=True):
        cmd = [BINARY] + (shlex.split(args) if isinstance(args, str) else list(args))
        r = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ))
        if check and r.returncode != 0:
            raise AssertionError(f"{' '.join(cmd)} exited {r.returncode}:\n{r.stderr}")
        return r

    def json(self, args):
        return json.loads(self(args).stdout)


@pytest.fixture(scope="session")
def cli():
    assert os.path.exists(BINARY), f"the railvib binary {BINARY} (set RAILVIB_BINARY)"
    return Cli()


def close(a, b, rel=ROUNDOFF):
    """a == b to round-off (relative; exact zeros must match)."""
    return a == b or abs(a - b) <= rel * max(abs(a), abs(b))


def assert_close_tree(py, ref, path="", rel=ROUNDOFF, skip=()):
    """Compares nested dicts/lists of numbers and strings (JSON-like) to round-off."""
    if isinstance(ref, dict):
        assert isinstance(py, dict), path
        assert set(py) == set(ref), f"{path}: keys {sorted(set(py) ^ set(ref))} differ"
        for k in ref:
            if k in skip:
                continue
            assert_close_tree(py[k], ref[k], f"{path}.{k}", rel, skip)
    elif isinstance(ref, list):
        assert len(py) == len(ref), f"{path}: length {len(py)} != {len(ref)}"
        for i, (a, b) in enumerate(zip(py, ref)):
            assert_close_tree(a, b, f"{path}[{i}]", rel, skip)
    elif isinstance(ref, bool) or ref is None or isinstance(ref, str):
        assert py == ref, f"{path}: {py!r} != {ref!r}"
    else:
        assert close(float(py), float(ref), rel), f"{path}: {py!r} != {ref!r}"
