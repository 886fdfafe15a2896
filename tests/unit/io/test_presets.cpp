// Presets: every built-in loads; strict reading errors name file, key, value and range.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <string>

#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/builtin_presets.hpp"
#include "railvib/io/preset_loader.hpp"

using namespace railvib;
using Catch::Contains;

namespace {
std::string ThalysText() { return io::ResolvePreset(io::PresetKind::kVehicle, "thalys").text; }
std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  REQUIRE(pos != std::string::npos);
  return s.replace(pos, from.size(), to);
}
}  // namespace

TEST_CASE("All built-in presets load and validate", "[io][preset]") {
  REQUIRE(io::BuiltinNames(io::PresetKind::kVehicle).size() == 4);
  for (const auto& n : io::BuiltinNames(io::PresetKind::kVehicle)) CHECK_NOTHROW(io::LoadVehicle(n));
  for (const auto& n : io::BuiltinNames(io::PresetKind::kSite)) CHECK_NOTHROW(io::LoadSite(n));
}

TEST_CASE("Bad value: the message names the file, key, value and range", "[io][preset][error]") {
  const std::string text = Replace(ThalysText(), "bogie_mass_kg = 4200", "bogie_mass_kg = -4200");
  REQUIRE_THROWS_WITH(io::ParseVehicle(text, "my_train.toml"),
                      Contains("my_train.toml") && Contains("bogie_types[0].bogie_mass_kg") &&
                          Contains("-4200") && Contains("(0, inf)"));
}

TEST_CASE("Unknown key: the message names it and suggests the right one", "[io][preset][error]") {
  const std::string text = Replace(ThalysText(), "bogie_mass_kg = 4200", "bogie_mas_kg = 4200");
  REQUIRE_THROWS_WITH(io::ParseVehicle(text, "t.toml"),
                      Contains("t.toml") && (Contains("bogie_mas_kg") || Contains("bogie_mass_kg")));
  // A key in the wrong unit is unknown too (km/h or kN keys fail loudly).
  const std::string kn = Replace(ThalysText(), "bogie_mass_kg = 4200", "bogie_mass_kg = 4200\nbogie_mass_t = 4.2");
  REQUIRE_THROWS_WITH(io::ParseVehicle(kn, "t.toml"), Contains("unknown key 'bogie_types[0].bogie_mass_t'"));
}

TEST_CASE("Missing key: the message names it with its unit and meaning", "[io][preset][error]") {
  const std::string text = Replace(ThalysText(), "bogie_mass_kg = 4200\n", "");
  REQUIRE_THROWS_WITH(io::ParseVehicle(text, "t.toml"),
                      Contains("missing key 'bogie_types[0].bogie_mass_kg'") && Contains("kg"));
}

TEST_CASE("Wrong type and bad choice are errors", "[io][preset][error]") {
  REQUIRE_THROWS_WITH(io::ParseVehicle(Replace(ThalysText(), "bogie_mass_kg = 4200", "bogie_mass_kg = \"heavy\""), "t.toml"),
                      Contains("bogie_types[0].bogie_mass_kg") && Contains("a string"));
  REQUIRE_THROWS_WITH(io::ParseVehicle(Replace(ThalysText(), "model = \"hertz_jenkins\"", "model = \"linear\""), "t.toml"),
                      Contains("contact.model") && Contains("hertz_jenkins"));
  REQUIRE_THROWS_WITH(io::ParseVehicle("kind = \"site\"\n", "t.toml"), Contains("kind"));
  REQUIRE_THROWS_WITH(io::ParseVehicle("x = [1,", "t.toml"), Contains("t.toml:1") && Contains("syntax"));
}

TEST_CASE("Non-ASCII text outside strings and comments is refused before toml++ parses it", "[io][preset][error]") {
  // toml++ 3.3.0 reaches __builtin_unreachable on such text (src/io/toml_archive.cpp);
  // each case here is an input of that kind, several found by fuzz/fuzz_preset_loader.
  const std::string e_acute = "\xC3\xA9";  // U+00E9
  REQUIRE_THROWS_WITH(io::ParseVehicle("name = 150" + e_acute + "\n", "t.toml"),
                      Contains("t.toml:1:11") && Contains("non-ASCII"));
  REQUIRE_THROWS_WITH(io::ParseVehicle("\nname" + e_acute + " = 1\n", "t.toml"), Contains("t.toml:2:5"));
  // A quote inside a token opens no string: the character after it is still code.
  REQUIRE_THROWS_WITH(io::ParseVehicle("a=197'-05-27T14:3~2''/:\xC8\x8Cs_Nxl", "t.toml"),
                      Contains("t.toml:1:24") && Contains("non-ASCII"));
  // A NUL byte is code, not the start of a line: the quote after it opens no string.
  REQUIRE_THROWS_WITH(io::ParseVehicle(std::string("a=394'-05-241T7u':2\0':\xC8\x8Cs_Nxl", 29), "t.toml"),
                      Contains("t.toml:1:23") && Contains("non-ASCII"));
  // A single-line string ends with its line.
  REQUIRE_THROWS_WITH(io::ParseVehicle("a = \"open\nb = 1" + e_acute + "\n", "t.toml"), Contains("t.toml:2:6"));
  // Inside strings, quoted keys and comments it is accepted: the error is the preset's own.
  for (const std::string& ok : {"name = \"M" + e_acute + "vergnies\" # " + e_acute + "\n",
                                "name = 'M" + e_acute + "vergnies'\n", "\"k" + e_acute + "\" = 1\n",
                                "a = [\n  \"" + e_acute + "\",\n  '" + e_acute + "' ]\n",
                                "t = { \"" + e_acute + "\" = 1 }\n", "s = '''\n" + e_acute + "'''\n"}) {
    INFO(ok);
    REQUIRE_THROWS_AS(io::ParseVehicle(ok, "t.toml"), ConfigError);
    REQUIRE_THROWS_WITH(io::ParseVehicle(ok, "t.toml"), !Contains("non-ASCII"));
  }
}

