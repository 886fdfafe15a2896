// The screening's disk cache of its track and receiver transfers (transfer_cache.hpp):
// a run from the cache is bit for bit the run that built it; a corrupt file or changed
// parameters rebuild.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "railvib/core/units.hpp"
#include "railvib/io/directory_store.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/screening/screening.hpp"

using namespace railvib;
namespace fs = std::filesystem;

namespace {

struct CacheDir {
  fs::path path;
  CacheDir() {
    static int counter = 0;
    path = fs::temp_directory_path() /
           ("railvib_transfer_cache_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path);
  }
  ~CacheDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::vector<fs::path> TransferFiles() const {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(path))
      if (e.path().filename().string().rfind("transfer-", 0) == 0) out.push_back(e.path());
    return out;
  }
};

screening::ScreeningSettings Settings(const CacheDir& dir) {
  screening::ScreeningSettings s;
  s.max_freq = 40.0;     // a small grid: the test is about the cache, not the physics
  s.sample_rate = 96.0;
  s.store = std::make_shared<const io::DirectoryStore>(dir.path.string());
  return s;
}

screening::ScreeningCase Case(screening::Excitation e) {
  screening::ScreeningCase c;
  c.speed = units::KmhToMps(200.0);
  c.distances = {8.0, 30.0};
  c.excitation = e;
  return c;
}

// Identical, not close: the cache stores the numbers bit for bit.
void RequireIdentical(const screening::ScreeningResult& a, const screening::ScreeningResult& b) {
  REQUIRE(a.receivers.size() == b.receivers.size());
  for (std::size_t r = 0; r < a.receivers.size(); ++r) {
    CHECK(a.receivers[r].velocity == b.receivers[r].velocity);
    CHECK(a.receivers[r].spectrum == b.receivers[r].spectrum);
    CHECK(a.receivers[r].indicators.ppv == b.receivers[r].indicators.ppv);
  }
  CHECK(a.rail_deflection == b.rail_deflection);
  CHECK(a.ballast_force == b.ballast_force);
}

}  // namespace

TEST_CASE("a new Screening reads the transfers an earlier one wrote, and runs identically", "[screening][cache]") {
  const CacheDir dir;
  const io::SiteParams site = io::LoadSite("mevergnies");
  const io::VehicleParams thalys = io::LoadVehicle("thalys");
  const auto full = Case(screening::Excitation::kFull);

  const screening::Screening first(site, Settings(dir));
  const auto built = first.Run(thalys, full);
  CHECK(first.cache_stats().num_disk_loads == 0);
  // One track transfer, two receivers, one contact table (the bogies share a wheelbase).
  CHECK(first.cache_stats().num_disk_saves == 4);
  REQUIRE(dir.TransferFiles().size() == 4);

  const screening::Screening second(site, Settings(dir));
  const auto loaded = second.Run(thalys, full);
  CHECK(second.cache_stats().num_disk_loads == 4);
  CHECK(second.cache_stats().num_disk_saves == 0);
  RequireIdentical(built, loaded);

  SECTION("a corrupt file is rebuilt, to the same numbers") {
    for (const fs::path& p : dir.TransferFiles()) {
      std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(static_cast<std::streamoff>(fs::file_size(p) / 2));
      f.put('\x5a');
    }
    const screening::Screening third(site, Settings(dir));
    const auto rebuilt = third.Run(thalys, full);
    CHECK(third.cache_stats().num_disk_loads == 0);
    CHECK(third.cache_stats().num_disk_saves == 4);
    RequireIdentical(built, rebuilt);
  }
  SECTION("a changed track parameter misses the cache") {
    io::SiteParams stiffer = site;
    stiffer.track.support.railpad_stiffness *= 1.5;
    const screening::Screening third(stiffer, Settings(dir));
    third.Run(thalys, full);
    CHECK(third.cache_stats().num_disk_loads == 0);
  }
  SECTION("disabled, it neither reads nor writes") {
    auto st = Settings(dir);
    st.use_disk_cache = false;
    const screening::Screening third(site, st);
    RequireIdentical(built, third.Run(thalys, full));
    CHECK(third.cache_stats().num_disk_loads == 0);
    CHECK(third.cache_stats().num_disk_saves == 0);
  }
}

TEST_CASE("a receiver cached by an axle-loads run gains its dynamic lines later", "[screening][cache]") {
  const CacheDir dir;
  const io::SiteParams site = io::LoadSite("mevergnies");
  const io::VehicleParams thalys = io::LoadVehicle("thalys");
  {
    const screening::Screening first(site, Settings(dir));
    first.Run(thalys, Case(screening::Excitation::kAxleLoads));
  }
  const screening::Screening second(site, Settings(dir));
  const auto after = second.Run(thalys, Case(screening::Excitation::kFull));
  CHECK(second.cache_stats().num_disk_loads == 3);  // the track transfer and the receivers
  CHECK(second.cache_stats().num_disk_saves == 3);  // the receivers, now with their lines, and the contact table

  auto st = Settings(dir);
  st.use_disk_cache = false;
  const screening::Screening fresh(site, st);
  RequireIdentical(fresh.Run(thalys, Case(screening::Excitation::kFull)), after);
}

TEST_CASE("the track spectra are the same interpolated bin by bin and from the lines kept after the first run",
          "[screening][cache]") {
  const CacheDir dir;
  auto st = Settings(dir);
  st.use_disk_cache = false;
  const screening::Screening s(io::LoadSite("mevergnies"), st);
  const io::VehicleParams thalys = io::LoadVehicle("thalys");
  const auto first = s.Run(thalys, Case(screening::Excitation::kFull));   // bin by bin
  s.Run(thalys, Case(screening::Excitation::kFull));                      // stores the lines
  const auto third = s.Run(thalys, Case(screening::Excitation::kFull));   // from them
  RequireIdentical(first, third);
}
