"""railvib.Screening against `railvib screen`: the same numbers as its --json, the same
long tables as its --out files, caches reused by a what-if loop, input errors, and the
GIL released while a run computes."""

import csv
import json
import threading
import time

import numpy as np
import pytest

import railvib
from conftest import ROUNDOFF, assert_close_tree, close

K1 = "bogie_types[0].primary_stiffness_N_per_m"
DISTANCES = [5.0, 10.0, 20.0, 40.0]


@pytest.fixture(scope="module")
def screening():
    return railvib.Screening("mevergnies")


def cli_case(cli, args):
    """The one case of `railvib screen ... --json`."""
    j = cli.json(f"screen --json {args}")
    assert len(j["cases"]) == 1
    return j, j["cases"][0]


def check_against_cli_case(res, case):
    assert res.vehicle == case["vehicle"] and res.site == case["site"]
    assert res.speed_m_per_s == case["speed_m_per_s"]
    assert close(res.axle_load_N, case["axle_load_N"])
    for k, v in case["passage_frequencies_hz"].items():
        assert close(res.passage_frequencies_hz[k], v)
    band_rms = res.band_rms_m_per_s
    for r, rec in enumerate(case["receivers"]):
        assert res.distances_m[r] == rec["distance_m"]
        for name in ("ppv_m_per_s", "ppv_per_axle_load_m_per_s_per_N", "rms_m_per_s", "max_running_rms_m_per_s",
                     "vdb", "kb_fmax_m_per_s"):
            assert close(getattr(res, name)[r], rec[name]), (name, r)
        # The CLI's band-max and dynamic-share columns (computed on first read).
        for name, key in (("band_max_pass_by_rms_m_per_s", "band_max_pass_by_rms_m_per_s"),
                          ("band_max_level_db", "band_max_level_db_re_1e-9_m_per_s"),
                          ("band_max_centre_hz", "band_max_centre_hz"),
                          ("dynamic_share_fraction", "dynamic_share_fraction"),
                          ("dynamic_to_axle_load_rms_ratio", "dynamic_to_axle_load_rms_ratio")):
            assert close(getattr(res, name)[r], rec[key]), (name, r)
        assert res.band_range_hz == (rec["band_range_lowest_hz"], rec["band_range_highest_hz"])
        bands = rec["third_octave_bands"]
        assert list(res.band_nominal_hz) == [b["nominal_hz"] for b in bands]
        for b, band in enumerate(bands):
            assert close(band_rms[r, b], band["rms_m_per_s"]), (r, band["nominal_hz"])


def test_a_run_equals_the_clis_json(cli, screening):
    j, case = cli_case(cli, "--vehicle thalys --speed 150 --distances 5,10,20,40 --seed 1")
    res = screening.run("thalys", speed_m_per_s=case["speed_m_per_s"], distances_m=DISTANCES, seed=1)
    check_against_cli_case(res, case)
    # to_json() is the CLI's report code on this result: the same cases, key by key.
    mine = json.loads(res.to_json())
    assert_close_tree(mine["cases"], j["cases"])
    assert mine["excitation"] == j["excitation"] == "full" and mine["seed"] == j["seed"] == 1


def test_attributes_overrides_and_options_equal_the_clis_flags(cli, screening):
    # --set-vehicle is an attribute set; --excitation, --seed, --realisations and --fit are run's arguments.
    j, case = cli_case(cli, f"--vehicle thalys --speed 100 --distances 10,20,40 --excitation smooth --seed 3 "
                            f"--set-vehicle {K1}=1.5e6 --set-vehicle bogie_types[0].wheelset_mass_kg=2100")
    veh = railvib.load_vehicle("thalys")
    veh.bogie_types[0].primary_stiffness_N_per_m = 1.5e6
    veh.bogie_types[0].wheelset_mass_kg = 2100
    res = screening.run(veh, speed_m_per_s=case["speed_m_per_s"], distances_m=[10, 20, 40], excitation="smooth",
                        seed=3)
    check_against_cli_case(res, case)

    j, case = cli_case(cli, "--vehicle eurostar --speed 150 --distances 10,20,40 --realisations 3 --seed 5 --fit")
    res = screening.run("eurostar", speed_m_per_s=case["speed_m_per_s"], distances_m=[10, 20, 40], seed=5,
                        realisations=3, fit=True)
    check_against_cli_case(res, case)
    for r, rec in enumerate(case["receivers"]):
        for name in ("ppv_mean_m_per_s", "ppv_std_m_per_s", "ppv_p95_m_per_s"):
            assert close(getattr(res, name)[r], rec[name]), name
    assert res.ppv_samples_m_per_s.shape == (3, 3)
    assert np.array_equal(res.ppv_samples_m_per_s[:, 0], res.ppv_m_per_s)  # seed 5 is the first realisation
    fit = case["attenuation_fit"]
    assert close(res.attenuation_fit["exponent"], fit["exponent"])
    assert close(res.attenuation_fit["amplitude"], fit["amplitude_m_per_s"])
    (row,) = res.to_records("attenuation_fit")  # attenuation_fit.csv of --fit
    assert row["vehicle"] == "eurostar" and row["seed"] == 5
    assert close(row["exponent"], fit["exponent"]) and close(row["amplitude_m_per_s"], fit["amplitude_m_per_s"])