TEST_CASE("Cross-field checks: undefined bogie type, overlapping bogies", "[io][preset][error]") {
  REQUIRE_THROWS_WITH(io::ParseVehicle(Replace(ThalysText(), "type = \"standard\"", "type = \"power\""), "t.toml"),
                      Contains("bogies[0].type") && Contains("\"power\""));
  REQUIRE_THROWS_WITH(io::ParseVehicle(Replace(ThalysText(), "centre_position_m = 18.0750", "centre_position_m = 5.0"), "t.toml"),
                      Contains("bogies[1].centre_position_m"));
}

TEST_CASE("Overrides given with --set go through the same strict reader", "[io][preset]") {
  const auto v = io::LoadVehicle("thalys", {"bogie_types[0].primary_stiffness_N_per_m=1.5e6"});
  CHECK(v.bogie_types[0].primary_stiffness == 1.5e6);
  CHECK_THROWS_WITH(io::LoadVehicle("thalys", {"bogie_types[0].primary_stifness_N_per_m=1.5e6"}),
                    Contains("primary_stifness_N_per_m") && Contains("does not exist"));
  CHECK_THROWS_WITH(io::LoadVehicle("thalys", {"bogie_types[0].primary_stiffness_N_per_m=-1"}),
                    Contains("primary_stiffness_N_per_m") && Contains("(0, inf)"));
  const auto s = io::LoadSite("mevergnies", {"track.support.railpad_stiffness_N_per_m=200e6"});
  CHECK(s.track.support.railpad_stiffness == 200e6);
}

TEST_CASE("Resolved presets written as TOML read back identically", "[io][preset][roundtrip]") {
  for (const auto& n : io::BuiltinNames(io::PresetKind::kVehicle)) {
    const auto v = io::LoadVehicle(n);
    const auto back = io::ParseVehicle(io::ToToml(v, "resolved"), "roundtrip");
    CHECK(io::ToToml(back) == io::ToToml(v));
  }
  const auto s = io::LoadSite("mevergnies");
  CHECK(io::ToToml(io::ParseSite(io::ToToml(s), "roundtrip")) == io::ToToml(s));
}

TEST_CASE("Train geometries give the paper's passage frequencies at 150 km/h", "[io][preset][geometry]") {
  const double v = units::KmhToMps(150.0);
  constexpr double kPaperRounding = 0.05;  // the paper quotes 2-3 significant digits
  struct Expect {
    std::string name;
    double f_a, f_b, f_c;
  };
  for (const Expect& e : {Expect{"thalys", 13.9, 2.2, 2.2}, Expect{"eurostar", 13.9, 2.2, 2.2},
                          Expect{"ice", 16.7, 2.4, 1.7}, Expect{"freight", 16.7, 0.0, 1.6}}) {
    const auto t = io::LoadVehicle(e.name);
    INFO(e.name);
    CHECK_THAT(v / t.nominal.axle_spacing, Catch::Matchers::WithinRel(e.f_a, kPaperRounding));
    CHECK_THAT(v / t.nominal.carriage_length, Catch::Matchers::WithinRel(e.f_c, kPaperRounding));
    if (e.f_b > 0) CHECK_THAT(v / t.nominal.bogie_distance, Catch::Matchers::WithinRel(e.f_b, kPaperRounding));
    // The nominal carriage length is the train's actual periodicity: the most
    // common spacing between successive bogie centres (Jacobs) or between the
    // same bogie of successive cars (conventional) equals L_c.
    const auto axles = vehicle::Axles(t);
    int matches = 0;
    for (std::size_t i = 0; i < t.bogies.size(); ++i)
      for (std::size_t j = i + 1; j < t.bogies.size(); ++j)
        if (std::abs(t.bogies[j].centre_position - t.bogies[i].centre_position - t.nominal.carriage_length) < 1e-6)
          ++matches;
    CHECK(matches >= 4);
  }
  CHECK(vehicle::Axles(io::LoadVehicle("thalys")).size() == 26);
  CHECK(vehicle::Axles(io::LoadVehicle("eurostar")).size() == 48);
  CHECK(vehicle::Axles(io::LoadVehicle("ice")).size() == 32);
  CHECK(vehicle::Axles(io::LoadVehicle("freight")).size() == 24);
}

