"""railvib.assess (issue 19, uncertainty): `railvib assess` from Python. The study runs the
CLI's own code, so its JSON, statistics, exceedance probabilities, ranking and per-sample
table equal the CLI's --json and CSV files bit for bit (both write doubles in shortest
round-trip form); only the run's wall time differs. Also: an [uncertainty] section of a
preset is used as the CLI uses it, and bad arguments raise railvib.ConfigError naming
what is wrong."""

import csv
import math

import numpy as np
import pytest

import railvib
from conftest import ONE_BOGIE

SAMPLES = 12
CRITERIA = ["ns8176:C", "din4150-3:dwellings"]
# A coarse screening (40 Hz, 128 Hz sampling), as the CLI tests use: seconds a study.
SCREENING = ["max_freq_Hz=40", "sample_rate_Hz=128"]
CLI_SCREENING = " ".join(f"--set-screening {s}" for s in SCREENING)
ARGS = (f"assess --vehicle {ONE_BOGIE} --uncertainty vehicle_unevenness --samples {SAMPLES} --method mc "
        f"--sample-seed 7 --speed 160 --distances 10,20 --assess {','.join(CRITERIA)} --threads 2 --quiet "
        f"{CLI_SCREENING}")


def kwargs(**extra):
    k = dict(uncertainty="vehicle_unevenness", samples=SAMPLES, method="mc", sample_seed=7, speed_m_per_s=160 / 3.6,
             distances_m=[10, 20], assess=CRITERIA, threads=2, screening_overrides=SCREENING)
    k.update(extra)
    return k


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def cli_study(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("assess") / "study"
    ref = cli.json(f"{ARGS} --json --out {out}")
    return ref, out


@pytest.fixture(scope="module")
def result():
    return railvib.assess(ONE_BOGIE, "mevergnies", **kwargs())


def without_seconds(j):
    return {k: v for k, v in j.items() if k != "seconds"}


def test_the_json_is_the_clis_bit_for_bit(cli_study, result):
    ref, _ = cli_study
    mine = result.to_json()
    assert mine["command"] == "assess"
    # Everything but the wall time: the same keys, strings and doubles (== on floats).
    assert without_seconds(mine) == without_seconds(ref)


def test_the_tables_are_the_clis_files(cli_study, result):
    _, out = cli_study
    for name, table in (("summary", result.summary), ("exceedance", result.exceedance),
                        ("ranking", result.ranking), ("samples", result.samples),
                        ("elasticities", result.elasticities)):
        rows = read_csv(out / f"{name}.csv")
        assert set(table) == set(rows[0]), name
        for column, values in table.items():
            assert len(values) == len(rows), (name, column)
            for v, row in zip(values, rows):
                cell = row[column]
                if isinstance(values, np.ndarray):
                    if cell == "":
                        assert math.isnan(v), (name, column)
                    else:
                        assert float(cell) == float(v), (name, column, cell, v)  # bit for bit
                else:
                    assert cell == v, (name, column)


def test_statistics_exceedance_and_ranking(result):
    s = result.summary
    n = len(s["metric"])
    assert n == 2 * (5 + len(CRITERIA))  # two receivers: five metrics and each criterion's value
    assert all(s["samples"] == SAMPLES)
    # The statistics are those of the per-sample table: the mean and sd (n - 1) of PPV at 10 m.
    ppv = result.samples["ppv_m_per_s"][result.samples["distance_m"] == 10]
    assert len(ppv) == SAMPLES
    row = [i for i in range(n) if s["metric"][i] == "ppv" and s["distance_m"][i] == 10][0]
    # The same sums in another order (numpy's pairwise summation): round-off.
    assert s["mean_in_unit"][row] == pytest.approx(np.mean(ppv), rel=1e-13)
    assert s["std_in_unit"][row] == pytest.approx(np.std(ppv, ddof=1), rel=1e-12)
    # Exceedance: the fraction of samples that fail, with its binomial standard error
    # (Monte Carlo).
    e = result.exceedance
    for i in range(len(e["criterion"])):
        p = e["probability"][i]
        assert p == e["exceeded"][i] / SAMPLES
        assert e["std_error"][i] == pytest.approx(math.sqrt(p * (1 - p) / SAMPLES), rel=1e-15, abs=0)
    # Ranking: per receiver and metric the first-order shares of the inputs with an
    # elasticity sum to 1; the seed has no row (it is not ranked).
    r = result.ranking
    assert "unevenness:seed" not in r["input"]
    for d in (10.0, 20.0):
        idx = [i for i in range(len(r["input"])) if r["distance_m"][i] == d and r["metric"][i] == "ppv"]
        assert len(idx) == 4
        assert sum(r["first_order_share_of_variance"][i] for i in idx) == pytest.approx(1.0, rel=1e-14)
    assert result.inputs[-1] == "unevenness:seed"
    assert result.to_records("exceedance")[0]["criterion"] == "ns8176:C"


def test_a_presets_uncertainty_section_is_used_as_by_the_cli(cli, tmp_path):
    with open(ONE_BOGIE) as f:
        text = f.read()
    vehicle = tmp_path / "vehicle.toml"
    vehicle.write_text(text + '\n[uncertainty]\n[[uncertainty.input]]\nkey = "bogie_types[0].wheelset_mass_kg"\n'
                       'distribution = "normal"\nmean = 2020\nsd = 60\n')
    ref = cli.json(f"assess --vehicle {vehicle} --samples 5 --distances 10 --quiet --json {CLI_SCREENING}")
    mine = railvib.assess(str(vehicle), samples=5, distances_m=[10], screening_overrides=SCREENING)
    assert mine.inputs == ["vehicle:bogie_types[0].wheelset_mass_kg"]
    assert without_seconds(mine.to_json()) == without_seconds(ref)
    # Without the section there is no input at all.
    with pytest.raises(railvib.ConfigError, match="no uncertain inputs") as err:
        railvib.assess(str(vehicle), samples=5, distances_m=[10], preset_uncertainty=False)
    assert "uncertainty=NAME|PATH" in str(err.value) and "--" not in str(err.value)  # the keywords, not flags


def test_bad_arguments_raise_config_errors(tmp_path):
    with pytest.raises(railvib.ConfigError, match="samples 0"):
        railvib.assess(ONE_BOGIE, **kwargs(samples=0))
    with pytest.raises(railvib.ConfigError, match="speed_m_per_s"):
        railvib.assess(ONE_BOGIE, **kwargs(speed_m_per_s=-40.0))
    with pytest.raises(railvib.ConfigError, match="mc .Monte Carlo"):
        railvib.assess(ONE_BOGIE, **kwargs(method="sobol"))
    bad = tmp_path / "bad.toml"
    bad.write_text('kind = "uncertainty"\n[[input]]\nkey = "vehicle:bogie_types[0].wheelset_mass_kg"\n'
                   'distribution = "normal"\nmean = 2020\nsd = -5\n')
    with pytest.raises(railvib.ConfigError) as err:
        railvib.assess(ONE_BOGIE, **kwargs(uncertainty=str(bad)))
    for part in ("bad.toml: input[0] (vehicle:bogie_types[0].wheelset_mass_kg)", "'sd' = -5", "[0, inf)"):
        assert part in str(err.value)
    with pytest.raises(railvib.ConfigError, match="elasticities=False"):
        railvib.assess(ONE_BOGIE, **kwargs(samples=2, elasticities=False)).to_records("elasticities")