def read_csv(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return reader.fieldnames, list(reader)


@pytest.fixture(scope="module")
def ice_outputs(cli, screening, tmp_path_factory):
    """`railvib screen --out` and the same case from Python, once for the table tests."""
    out = tmp_path_factory.mktemp("screen") / "cli"
    cli(f"screen --vehicle ice --speed 200 --distances 10,20 --seed 2 --out {out}")
    res = screening.run("ice", speed_m_per_s=200 / 3.6, distances_m=[10, 20], seed=2)
    mine = tmp_path_factory.mktemp("screen") / "py"
    railvib.write_screen([res], str(mine))
    return out, res, mine


# The files of `railvib screen --out` (docs/output-formats.md; issue 14 split spectra.csv
# into ground_spectra.csv, the receivers' velocity spectra, and track_spectra.csv).
@pytest.mark.parametrize("table", ["summary", "bands", "time_histories", "ground_spectra", "track_spectra",
                                   "contact_forces"])
def test_to_records_is_the_long_format_of_screen_out(ice_outputs, table):
    out, res, mine_dir = ice_outputs
    columns, rows = read_csv(out / f"{table}.csv")
    records = res.to_records(table)
    assert list(records[0]) == columns and len(records) == len(rows)
    for mine, ref in zip(records, rows):
        for c in columns:
            if isinstance(mine[c], str):
                assert mine[c] == ref[c]
            elif ref[c] == "":  # an empty cell (no value: a band without energy, ...) is NaN
                assert np.isnan(mine[c]), (c, mine[c])
            else:
                assert close(float(mine[c]), float(ref[c])), (c, mine[c], ref[c])
    # write_screen is the CLI's own report code: byte-identical files.
    assert (mine_dir / f"{table}.csv").read_bytes() == (out / f"{table}.csv").read_bytes()


@pytest.mark.parametrize("table", ["summary", "bands"])
def test_to_dataframe_holds_the_records(ice_outputs, table):
    pd = pytest.importorskip("pandas")  # optional: the module works without it
    _, res, _ = ice_outputs
    df = res.to_dataframe(table)
    assert isinstance(df, pd.DataFrame)
    assert df.to_dict("records") == res.to_records(table)
    both = railvib.to_dataframe([res, res], table)
    assert len(both) == 2 * len(df) and list(both.columns) == list(df.columns)


def test_write_screen_writes_the_screening_settings_as_screen_out(ice_outputs, tmp_path):
    # screening_settings.toml: the run's numerical settings, byte-identical to the CLI's
    # (a preset of kind "screening" that --screening reads back).
    out, res, mine_dir = ice_outputs
    assert (mine_dir / "screening_settings.toml").read_bytes() == (out / "screening_settings.toml").read_bytes()
    assert railvib.Screening("mevergnies", screening=mine_dir / "screening_settings.toml").settings.to_dict() == \
        railvib.Screening("mevergnies").settings.to_dict()
    # Results of different settings do not share one file.
    other = railvib.Screening("mevergnies", screening_overrides=["record_lead_m=300"]).run(
        "ice", speed_m_per_s=200 / 3.6, distances_m=[10], seed=2)
    with pytest.raises(railvib.ConfigError, match="different ones"):
        railvib.write_screen([res, other], str(tmp_path / "mixed"))


def test_write_screen_refuses_a_directory_with_files(ice_outputs):
    _, res, mine_dir = ice_outputs
    with pytest.raises(railvib.ConfigError, match="force=True"):
        railvib.write_screen([res], str(mine_dir))
    railvib.write_screen([res], str(mine_dir), force=True)


def test_arrays_are_consistent(screening):
    res = screening.run("thalys", speed_m_per_s=150 / 3.6, distances_m=DISTANCES)
    n = res.time_s.size
    assert res.velocity_m_per_s.shape == (4, n)
    assert res.time_s[0] == res.t0_s and np.allclose(np.diff(res.time_s), res.dt_s, rtol=1e-9)
    assert res.spectrum_m_per_s_per_hz.shape == (4, res.freq_hz.size)
    assert res.spectrum_m_per_s_per_hz.dtype == np.complex128
    assert res.band_rms_m_per_s.shape == (4, res.band_nominal_hz.size)
    # PPV is max |v| of the record (Eq. 10): the arrays are the result's own samples.
    assert np.array_equal(res.ppv_m_per_s, np.abs(res.velocity_m_per_s).max(axis=1))
    assert np.array_equal(res.ppv_per_axle_load_m_per_s_per_N, res.ppv_m_per_s / res.axle_load_N)
    bands = res.to_records("bands")
    assert [b["rms_m_per_s"] for b in bands[: res.band_nominal_hz.size]] == list(res.band_rms_m_per_s[0])
    assert res.passage_spectrum_N_s.shape == res.freq_hz.shape
    assert res.rail_deflection_m_s.shape == res.freq_hz.shape
    assert res.contact_line_freq_hz.size == res.contact_line_amplitude_N.size > 0
    no_spectra = screening.run("thalys", speed_m_per_s=150 / 3.6, distances_m=DISTANCES, track_spectra=False)
    assert no_spectra.rail_deflection_m_s.size == 0
    assert np.array_equal(no_spectra.velocity_m_per_s, res.velocity_m_per_s)


def test_a_what_if_loop_reuses_the_caches_and_matches_a_fresh_screening(screening):
    speed = 150 / 3.6
    base = railvib.load_vehicle("thalys")
    first = screening.run(base, speed_m_per_s=speed, distances_m=DISTANCES)
    built = screening.cache_stats()
    assert built["speed_transfers"] >= 1 and built["receiver_transfers"] >= 4
    changes = {
        "primary_stiffness_N_per_m": 0.6,   # k1
        "primary_damping_N_s_per_m": 2.0,   # d1
        "secondary_stiffness_N_per_m": 1.5,  # k2
        "secondary_damping_N_s_per_m": 0.5,  # d2
        "wheelset_mass_kg": 1.2,            # m_w
    }
    results = {}
    for key, factor in changes.items():
        veh = base.copy()
        for bt in veh.bogie_types:
            bt[key] = bt[key] * factor
        results[key] = (veh, screening.run(veh, speed_m_per_s=speed, distances_m=DISTANCES))
        # Nothing new was built: the what-if re-evaluated only the vehicle part ...
        assert screening.cache_stats() == built, key
        # ... and the vehicle part did change the answer.
        assert not np.array_equal(results[key][1].velocity_m_per_s, first.velocity_m_per_s), key
    # The cached answer is the answer: a fresh Screening (nothing cached) gives the same.
    fresh = railvib.Screening("mevergnies")
    veh, warm = results["wheelset_mass_kg"]
    cold = fresh.run(veh, speed_m_per_s=speed, distances_m=DISTANCES)
    assert fresh.cache_stats()["speed_transfers"] == 1
    np.testing.assert_allclose(cold.velocity_m_per_s, warm.velocity_m_per_s, rtol=ROUNDOFF, atol=0)
    # A new distance is a new receiver transfer (the farthest receiver, which sets the
    # record's length, stays at 40 m, so the speed transfer is reused).
    screening.run(base, speed_m_per_s=speed, distances_m=[15.0, 40.0])
    assert screening.cache_stats()["receiver_transfers"] == built["receiver_transfers"] + 1
    assert screening.cache_stats()["speed_transfers"] == built["speed_transfers"]


def test_bad_cases_are_config_errors_with_the_clis_messages(cli, screening):
    r = cli("screen --speed 600", check=False)
    assert r.returncode == 2
    with pytest.raises(railvib.ConfigError) as e:
        screening.run("thalys", speed_m_per_s=600 / 3.6)
    assert isinstance(e.value, ValueError) and not isinstance(e.value, railvib.PresetError)
    assert str(e.value) in r.stderr  # "speed 600 km/h is outside the allowed range [18, 540] km/h"
    r = cli("screen --distances 0.5", check=False)
    with pytest.raises(railvib.ConfigError) as e:
        screening.run("thalys", speed_m_per_s=40.0, distances_m=[0.5])
    assert str(e.value) in r.stderr
    with pytest.raises(railvib.ConfigError, match="axle-loads, smooth, full"):
        screening.run("thalys", speed_m_per_s=40.0, excitation="dynamic")
    with pytest.raises(railvib.ConfigError, match=r"seed -1 is outside the allowed range \[0, 9223372036854775807\]"):
        screening.run("thalys", speed_m_per_s=40.0, seed=-1)
    with pytest.raises(railvib.ConfigError, match="fit needs at least 3"):
        screening.run("thalys", speed_m_per_s=40.0, distances_m=[10, 20], fit=True)
    with pytest.raises(railvib.ConfigError, match="max_memory_gb"):
        screening.run("thalys", speed_m_per_s=40.0, max_memory_gb=1e-6)
    veh = railvib.load_vehicle("thalys")
    veh.bogies[1].centre_position_m = 5.0
    with pytest.raises(railvib.PresetError, match="bogies\\[1\\].centre_position_m"):
        screening.run(veh, speed_m_per_s=40.0)
    with pytest.raises(TypeError, match="no setting 'max_freq'"):
        railvib.Screening("mevergnies", max_freq=80)


def test_settings_are_passed_through():
    s = railvib.ScreeningSettings(max_freq_hz=60.0, sample_rate_hz=128.0)
    s.ground.remainder_reach_m = 120.0
    scr = railvib.Screening("mevergnies", s)
    assert scr.settings.max_freq_hz == 60.0 and scr.settings.ground.remainder_reach_m == 120.0
    assert scr.settings.to_dict()["ground"]["remainder_reach_m"] == 120.0
    res = scr.run("thalys", speed_m_per_s=40.0, distances_m=[10])
    assert res.freq_hz[-1] <= 60.0 and close(1.0 / res.dt_s, 128.0)
    with pytest.raises(railvib.ConfigError, match="sample rate"):
        railvib.Screening("mevergnies", max_freq_hz=100.0, sample_rate_hz=150.0)


def test_a_run_releases_the_gil():
    # A cold speed takes long enough (tables) for the main thread to run Python code
    # while the other thread's run computes; with the GIL held it could run none.
    scr = railvib.Screening("mevergnies")
    span = {}

    def work():
        span["start"] = time.monotonic()
        scr.run("thalys", speed_m_per_s=31.0, distances_m=[10.0, 20.0])
        span["end"] = time.monotonic()

    t = threading.Thread(target=work)
    ticks = []
    t.start()
    while t.is_alive():
        ticks.append(time.monotonic())
    t.join()
    # Ticks well inside the run (away from its start and end, where the GIL changes
    # hands): thousands when released, none when held. 10 is a floor far from both.
    margin = 0.05  # [s], larger than the interpreter's 5 ms switch interval
    inside = [x for x in ticks if span["start"] + margin < x < span["end"] - margin]
    assert span["end"] - span["start"] > 3 * margin, "the run was too short to tell"
    assert len(inside) > 10


def test_progress_reports_a_first_run_and_keeps_its_exceptions():
    # A speed no other test runs: its first run builds the track and receiver transfers
    # (and the Green's table of its record length), reported stage by stage.
    calls = []
    scr = railvib.Screening("mevergnies", progress=lambda stage, f: calls.append((stage, f)))
    res = scr.run("thalys", speed_m_per_s=33.0, distances_m=[10.0, 20.0])
    stages = {s for s, _ in calls}
    assert "receiver at 10 m" in stages and "receiver at 20 m" in stages, stages
    assert all(0.0 <= f <= 1.0 for _, f in calls)
    for stage in stages:  # each stage's fractions only grow
        fractions = [f for s, f in calls if s == stage]
        assert fractions == sorted(fractions), stage
    # A warm run builds nothing: no call, the same answer.
    calls.clear()
    again = scr.run("thalys", speed_m_per_s=33.0, distances_m=[10.0, 20.0])
    assert calls == []
    assert np.array_equal(again.velocity_m_per_s, res.velocity_m_per_s)

    # An exception in the callback: the run completes, then it is raised, once.
    def fails(stage, fraction):
        raise ValueError("stop: " + stage)

    bad = railvib.Screening("mevergnies", progress=fails)
    with pytest.raises(ValueError, match="stop: "):
        bad.run("thalys", speed_m_per_s=34.0, distances_m=[10.0])
    bad.run("thalys", speed_m_per_s=34.0, distances_m=[10.0])  # warm now: nothing is raised
    with pytest.raises(TypeError, match="progress must be a callable"):
        railvib.Screening("mevergnies", progress=3)


def test_a_bad_cache_limit_is_a_warning(monkeypatch):
    # The CLI refuses a bad RAILVIB_CACHE_MAX_GB (exit 2); the module keeps the default
    # limit and says so, at each new Screening (the variable is read at every cache write).
    monkeypatch.setenv("RAILVIB_CACHE_MAX_GB", "ten")
    with pytest.warns(RuntimeWarning, match="RAILVIB_CACHE_MAX_GB = 'ten'.*default limit of 10 GiB"):
        railvib.Screening("mevergnies")
