"""Presets from Python: the keys of `railvib preset dump`, attribute and key-path access,
overrides, and validation errors with the CLI's messages (railvib.PresetError)."""

import copy
import math
import os
import pickle

import pytest

import railvib
from conftest import ONE_BOGIE

K1 = "bogie_types[0].primary_stiffness_N_per_m"


def dump_lines(cli, name):
    """`railvib preset dump NAME` as {key: its line} (columns padded to the widest entry,
    which a long value overflows, so the value is looked for in the line)."""
    lines = cli(f"preset dump {name}").stdout.splitlines()
    assert lines[0].startswith("# ") and lines[1].startswith("key")
    return {line.split()[0]: line for line in lines[2:]}


@pytest.mark.parametrize("kind,name", [("vehicle", "thalys"), ("vehicle", "freight"), ("site", "mevergnies")])
def test_keys_and_values_are_those_of_preset_dump(cli, kind, name):
    p = railvib.load_vehicle(name) if kind == "vehicle" else railvib.load_site(name)
    assert p.kind == kind
    cli_rows = dump_lines(cli, name)
    assert [r["key"] for r in p.dump()] == list(cli_rows)
    assert p.keys() == list(cli_rows)
    for row in p.dump():
        line = cli_rows[row["key"]]
        assert f"  {row['unit']}  " in line and f"  {row['range']}  " in line and f"  {row['value']}  " in line
        got = p[row["key"]]  # each key reads back the dumped value
        if isinstance(got, str):
            assert f'"{got}"' == row["value"]
        elif isinstance(got, bool):
            assert ("true" if got else "false") == row["value"]
        else:
            assert float(row["value"]) == got


def test_attribute_and_key_path_access_change_the_same_field():
    veh = railvib.load_vehicle("thalys")
    assert isinstance(veh.bogie_types, railvib.PresetTableArray)
    assert len(veh.bogie_types) >= 1 and len(veh.bogies) == 13
    bt = veh.bogie_types[0]
    assert isinstance(bt, railvib.PresetTable) and bt.path == "bogie_types[0]"
    veh.bogie_types[0].primary_stiffness_N_per_m = 1.5e6
    assert veh[K1] == 1.5e6 and bt.primary_stiffness_N_per_m == 1.5e6  # a view, not a copy
    veh["bogie_types[0].primary_damping_N_s_per_m"] = 3.25e4
    assert veh.bogie_types[0].primary_damping_N_s_per_m == 3.25e4
    assert veh.bogie_types[-1].name == veh.bogie_types[len(veh.bogie_types) - 1].name
    assert [b.type for b in veh.bogies][:2] == [veh.bogies[0].type, veh.bogies[1].type]
    veh.contact.model = "hertz_jenkins"
    veh.set("nominal_geometry.axle_spacing_m", 3)  # an int is a number
    assert veh.get("nominal_geometry.axle_spacing_m") == 3.0 and veh.get("no_such_key", 7) == 7
    assert "bogie_types[0].wheelset_mass_kg" in veh and "bogie_types[99].wheelset_mass_kg" not in veh
    assert "primary_stiffness_N_per_m" in dir(bt)
    d = veh.to_dict()
    assert d["bogie_types"][0]["primary_stiffness_N_per_m"] == 1.5e6
    # The change is in the preset text and reads back exactly.
    again = railvib.Vehicle.from_toml(veh.to_toml())
    assert again == veh and again[K1] == 1.5e6
    veh.validate()


def test_overrides_are_the_clis_set_vehicle(cli):
    veh = railvib.load_vehicle("thalys", overrides={K1: 1.5e6, "bogie_types[0].wheelset_mass_kg": 2100})
    ref = railvib.load_vehicle("thalys")
    diff = sorted(r["key"] for r, s in zip(veh.dump(), ref.dump()) if r["value"] != s["value"])
    assert diff == sorted([K1, "bogie_types[0].wheelset_mass_kg"])  # those two keys, nothing else
    assert veh[K1] == 1.5e6 and veh["bogie_types[0].wheelset_mass_kg"] == 2100.0
    # The same as "key=value" strings, as the CLI takes them.
    same = railvib.load_vehicle("thalys", overrides=[f"{K1}=1.5e6", "bogie_types[0].wheelset_mass_kg=2100"])
    assert same == veh
    site = railvib.load_site("mevergnies", overrides={"track.support.railpad_stiffness_N_per_m": 200e6})
    assert site.track.support.railpad_stiffness_N_per_m == 200e6


def test_a_value_outside_its_bound_is_a_preset_error_naming_key_value_and_range(cli):
    veh = railvib.load_vehicle("thalys")
    before = veh[K1]
    with pytest.raises(railvib.PresetError) as e:
        veh.bogie_types[0].primary_stiffness_N_per_m = -1.0
    err = e.value
    assert isinstance(err, ValueError) and isinstance(err, railvib.ConfigError)
    assert err.key == K1 and err.value == -1.0 and err.allowed == "(0, inf)"
    assert err.lower == 0.0 and err.upper == math.inf
    assert veh[K1] == before  # refused, not half-applied
    # The same message as the CLI's for the same value (its --set-vehicle error).
    r = cli(["modes", "--set-vehicle", f"{K1}=-1"], check=False)
    assert r.returncode == 2
    assert str(err) in r.stderr
    # The override form carries the assignment too.
    with pytest.raises(railvib.PresetError) as e2:
        railvib.load_vehicle("thalys", overrides={K1: -1})
    assert e2.value.key == K1 and e2.value.value == -1.0 and e2.value.allowed == "(0, inf)"
    assert e2.value.assignment == f"{K1}=-1"
    assert e2.value.reason in r.stderr and "built-in preset 'thalys'" in e2.value.preset