// presets/screening/default.toml is the struct's defaults, key for key and bit for bit
// (KeyTextArchive writes doubles in hexfloat), and it round-trips through ToToml.
TEST_CASE("The default screening settings preset holds ScreeningSettings' defaults exactly", "[io][presets][settings]") {
  const auto key_text = [](screening::ScreeningSettings s) {
    std::ostringstream out;
    KeyTextArchive a(out);
    Serialize(a, s);
    return out.str();
  };
  const auto loaded = io::LoadScreeningSettings("default");
  CHECK(key_text(loaded) == key_text(screening::ScreeningSettings{}));
  CHECK(key_text(io::ParseScreeningSettings(io::ToToml(loaded), "round trip")) == key_text(loaded));
  const auto changed = io::LoadScreeningSettings("default", {"screening.ground.remainder_reach_m=300"});
  CHECK(changed.ground.remainder_reach == 300.0);
  CHECK_THROWS_WITH(io::LoadScreeningSettings("default", {"screening.kernel_tolerance=0.5"}),
                    Contains("screening.kernel_tolerance") && Contains("(0, 0.01]"));
  CHECK_THROWS_AS(io::ParseSite(io::ToToml(loaded), "a settings file"), ConfigError);  // its kind is not site
}

// presets/verification/default.toml is the time-domain settings' defaults, key for key and
// bit for bit (TrainTrackSettings{}, GroundSettings{}), and it round-trips through ToToml.
TEST_CASE("The default verification settings preset holds TrainTrackSettings' and GroundSettings' defaults exactly",
          "[io][presets][settings]") {
  const auto key_text = [](const comparison::VerificationSettings& s) { return CanonicalText(s); };
  const auto loaded = io::LoadVerificationSettings("default");
  CHECK(key_text(loaded) == key_text(comparison::VerificationSettings{}));
  CHECK(CanonicalText(loaded.train_track) == CanonicalText(timedomain::TrainTrackSettings{}));
  CHECK(CanonicalText(loaded.ground) == CanonicalText(timedomain::GroundSettings{}));
  CHECK(key_text(io::ParseVerificationSettings(io::ToToml(loaded), "round trip")) == key_text(loaded));
  // With and without the prefix, and in the nested tables.
  const auto changed = io::LoadVerificationSettings(
      "default", {"verification.dt_s=5e-4", "max_duration_s=1.5", "ground.window_taper_m=30",
                  "verification.ground.ground.remainder_reach_m=300"});
  CHECK(changed.train_track.dt == 5e-4);
  CHECK(changed.train_track.max_duration == 1.5);
  CHECK(changed.ground.window_taper == 30.0);
  CHECK(changed.ground.ground.remainder_reach == 300.0);
  // A bad value names the override as given, the key, the value and the range.
  try {
    io::LoadVerificationSettings("default", {"max_mean_newton_fraction=2"});
    FAIL("no error");
  } catch (const io::OverrideError& e) {
    CHECK(e.assignment == "max_mean_newton_fraction=2");
    CHECK_THAT(e.what(), Contains("built-in preset 'default'") && Contains("verification.max_mean_newton_fraction") &&
                             Contains("= 2") && Contains("(0, 1]"));
  }
  CHECK_THROWS_WITH(io::LoadVerificationSettings("default", {"ground.window_taper_m=0"}),
                    Contains("verification.ground.window_taper_m") && Contains("(0, inf)"));
  CHECK_THROWS_WITH(io::LoadVerificationSettings("default", {"no_such_key=1"}), Contains("no_such_key"));
  // A file of another kind is refused, and so is a verification file where a screening one is asked for.
  CHECK_THROWS_WITH(io::ParseVerificationSettings(io::ToToml(screening::ScreeningSettings{}), "a screening file"),
                    Contains("a screening file") && Contains("kind = \"verification\""));
  CHECK_THROWS_AS(io::ParseScreeningSettings(io::ToToml(loaded), "a verification file"), ConfigError);
  CHECK(io::DeclaredKind(io::ToToml(loaded), "x") == io::PresetKind::kVerification);

  // The keys railvib verify takes from the screening: a value neither the default nor the
  // screening's is refused, naming the key.
  screening::ScreeningSettings coarse;
  coarse.max_freq = 50.0;
  CHECK_NOTHROW(comparison::CheckTakenFromScreening(loaded, coarse, true));
  comparison::VerificationSettings bad = loaded;
  bad.train_track.max_freq = 70.0;
  CHECK_THROWS_WITH(comparison::CheckTakenFromScreening(bad, coarse, true),
                    Contains("'verification.max_freq_Hz' = 70") && Contains("screening.max_freq_Hz = 50"));
  bad = loaded;
  bad.ground.df = 0.1;
  CHECK_NOTHROW(comparison::CheckTakenFromScreening(bad, coarse, false));  // the time domain alone uses it
  CHECK_THROWS_WITH(comparison::CheckTakenFromScreening(bad, coarse, true), Contains("'verification.ground.df_Hz'"));
}
