"""The standards' metrics in the module (issue 19): railvib.Screening.run(assess=...) gives
the metrics and verdicts of `railvib screen --assess` (NS 8176 v_w,95 and class, DIN
4150-2 KB_Fmax / KB_FTr and verdict, DIN 4150-3 PPV at the dominant frequency, FTA
L_v), the same numbers as the CLI's --json and assessment.csv."""

import csv
import json

import pytest

import railvib
from conftest import assert_close_tree, close

CRITERIA = ["ns8176:C", "din4150-2:residential:night", "din4150-3:dwellings", "fta:residential:frequent"]
ARGS = ("screen --vehicle thalys --speed 150 --distances 10,20 --realisations 3 --seed 1 --passages 40 "
        "--assess " + ",".join(CRITERIA))
# NS 8176: v_w,95 = mean + 1.8 sd of v_w,max over the passages (here the realisations).
NS8176_SD_FACTOR = 1.8


@pytest.fixture(scope="module")
def screening():
    return railvib.Screening("mevergnies")


@pytest.fixture(scope="module")
def cli_run(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("assess") / "run"
    ref = cli.json(f"{ARGS} --json --out {out}")
    with open(out / "assessment.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return ref, rows


@pytest.fixture(scope="module")
def result(screening, cli_run):
    ref, _ = cli_run
    return screening.run("thalys", speed_m_per_s=ref["cases"][0]["speed_m_per_s"], distances_m=[10, 20],
                         realisations=3, seed=1, assess=CRITERIA, passages=40)


def test_the_metrics_equal_the_clis_json(cli_run, result):
    ref, _ = cli_run
    case = ref["cases"][0]
    assert len(result.assessment) == 2 * len(CRITERIA)  # receivers x criteria
    assert_close_tree(result.assessment, case["assessment"])
    mine = json.loads(result.to_json())
    assert_close_tree(mine["cases"], ref["cases"])
    assert mine["criteria_sources"] == ref["criteria_sources"]


def test_the_metrics_are_the_results_indicators(result):
    # Each standard's metric is the one the result carries elsewhere: the same record.
    by = {(a["distance_m"], a["standard"]): a for a in result.assessment}
    for r, d in enumerate(result.distances_m):
        ns = by[(d, "ns8176")]
        assert ns["realisations"] == 3
        assert close(ns["v_w95_m_per_s"], ns["v_w_mean_m_per_s"] + NS8176_SD_FACTOR * ns["v_w_std_m_per_s"])
        assert ns["value_m_per_s"] == ns["v_w95_m_per_s"]
        assert ns["pass"] == (ns["value_m_per_s"] <= ns["limit_m_per_s"])
        din2 = by[(d, "din4150-2")]
        assert din2["kb_fmax_m_per_s"] == result.kb_fmax_m_per_s[r] and din2["passages"] == 40
        din3 = by[(d, "din4150-3")]
        assert din3["ppv_m_per_s"] == result.ppv_m_per_s[r] == din3["value_m_per_s"]
        fta = by[(d, "fta")]
        assert fta["vdb"] == result.vdb[r] == fta["value_vdb"]
        assert fta["pass"] == (fta["value_vdb"] <= fta["limit_vdb"])


def test_the_table_equals_the_clis_assessment_csv(cli_run, result):
    _, rows = cli_run
    mine = result.to_records("assessment")
    assert len(mine) == len(rows) == 2 * len(CRITERIA)
    assert list(mine[0]) == list(rows[0])
    for a, b in zip(mine, rows):
        for c, v in b.items():
            if isinstance(a[c], str):
                assert a[c] == v, c
            elif v == "":
                assert a[c] != a[c], c  # an empty cell is NaN
            else:
                assert close(float(a[c]), float(v)), (c, a[c], v)


def test_assess_options_are_checked(screening):
    res = screening.run("thalys", speed_m_per_s=150 / 3.6, distances_m=[10], excitation="axle-loads")
    assert res.assessment is None
    with pytest.raises(railvib.ConfigError, match="no assessment"):
        res.to_records("assessment")
    with pytest.raises(railvib.ConfigError, match="needs passages N >= 0") as e:
        screening.run("thalys", speed_m_per_s=150 / 3.6, distances_m=[10], assess="din4150-2:residential:night")
    assert "--" not in str(e.value)  # the keywords, not the CLI's flags
    with pytest.raises(railvib.ConfigError, match="passages is used by din4150-2 criteria only"):
        screening.run("thalys", speed_m_per_s=150 / 3.6, distances_m=[10], assess="ns8176:C", passages=3)
    with pytest.raises(railvib.ConfigError, match="passages -1 is outside the allowed range"):
        screening.run("thalys", speed_m_per_s=150 / 3.6, distances_m=[10], assess="ns8176:C", passages=-1)
    with pytest.raises(railvib.ConfigError):
        screening.run("thalys", speed_m_per_s=150 / 3.6, distances_m=[10], assess="ns8176:Z")
    # Results assessed differently are not written as one run.
    other = screening.run("thalys", speed_m_per_s=150 / 3.6, distances_m=[10], excitation="axle-loads",
                          assess="ns8176:C")
    with pytest.raises(railvib.ConfigError, match="assess setting"):
        railvib.screen_json([res, other])