def test_choices_list_the_accepted_values_and_select_their_keys():
    veh = railvib.load_vehicle("thalys")
    with pytest.raises(railvib.PresetError) as e:
        veh.contact.model = "hertz"
    assert e.value.key == "contact.model" and e.value.value == "hertz"
    assert e.value.accepted == ["hertz_jenkins", "hertz_given"]
    # "hertz_given" makes its coefficient a key, which validation then requires > 0.
    assert "contact.hertz_coefficient_N_per_m1p5" not in veh
    veh.contact.model = "hertz_given"
    assert "contact.hertz_coefficient_N_per_m1p5" in veh
    with pytest.raises(railvib.PresetError) as e:
        veh.validate()
    assert e.value.key == "contact.hertz_coefficient_N_per_m1p5" and e.value.allowed == "(0, inf)"
    veh.contact.hertz_coefficient_N_per_m1p5 = 1e11
    veh.validate()


def test_cross_field_validation_has_the_message_of_preset_check(cli, tmp_path):
    veh = railvib.load_vehicle("thalys")
    veh.bogies[1].centre_position_m = 5.0  # within its bound, but it overlaps bogie 0
    with pytest.raises(railvib.PresetError) as e:
        veh.validate()
    assert e.value.key == "bogies[1].centre_position_m" and e.value.value == 5.0
    # `railvib preset check` of the same preset as a file says the same, with the file's name.
    path = tmp_path / "overlap.toml"
    veh.save(str(path))
    r = cli(["preset", "check", str(path)], check=False)
    assert r.returncode == 2
    message = str(e.value)
    assert message.startswith(veh.source + ": ")
    assert message[len(veh.source) + 2:] in r.stderr
    with pytest.raises(railvib.PresetError):  # and a computation refuses it
        railvib.modes(veh)


def test_unknown_keys_wrong_types_and_indices():
    veh = railvib.load_vehicle("thalys")
    with pytest.raises(AttributeError, match="primary_stifness_N_per_m.*primary_stiffness_N_per_m"):
        veh.bogie_types[0].primary_stifness_N_per_m = 1.0
    with pytest.raises(KeyError, match="does not exist"):
        veh["contact.no_such_key"]
    with pytest.raises(IndexError, match=r"index \[99\] is outside the allowed range \[0, 12\] of 'bogies'"):
        veh.bogies[99]
    with pytest.raises(TypeError, match="expects a number"):
        veh.bogie_types[0].primary_stiffness_N_per_m = "1.5e6"
    with pytest.raises(TypeError, match="expects a number"):
        veh.bogie_types[0].primary_stiffness_N_per_m = True
    with pytest.raises(TypeError, match="is a table"):
        veh.contact = {}
    site = railvib.load_site("mevergnies")
    with pytest.raises(TypeError, match="whole number"):
        site.track.elements_per_bay = 2.5
    with pytest.raises(railvib.PresetError) as e:
        site.track.elements_per_bay = 64
    assert e.value.key == "track.elements_per_bay" and e.value.allowed == "[1, 32]"
    site.track.elements_per_bay = 8
    assert site["track.elements_per_bay"] == 8


def test_unknown_preset_names_list_the_built_ins(cli):
    with pytest.raises(railvib.ConfigError) as e:
        railvib.load_vehicle("tgv")
    r = cli("modes --vehicle tgv", check=False)
    assert r.returncode == 2 and str(e.value) in r.stderr
    assert set(railvib.builtin_presets()["vehicle"]) >= {"thalys", "eurostar", "ice", "freight"}
    assert railvib.preset_text("mevergnies", kind="site") == cli("preset show mevergnies").stdout
    with pytest.raises(railvib.ConfigError, match="does not exist"):
        railvib.load_site(os.path.join(os.path.dirname(ONE_BOGIE), "no_such_site.toml"))


def test_copies_are_independent_and_pickle_round_trips():
    veh = railvib.load_vehicle(ONE_BOGIE)
    assert veh.name == "thalys_one_bogie" and veh.source == ONE_BOGIE
    for other in (veh.copy(), copy.copy(veh), copy.deepcopy(veh), pickle.loads(pickle.dumps(veh))):
        assert other == veh and other.source == veh.source
        other.bogie_types[0].wheelset_mass_kg = 1234.0
        assert other != veh and veh.bogie_types[0].wheelset_mass_kg == 2020.0
    axles = veh.axles()
    # N = g (m_c + m_b + 2 m_w) / 2 per axle, vehicle_params.hpp (Table 1 of the fixture).
    expected = 9.80665 * (20450 + 4200 + 2 * 2020) / 2
    few_ulps = 1e-14  # the library sums the masses in its own order
    assert axles["static_load_N"] == pytest.approx([expected, expected], rel=few_ulps)
    assert len(axles["position_m"]) == 2
