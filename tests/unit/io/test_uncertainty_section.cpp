// The [uncertainty] section of a site or vehicle preset (io/uncertainty_loader.hpp
// ParsePresetUncertainty, issue 19): the strict preset loaders skip it, so the parameters
// and their resolved TOML (preset dump, the reports) are the plain preset's and still
// round-trip; its keys are qualified with the preset's kind; MergeUncertainty refuses a
// key given twice, naming both places.
#include <catch2/catch.hpp>

#include <string>

#include "railvib/core/error.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/io/uncertainty_loader.hpp"

using namespace railvib;

namespace {

const std::string kSection =
    "\n[uncertainty]\ndescription = \"soil spreads\"\n"
    "[[uncertainty.input]]\nkey = \"soil.half_space.young_modulus_Pa\"\ndistribution = \"lognormal\"\n"
    "mean = 129e6\nsd = 19e6\n"
    "[[uncertainty.input]]\nkey = \"site:soil.half_space.density_kg_per_m3\"\ndistribution = \"normal\"\n"
    "mean = 1600\nsd = 50\n"
    "[[uncertainty.input]]\nkey = \"unevenness:seed\"\ndistribution = \"uniform_integer\"\nlow = 1\nhigh = 9\n";

std::string SiteText() { return io::ResolvePreset(io::PresetKind::kSite, "mevergnies").text; }

}  // namespace

TEST_CASE("A site preset's [uncertainty] section: skipped by the loader, the parameters round-trip, keys qualified",
          "[io][preset][uncertainty]") {
  const std::string plain = SiteText(), with = plain + kSection;
  const auto a = io::ParseSite(plain, "plain.toml"), b = io::ParseSite(with, "with.toml");
  CHECK(io::ToToml(a) == io::ToToml(b));
  // The resolved TOML (what preset dump and the reports write) reads back to the same text.
  CHECK(io::ToToml(io::ParseSite(io::ToToml(b), "roundtrip")) == io::ToToml(b));
  // Overrides still cannot reach into the section (it is not a parameter).
  CHECK_THROWS_AS(io::ParseSite(with, "with.toml", {"uncertainty.description=x"}), ConfigError);
  const auto spec = io::ParsePresetUncertainty(with, "with.toml", io::PresetKind::kSite);
  REQUIRE(spec.inputs.size() == 3);
  CHECK(spec.inputs[0].key == "site:soil.half_space.young_modulus_Pa");
  CHECK(spec.inputs[0].target == io::InputTarget::kSite);
  CHECK(spec.inputs[0].preset_key == "soil.half_space.young_modulus_Pa");
  CHECK(spec.inputs[0].where == "with.toml: [uncertainty] input[0] (site:soil.half_space.young_modulus_Pa)");
  CHECK(spec.inputs[1].key == "site:soil.half_space.density_kg_per_m3");
  CHECK(spec.inputs[2].target == io::InputTarget::kSeed);
  CHECK(spec.description == "soil spreads");
  CHECK(io::ParsePresetUncertainty(plain, "plain.toml", io::PresetKind::kSite).inputs.empty());
  // A vehicle preset's relative keys are the vehicle's.
  const std::string vehicle = io::ResolvePreset(io::PresetKind::kVehicle, "thalys").text +
                              "\n[uncertainty]\n[[uncertainty.input]]\nkey = \"bogie_types[0].wheelset_mass_kg\"\n"
                              "distribution = \"normal\"\nmean = 2020\nsd = 50\n";
  CHECK(io::ToToml(io::ParseVehicle(vehicle, "v.toml")) == io::ToToml(io::LoadVehicle("thalys")));
  const auto vspec = io::ParsePresetUncertainty(vehicle, "v.toml", io::PresetKind::kVehicle);
  REQUIRE(vspec.inputs.size() == 1);
  CHECK(vspec.inputs[0].key == "vehicle:bogie_types[0].wheelset_mass_kg");
}

TEST_CASE("Merging the presets' sections and a file: order kept, a key given twice names both places",
          "[io][preset][uncertainty]") {
  const auto site = io::ParsePresetUncertainty(SiteText() + kSection, "with.toml", io::PresetKind::kSite);
  const auto file = io::ParseUncertainty(
      "kind = \"uncertainty\"\n[[input]]\nkey = \"unevenness:level_factor\"\ndistribution = \"uniform\"\nlow = 0.5\n"
      "high = 1.5\n",
      "u.toml");
  const auto merged = io::MergeUncertainty({site, io::UncertaintySpec{}, file});
  REQUIRE(merged.inputs.size() == 4);
  CHECK(merged.inputs[3].key == "unevenness:level_factor");
  CHECK(merged.display == "with.toml [uncertainty] + u.toml");
  const auto dup = io::ParseUncertainty(
      "kind = \"uncertainty\"\n[[input]]\nkey = \"site:soil.half_space.density_kg_per_m3\"\ndistribution = \"normal\"\n"
      "mean = 1500\nsd = 10\n",
      "dup.toml");
  REQUIRE_THROWS_WITH(io::MergeUncertainty({site, dup}),
                      Catch::Contains("dup.toml: input[0] (site:soil.half_space.density_kg_per_m3)") &&
                          Catch::Contains("also given by with.toml: [uncertainty] input[1]"));
}
