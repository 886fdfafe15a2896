"""The screening's numerical settings as data in the module (issue 17), as the CLI's
--screening and --set-screening give them: the settings preset `screening` (a built-in
name or a file) and `screening_overrides`, on railvib.Screening and on the functions that
build a Screening of a site (tune, sensitivity, verify). Each result is compared with the
CLI's run of the same flags, and with a run on the default settings (which it must not
equal: the settings reach the computation)."""

import json

import pytest

import railvib
from conftest import ONE_BOGIE, assert_close_tree

# A coarser band limit, a setting that changes every result: 50 Hz, sampled at 128 Hz
# (the band-max range of tune and sensitivity, checked against it, then 8-40 Hz).
COARSE = ["max_freq_Hz=50", "screening.sample_rate_Hz=128"]  # with and without the prefix
COARSE_FLAGS = "--set-screening max_freq_Hz=50 --set-screening screening.sample_rate_Hz=128"
SPEED = 300 / 3.6


def test_the_default_preset_is_the_default_settings():
    # The CLI reads presets/screening/default.toml; a Screening without settings takes
    # the struct's defaults: the two must be the same settings, field by field.
    assert railvib.Screening("mevergnies").settings.to_dict() == \
        railvib.Screening("mevergnies", screening="default").settings.to_dict()


def test_overrides_a_file_and_a_dict_give_the_same_settings(cli, tmp_path):
    s = railvib.Screening("mevergnies", screening_overrides=COARSE).settings
    assert s.max_freq_hz == 50.0 and s.sample_rate_hz == 128.0
    as_dict = railvib.Screening("mevergnies", screening_overrides={"max_freq_Hz": 50, "sample_rate_Hz": 128}).settings
    assert as_dict.to_dict() == s.to_dict()
    # A settings file: the default's text (`railvib preset show default`), edited.
    text = cli("preset show default").stdout
    for a, b in (("max_freq_Hz = 100.0", "max_freq_Hz = 50.0"), ("sample_rate_Hz = 256.0", "sample_rate_Hz = 128.0")):
        assert a in text
        text = text.replace(a, b)
    path = tmp_path / "coarse.toml"
    path.write_text(text)
    assert railvib.Screening("mevergnies", screening=path).settings.to_dict() == s.to_dict()
    assert railvib.Screening("mevergnies", screening=str(path)).settings.to_dict() == s.to_dict()
    # Keyword fields apply on top of the preset.
    assert railvib.Screening("mevergnies", screening_overrides=COARSE, num_threads=1).settings.num_threads == 1


def test_a_screen_run_equals_the_clis_with_the_same_settings(cli):
    args = "screen --vehicle thalys --speed 150 --distances 10 --excitation axle-loads --json"
    ref = cli.json(f"{args} {COARSE_FLAGS}")
    default = cli.json(args)
    scr = railvib.Screening("mevergnies", screening_overrides=COARSE)
    res = scr.run("thalys", speed_m_per_s=ref["cases"][0]["speed_m_per_s"], distances_m=[10],
                  excitation="axle-loads")
    assert_close_tree(json.loads(res.to_json())["cases"], ref["cases"])
    assert ref["cases"] != default["cases"]  # the settings changed the run
    assert max(b["nominal_hz"] for b in ref["cases"][0]["receivers"][0]["third_octave_bands"]) <= 50.0


def test_sensitivity_and_tune_take_the_settings_as_the_cli(cli):
    sens_args = (f"sensitivity --vehicle {ONE_BOGIE} --speeds 300 --distances 10 --seeds 1 --params k1 "
                 "--indicators ppv --bands 8:40 --json")
    ref = cli.json(f"{sens_args} {COARSE_FLAGS}")
    default = cli.json(sens_args)
    res = railvib.sensitivity(ONE_BOGIE, "mevergnies", speeds_m_per_s=[SPEED], distances_m=[10], seeds=[1],
                              params="k1", indicators=["ppv"], bands="8:40", screening_overrides=COARSE)
    assert_close_tree(res.summary, ref, skip=("seconds",))
    assert ref["indicators"][0]["elasticities"] != default["indicators"][0]["elasticities"]

    tune_args = (f"tune --vehicle {ONE_BOGIE} --speed 300 --distances 10 --params k1 --seeds 1 --max-iterations 1 "
                 "--indicator ppv --bands 8:40 --json")
    r = cli(f"{tune_args} {COARSE_FLAGS}", check=False)  # 1 iteration may end unconverged (exit 1), report printed
    assert r.returncode in (0, 1), r.stderr
    ref = json.loads(r.stdout)
    res = railvib.tune(ONE_BOGIE, "mevergnies", speeds_m_per_s=[SPEED], distances_m=[10], params=["k1"], seeds=[1],
                       max_iterations=1, indicator="ppv", bands="8:40", screening_overrides=COARSE)
    assert_close_tree(res.rows, ref["rows"])
    r_default = cli(tune_args, check=False)
    assert json.loads(r_default.stdout)["rows"] != ref["rows"]


def test_bad_settings_are_input_errors_naming_the_override(cli):
    with pytest.raises(railvib.PresetError) as e:
        railvib.Screening("mevergnies", screening_overrides=["record_lead_per_distance=-1"])
    assert e.value.assignment == "record_lead_per_distance=-1"  # as given, without the prefix
    assert "[0, inf)" in str(e.value)
    r = cli("screen --set-screening record_lead_per_distance=-1", check=False)
    assert r.returncode == 2 and "[0, inf)" in r.stderr
    with pytest.raises(railvib.PresetError, match="no_such_key"):
        railvib.Screening("mevergnies", screening_overrides=["no_such_key=1"])
    with pytest.raises(railvib.ConfigError, match="unknown screening preset 'coarse'"):
        railvib.Screening("mevergnies", screening="coarse")
    with pytest.raises(railvib.ConfigError, match="both given"):
        railvib.Screening("mevergnies", railvib.ScreeningSettings(), screening="default")
    # A Screening keeps its own settings: a settings preset with it is refused, not ignored.
    with pytest.raises(railvib.ConfigError, match="keeps its own settings"):
        railvib.sensitivity(ONE_BOGIE, railvib.Screening("mevergnies"), speeds_m_per_s=[SPEED], distances_m=[10],
                            seeds=[1], params="k1", indicators=["ppv"], screening_overrides=COARSE)
    with pytest.raises(railvib.ConfigError, match="keeps its own settings"):
        railvib.verify(ONE_BOGIE, railvib.Screening("mevergnies"), speed_m_per_s=SPEED, screening="default")


def test_the_wavenumber_quadrature_is_a_setting():
    # [screening.ground.greens] as the CLI's --set-screening ground.greens.KEY=VALUE, as a
    # nested railvib.GreensSettings, and its bounds checked with the key's path.
    s = railvib.Screening("mevergnies", screening_overrides=["ground.greens.rel_tol=1e-7"]).settings
    assert s.ground.greens.rel_tol == 1e-7
    assert s.ground.greens.gauss_points == railvib.GreensSettings().gauss_points
    by_field = railvib.ScreeningSettings()
    by_field.ground.greens.rel_tol = 1e-7
    assert by_field.to_dict() == s.to_dict()
    bad = railvib.ScreeningSettings()
    bad.ground.greens.max_cutoff_over_ks = 2.0
    with pytest.raises(railvib.ConfigError, match="screening.ground.greens.max_cutoff_over_ks"):
        railvib.Screening("mevergnies", bad)
