"""verify and tune on a small fixture (one Thalys bogie, tests/data/thalys_one_bogie.toml,
so that a passage takes about a second) against `railvib verify` and `railvib tune`, and
their Ctrl-C: a KeyboardInterrupt stops the C++ run."""

import _thread
import csv
import json
import math
import threading
import time

import numpy as np
import pytest

import railvib
from conftest import ONE_BOGIE, assert_close_tree, close

# 100 km/h, receivers at 10 and 20 m, a 60 m flexible section with 2 elements per bay:
# the smallest case that still has dynamic loads on the section.
SPEED = 100 / 3.6
VERIFY_ARGS = (f"verify --vehicle {ONE_BOGIE} --speed 100 --distances 10,20 --flexible-length 60 "
               "--elements-per-bay 2 --quiet --json")
WALL_TIMES = ("time_domain_wall_time_s", "ground_wall_time_s", "screening_wall_time_s")


@pytest.fixture(scope="module")
def screening():
    return railvib.Screening("mevergnies")


def test_verify_equals_verify_json(cli, screening):
    ref = cli.json(VERIFY_ARGS)
    fractions = []
    res = railvib.verify(ONE_BOGIE, screening, speed_m_per_s=SPEED, distances_m=[10, 20], flexible_length=60,
                         elements_per_bay=2, progress=fractions.append)
    assert_close_tree(res.summary, ref, skip=WALL_TIMES)
    assert fractions and fractions[-1] == 1.0 and fractions == sorted(fractions)
    # The arrays are the summary's numbers.
    assert np.array_equal(res.ppv_m_per_s, np.abs(res.velocity_m_per_s).max(axis=1))
    assert close(res.ppv_m_per_s[0], ref["receivers"][0]["ppv_m_per_s"])
    # issue 14's format: the receivers are rows per path, the ratios in "comparison".
    assert ref["receivers"][0]["path"] == "time_domain"
    assert np.array_equal(res.ppv_ratio, [c["ppv_ratio"] for c in ref["comparison"]])
    ld = res.level_difference_db
    assert ld.shape == (2, res.band_center_hz.size)
    for r, rec in enumerate(ref["comparison"]):
        for b, x in enumerate(rec["band_level_difference_db"]):
            assert (x is None and math.isnan(ld[r, b])) or close(ld[r, b], x)
    assert res.contact_force_N.shape == (res.record_time_s.size, 2)  # one bogie of the one-rail model: 2 wheels
    assert res.ballast_force_N.shape == (res.record_time_s.size, res.sleeper_x_m.size)
    scr = res.screening
    assert np.array_equal(scr["ppv_m_per_s"], [r["ppv_m_per_s"] for r in ref["receivers"] if r["path"] == "screening"])
    rows = res.to_records("summary")
    assert [r["distance_m"] for r in rows] == [10.0, 20.0] and "ppv_ratio" in rows[0]
    assert len(res.to_records("bands")) == 2 * res.band_center_hz.size


def test_verify_without_comparison_and_its_option_checks(cli, screening):
    ref = cli.json(VERIFY_ARGS + " --no-compare --excitation axle-loads")
    res = railvib.verify(ONE_BOGIE, screening, speed_m_per_s=SPEED, distances_m=[10, 20], flexible_length=60,
                         elements_per_bay=2, compare=False, excitation="axle-loads")
    assert_close_tree(res.summary, ref, skip=WALL_TIMES)
    assert res.screening is None and res.ppv_ratio.size == 0
    with pytest.raises(railvib.ConfigError, match="bands"):
        res.to_records("bands")
    # A value given is checked, never replaced by the default (dt = 0 means "default" in the library).
    with pytest.raises(railvib.ConfigError, match=r"dt = 0 is outside the allowed range"):
        railvib.verify(ONE_BOGIE, screening, speed_m_per_s=SPEED, dt=0.0)
    with pytest.raises(railvib.ConfigError, match=r"train/track settings: dt = 0.01 s is outside the allowed range"):
        railvib.verify(ONE_BOGIE, screening, speed_m_per_s=SPEED, dt=0.01)
    with pytest.raises(TypeError, match="no option 'timestep'"):
        railvib.verify(ONE_BOGIE, screening, speed_m_per_s=SPEED, timestep=1e-4)
    with pytest.raises(railvib.ConfigError, match="speed"):
        railvib.verify(ONE_BOGIE, screening, speed_m_per_s=1.0)


def test_verify_honours_ctrl_c(screening):
    # SIGINT while the run computes: the progress callback (called every few hundred
    # steps, on the main thread) trips Python's SIGINT flag as Ctrl-C does, and the run's
    # next poll (PyErr_CheckSignals) stops it with KeyboardInterrupt.
    fractions = []

    def ctrl_c(f):
        fractions.append(f)
        if len(fractions) == 2:
            _thread.interrupt_main()

    with pytest.raises(KeyboardInterrupt):
        railvib.verify(ONE_BOGIE, screening, speed_m_per_s=SPEED, distances_m=[10], flexible_length=60,
                       elements_per_bay=2, progress=ctrl_c)
    assert 2 <= len(fractions) <= 3 and fractions[-1] < 1.0  # stopped at the next poll, long before the end


TUNE = dict(speeds_m_per_s=[SPEED], distances_m=[10, 20], params=["k1", "d1"], seeds=[1], max_iterations=3)
TUNE_ARGS = f"tune --vehicle {ONE_BOGIE} --speed 100 --distances 10,20 --params k1,d1 --seeds 1 --max-iterations 3 --json"


