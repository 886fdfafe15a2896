"""modes, receptance, greens and the attenuation fits against their `railvib` commands."""

import csv
import io
import math

import numpy as np
import pytest

import railvib
from conftest import assert_close_tree, close


def test_modes_equal_modes_json(cli):
    ref = cli.json("modes --vehicle freight --json")
    assert_close_tree(railvib.modes("freight"), ref)
    veh = railvib.load_vehicle("eurostar")
    veh.bogie_types[0].secondary_damping_N_s_per_m = 8e3
    ref = cli.json("modes --vehicle eurostar --set-vehicle bogie_types[0].secondary_damping_N_s_per_m=8e3 --json")
    modes = railvib.modes(veh, "mevergnies")
    assert_close_tree(modes, ref)
    assert [m["label"] for m in modes][0] == "car body bounce"


def test_receptance_equals_the_csv_of_receptance(cli):
    text = cli("receptance --vehicle ice --f 0:50:0.5 --out -").stdout
    rows = list(csv.DictReader(io.StringIO(text)))
    r = railvib.receptance("ice", f="0:50:0.5")
    assert r["freq_hz"].size == len(rows) == 101
    for name in ("wheel", "car_body", "bogie", "track_above_sleeper", "track_midspan"):
        h = r[f"{name}_m_per_N"]
        for k, row in enumerate(rows):
            assert close(abs(h[k]), float(row[f"{name}_abs_m_per_N"])), (name, k)
            assert close(np.angle(h[k]), float(row[f"{name}_phase_rad"])), (name, k)
    same = railvib.receptance("ice", f=np.arange(0.0, 50.25, 0.5))
    assert np.array_equal(same["wheel_m_per_N"], r["wheel_m_per_N"])
    with pytest.raises(railvib.ConfigError, match="min:max:step"):
        railvib.receptance("ice", f="0-50")


def test_greens_equals_greens_json(cli):
    ref = cli.json("greens --r 5,12.5 --f 1:20:1 --impulse --step --time-df 1 --time-fmax 40 --json")
    g = railvib.greens("mevergnies", r_m=[5, 12.5], f="1:20:1", impulse=True, step=True, time_df_hz=1.0,
                       time_fmax_hz=40.0)
    assert g["g_m_per_N"].shape == (2, 20)
    for row in ref["greens"]:
        j = [5.0, 12.5].index(row["distance_m"])
        k = int(round(row["freq_hz"])) - 1
        assert g["freq_hz"][k] == row["freq_hz"]
        assert close(g["g_m_per_N"][j, k].real, row["re_m_per_N"])
        assert close(g["g_m_per_N"][j, k].imag, row["im_m_per_N"])
    assert close(g["dt_s"], ref["time"]["dt_s"])
    for j, resp in enumerate(ref["time"]["responses"]):
        np.testing.assert_allclose(g["impulse_m_per_N_s"][j], resp["impulse_m_per_N_s"], rtol=1e-12, atol=0)
        np.testing.assert_allclose(g["step_m_per_N"][j], resp["step_m_per_N"], rtol=1e-12, atol=0)


def test_greens_checks_its_options_as_the_cli(cli):
    r = cli("greens --r 3000", check=False)
    assert r.returncode == 2
    with pytest.raises(railvib.ConfigError, match=r"r_m: distance 3000 m is outside the allowed range \(0, 2000\] m"):
        railvib.greens(r_m=[3000])
    with pytest.raises(railvib.ConfigError, match="taper"):
        railvib.greens(r_m=[10], f="1:2:1", step=True, taper=2.0)


def test_greens_progress_and_interrupt():
    fractions = []
    railvib.greens(r_m=[10], f="1:5:1", progress=fractions.append)
    assert fractions == [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]  # one call per frequency, then done

    def stop(f):
        if f > 0.3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        railvib.greens(r_m=[10], f="1:5:1", progress=stop)


def test_fit_equals_fit_json(cli, tmp_path):
    # A table with two groups (trains), as summary.csv of `railvib screen` has them.
    path = tmp_path / "summary.csv"
    d = [5.0, 10.0, 20.0, 40.0]
    with open(path, "w") as f:
        f.write("vehicle,speed_m_per_s,distance_m,ppv_m_per_s\n")
        for veh, a, n in (("a", 2e-3, 1.1), ("b", 1e-3, 0.8)):
            for i, x in enumerate(d):
                wobble = 1.0 + 0.03 * (-1) ** i  # not an exact power law, so the errors are not 0
                f.write(f"{veh},41.666666666666664,{x},{a * (x / 10) ** -n * wobble}\n")
    ref = cli.json(f"fit --in {path} --json")
    mine = railvib.fit(str(path))
    assert [g["group"] for g in mine["groups"]] == [g["group"] for g in ref["groups"]] == ["a 150 km/h", "b 150 km/h"]
    for g, r in zip(mine["groups"], ref["groups"]):
        assert_close_tree(g["parameters"], r["parameters"])
        for key in ("fitted", "residuals_ln", "weights", "distances", "values"):
            assert_close_tree(list(g[key]), r[key])
        for key in ("r_squared", "residual_std_ln", "t_quantile", "reference_distance_m"):
            assert close(g[key], r[key])
        assert g["dof"] == r["dof"] == 2
    # Bornitz with n fixed, and the same rows given as records.
    ref = cli.json(f"fit --in {path} --json --model bornitz --n-fixed 0.5 --loss huber")
    with open(path) as f:
        records = list(csv.DictReader(f))
    mine = railvib.fit(records, model="bornitz", n_fixed=0.5, loss="huber")
    for g, r in zip(mine["groups"], ref["groups"]):
        assert_close_tree(g["parameters"], r["parameters"])
    with pytest.raises(railvib.ConfigError, match="n_fixed applies to model='bornitz'"):
        railvib.fit_attenuation(d, [1.0, 0.5, 0.25, 0.1], n_fixed=0.5)
    with pytest.raises(railvib.ConfigError, match="must be > 0"):
        railvib.fit({"distance_m": [1.0, 2.0, 3.0], "ppv_m_per_s": [1.0, -1.0, 0.5]})


def test_fit_attenuation_recovers_an_exact_power_law():
    # PPV = A (d/10)^-n exactly: the log-space fit is linear least squares with zero
    # residual, so A and n come back to round-off and R^2 = 1.
    d = np.array([5.0, 10.0, 20.0, 40.0, 80.0])
    f = railvib.fit_attenuation(d, 3e-3 * (d / 10.0) ** -1.25)
    exact_fit = 1e-9  # Ceres' LM on a linear problem stops at its tolerances, not at round-off
    assert f["exponent"] == pytest.approx(1.25, rel=exact_fit)
    assert f["amplitude"] == pytest.approx(3e-3, rel=exact_fit)
    assert f["r_squared"] == pytest.approx(1.0, abs=exact_fit)
    assert math.isfinite(f["parameters"][1]["ci_lower"])
