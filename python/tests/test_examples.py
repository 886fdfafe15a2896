"""examples/whatif.py runs and says what the module computes (the example cannot rot)."""

import os
import subprocess
import sys

import pytest

import railvib
from conftest import SOURCE_DIR


def test_whatif_example_sweeps_and_plots(tmp_path):
    pytest.importorskip("matplotlib")  # the example's plot; installed by scripts/install-deps.sh
    out = tmp_path / "whatif.png"
    script = os.path.join(SOURCE_DIR, "examples", "whatif.py")
    r = subprocess.run([sys.executable, script, "--k1-factors", "0.5,1", "--mw-factors", "1", "--speed-kmh", "100",
                        "--out", str(out)], capture_output=True, text=True, env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # Its table row for the preset (k1 x 1, m_w x 1) is the screening's PPV/N at 10 m.
    res = railvib.Screening("mevergnies").run("thalys", speed_m_per_s=100 / 3.6, distances_m=[5, 10, 20, 40],
                                             track_spectra=False)
    veh = railvib.load_vehicle("thalys")
    k1 = veh.bogie_types[0].primary_stiffness_N_per_m
    line = next(x for x in r.stdout.splitlines() if x.split()[:1] == [f"{k1 / 1e6:.3f}"])
    printed = 0.5e-4 * 1.001  # the table prints PPV/N in (um/s)/kN with 4 decimals
    assert float(line.split()[2]) == pytest.approx(res.ppv_per_axle_load_m_per_s_per_N[1] * 1e9, abs=printed)