def test_tune_equals_tune_json(cli, screening):
    r = cli(TUNE_ARGS, check=False)  # exit 1 if 3 iterations do not converge: the report is printed all the same
    assert r.returncode in (0, 1), r.stderr
    ref = json.loads(r.stdout)
    res = railvib.tune(ONE_BOGIE, screening, **TUNE)
    assert_close_tree(res.rows, ref["rows"])
    assert res.evaluations == ref["evaluations"] and res.iterations == ref["iterations"]
    assert res.converged == ref["converged"] and res.vehicle_class == ref["class"] == "passenger"
    assert res.indicator == ref["indicator"] == "band-max"
    assert res.ceres_brief_report == ref["ceres"]
    assert res.constraints_met == ref["constraints_met"] and res.penalty_rounds == ref["penalty_rounds"]
    assert close(res.max_constraint_violation, ref["max_constraint_violation"])
    assert_close_tree(res.start_elasticities, ref["start_elasticities"])
    assert_close_tree(res.significance, ref["significance"])
    assert res.failures == ref["failures"] and res.ok == (r.returncode == 0)
    # The tuned vehicle is a preset with the optimum in it, which loads back.
    tuned = res.tuned_vehicle
    assert tuned["bogie_types[0].primary_stiffness_N_per_m"] == res.optimum["k1"]
    assert railvib.Vehicle.from_toml(tuned.to_toml()) == tuned
    assert [r["section"] for r in res.to_records()][:2] == ["parameter", "parameter"]
    # It ran on the Screening given: a second tune of the same case builds nothing new.
    built = screening.cache_stats()
    railvib.tune(ONE_BOGIE, screening, **TUNE)
    assert screening.cache_stats() == built


def test_tune_options_are_checked_as_the_cli(cli, screening):
    r = cli(TUNE_ARGS.replace("--params k1,d1", "--params k1,k3"), check=False)
    assert r.returncode == 2
    with pytest.raises(railvib.ConfigError) as e:
        railvib.tune(ONE_BOGIE, screening, **{**TUNE, "params": ["k1", "k3"]})
    assert str(e.value) in r.stderr
    with pytest.raises(railvib.ConfigError, match="bounds: k2 is not in params"):
        railvib.tune(ONE_BOGIE, screening, **{**TUNE, "bounds": {"k2": (1e5, 1e6)}})
    with pytest.raises(railvib.ConfigError, match="need 0 < lower <= upper"):
        railvib.tune(ONE_BOGIE, screening, **{**TUNE, "bounds": {"k1": (2e6, 1e6)}})


def test_tune_verify_and_its_ctrl_c(screening):
    res = railvib.tune(ONE_BOGIE, screening, **{**TUNE, "max_iterations": 1}, verify=True)
    v = res.verification
    assert set(v) == {"time_domain", "screening_same_runs", "confirmed", "seconds"}
    td = v["time_domain"]
    assert td["num_seeds"] == 1 and not td["significant"]  # one seed: no interval, never significant
    assert v["confirmed"] == (td["significant"] and td["change_db"] < 0)
    verify_rows = [r for r in res.rows if r["section"] == "verify"]
    assert len(verify_rows) == 2 + 1  # the time-domain indicator per distance, and the contact losses
    calls = []

    def ctrl_c(f):
        calls.append(f)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        railvib.tune(ONE_BOGIE, screening, **{**TUNE, "max_iterations": 1}, verify=True, progress=ctrl_c)
    assert len(calls) == 1  # the first poll stopped both runs


SENS = dict(speeds_m_per_s=[SPEED], distances_m=[10], seeds=[1, 2], params="k1,m_w", indicators=["band-max", "ppv"])
SENS_ARGS = f"sensitivity --vehicle {ONE_BOGIE} --speeds 100 --distances 10 --seeds 1,2 --params k1,m_w --indicators band-max,ppv"


def test_sensitivity_equals_sensitivity_json_and_csv(cli, screening, tmp_path):
    ref = cli.json(SENS_ARGS + " --json")
    res = railvib.sensitivity(ONE_BOGIE, screening, **SENS)
    assert_close_tree(res.summary, ref, skip=("seconds",))
    assert res.ranking("ppv") == ref["indicators"][1]["ranking"]
    out = tmp_path / "sens"
    cli(SENS_ARGS + f" --out {out}")
    with open(out / "elasticities.csv", newline="") as f:
        reader = csv.DictReader(f)
        columns, rows = reader.fieldnames, list(reader)
    mine = res.to_records()
    assert list(mine[0]) == columns and len(mine) == len(rows) == 4  # 2 parameters x 2 indicators
    for a, b in zip(mine, rows):
        for c in columns:
            if isinstance(a[c], str):
                assert a[c] == b[c], c
            else:
                assert close(float(a[c]), float(b[c])), (c, a[c], b[c])
    # The warm Screening is reused: a second call builds nothing new.
    built = screening.cache_stats()
    railvib.sensitivity(ONE_BOGIE, screening, **SENS)
    assert screening.cache_stats() == built
    with pytest.raises(railvib.ConfigError, match="nothing to differentiate"):
        railvib.sensitivity(ONE_BOGIE, screening, **{**SENS, "params": "none"})
    with pytest.raises(railvib.ConfigError, match="has no bogie type 'motor'"):
        railvib.sensitivity(ONE_BOGIE, screening, **SENS, types=["motor"])


def test_sensitivity_honours_ctrl_c(screening):
    # Ctrl-C from another thread (as a signal would arrive) while the C++ loop runs: the
    # next poll, before a screening run, stops it.
    railvib.sensitivity(ONE_BOGIE, screening, **SENS)  # warm
    timer = threading.Timer(0.05, _thread.interrupt_main)
    t = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        railvib.sensitivity(ONE_BOGIE, screening, **{**SENS, "params": "all", "indicators": "all", "seeds": [1, 2, 3]})
    timer.join()
    assert time.perf_counter() - t < 5.0
