// GreensTable: interpolation accuracy against direct evaluation, determinism across
// thread counts, memory and disk caches (reuse, corrupt and mismatched files), range checks.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <random>

#include "oracles/boussinesq.hpp"
#include "railvib/core/blob_store.hpp"
#include "railvib/core/error.hpp"
#include "railvib/soil/greens_cache.hpp"
#include "railvib/soil/greens_table.hpp"
#include "soil_test_util.hpp"

using namespace railvib;
using namespace railvib::soil;

namespace {
// A store in memory (core/blob_store.hpp), whose blobs the tests can damage: the soil's
// side of the interface, without files (io's directory store has its own tests).
class MemoryStore final : public BlobStore {
 public:
  std::optional<Blob> Load(const std::string& name) const override {
    const auto it = blobs.find(name);
    if (it == blobs.end()) return std::nullopt;
    auto copy = std::make_shared<const std::vector<char>>(it->second);
    return Blob(copy, std::span<const char>(copy->data(), copy->size()));
  }
  bool Save(const std::string& name, std::span<const char> bytes) const override {
    blobs[name].assign(bytes.begin(), bytes.end());
    return true;
  }
  std::string Where() const override { return "memory"; }
  mutable std::map<std::string, std::vector<char>> blobs;
};
GreensGridSpec SmallGrid() {
  GreensGridSpec g;
  g.df = 2.5;
  g.num_freqs = 41;  // 0 .. 100 Hz
  g.r_min = 0.5;
  g.r_max = 60.0;
  return g;
}
}  // namespace

TEST_CASE("Table interpolation matches direct evaluation", "[soil][table]") {
  const SoilParams s = test::Mevergnies();
  GreensTableSettings opt;
  opt.use_disk_cache = false;
  const GreensTable table(s, SmallGrid(), {}, opt);
  const GreensFunction g(s);
  const oracles::Boussinesq b(s.half_space.young_modulus, s.half_space.poisson_ratio);
  std::mt19937_64 rng(20150101);  // fixed seed
  std::uniform_real_distribution<double> ur(0.5, 60.0);
  std::uniform_int_distribution<std::size_t> uk(0, 40);
  // Cubic interpolation of r G e^{i Re(k_R) r} at 6 points per Rayleigh wavelength:
  // where the Rayleigh wave dominates (|G| > 0.1 G_static) the residual P/S-wave beats
  // interpolate to ~1e-4 of |G|; where damping has made G small, the P wave (attenuated
  // less) carries a residual phase and the error is bounded against 1e-3 G_static.
  constexpr double kInterpTolLarge = 3e-4;  // [-] relative to |G|, |G| > 0.1 G_static
  constexpr double kInterpTolSmall = 3e-3;  // [-] relative to max(|G|, 1e-3 G_static)
  double worst_large = 0.0, worst_small = 0.0;
  for (int n = 0; n < 80; ++n) {
    const double r = ur(rng);
    const std::size_t k = uk(rng);
    const Complex direct = g(r, 2.0 * std::numbers::pi * table.frequency(k));
    const double st = b.SurfaceFlexibility(r);
    const double err = std::abs(table(r, k) - direct);
    if (std::abs(direct) > 0.1 * st) worst_large = std::max(worst_large, err / std::abs(direct));
    worst_small = std::max(worst_small, err / std::max(std::abs(direct), 1e-3 * st));
  }
  INFO("worst interpolation errors " << worst_large << " (large |G|), " << worst_small);
  CHECK(worst_large < kInterpTolLarge);
  CHECK(worst_small < kInterpTolSmall);
  // Exact at a grid node apart from the e^{+-i k r} round trip.
  CHECK(std::abs(table(0.5, 10) - g(0.5, 2.0 * std::numbers::pi * 25.0)) <
        1e-5 * std::abs(table(0.5, 10)));
  // Batch call equals the scalar call.
  const std::vector<double> rs = {0.5, 1.7, 33.0, 60.0};
  std::vector<Complex> out(rs.size());
  table.Evaluate(7, rs, out);
  for (std::size_t i = 0; i < rs.size(); ++i) CHECK(out[i] == table(rs[i], 7));
}

TEST_CASE("Table build is deterministic across thread counts", "[soil][table]") {
  GreensGridSpec grid = SmallGrid();
  grid.num_freqs = 9;
  GreensTableSettings one, two;
  one.use_disk_cache = two.use_disk_cache = false;
  one.num_threads = 1;
  two.num_threads = 2;
  const GreensTable a(test::Mevergnies(), grid, {}, one), b(test::Mevergnies(), grid, {}, two);
  for (std::size_t k = 0; k < grid.num_freqs; ++k)
    for (double r : {0.5, 7.3, 59.9}) CHECK(a(r, k) == b(r, k));
}

TEST_CASE("Table caches: memory, store, corrupt and mismatched blobs", "[soil][table][cache]") {
  const auto store = std::make_shared<MemoryStore>();
  GreensGridSpec grid = SmallGrid();
  grid.num_freqs = 6;
  GreensTableSettings opt;
  opt.store = store;
  opt.memory = std::make_shared<GreensTableCache>();
  const GreensTable first(test::Mevergnies(), grid, {}, opt);
  CHECK(first.source() == GreensTableSource::kBuilt);
  const std::string name = GreensBlobName(first.key());
  REQUIRE(store->blobs.count(name) == 1);
  CHECK(store->blobs.size() == 1);
  std::vector<char>& blob = store->blobs[name];

  const GreensTable again(test::Mevergnies(), grid, {}, opt);
  CHECK(again.source() == GreensTableSource::kMemoryCache);

  opt.memory->Clear();
  const GreensTable from_disk(test::Mevergnies(), grid, {}, opt);
  CHECK(from_disk.source() == GreensTableSource::kDiskCache);
  for (std::size_t k = 0; k < grid.num_freqs; ++k) CHECK(from_disk(12.3, k) == first(12.3, k));

  // Corrupt the blob (flip a byte in the data): ignored and rebuilt.
  blob[blob.size() / 2] ^= 0x5a;
  opt.memory->Clear();
  const GreensTable rebuilt(test::Mevergnies(), grid, {}, opt);
  CHECK(rebuilt.source() == GreensTableSource::kBuilt);
  CHECK(rebuilt(12.3, 3) == first(12.3, 3));
  // Truncated blob: ignored too.
  store->blobs[name].resize(100);
  opt.memory->Clear();
  CHECK(GreensTable(test::Mevergnies(), grid, {}, opt).source() == GreensTableSource::kBuilt);

  // Another soil, grid or tolerance is another key (and file).
  SoilParams other = test::Mevergnies();
  other.half_space.viscous_damping = 5e-4;
  GreensSettings tighter;
  tighter.rel_tol = 1e-7;
  GreensGridSpec grid2 = grid;
  grid2.r_max = 61.0;
  opt.memory->Clear();
  CHECK(GreensTable(other, grid, {}, opt).key() != first.key());
  CHECK(GreensTable(test::Mevergnies(), grid, tighter, opt).key() != first.key());
  CHECK(GreensTable(test::Mevergnies(), grid2, {}, opt).key() != first.key());
  // A blob of another key under this key's name is rejected (key text inside).
  store->blobs[name] = store->blobs.at(GreensBlobName(GreensTable(other, grid, {}, opt).key()));
  opt.memory->Clear();
  const GreensTable guarded(test::Mevergnies(), grid, {}, opt);
  CHECK(guarded.source() == GreensTableSource::kBuilt);
  CHECK(guarded(12.3, 3) == first(12.3, 3));
  opt.memory->Clear();
  // use_disk_cache false: the store is neither read nor written.
  GreensTableSettings off = opt;
  off.use_disk_cache = false;
  store->blobs.clear();
  CHECK(GreensTable(test::Mevergnies(), grid, {}, off).source() == GreensTableSource::kBuilt);
  CHECK(store->blobs.empty());
  // No memory cache given: nothing is kept between constructions.
  GreensTableSettings none = off;
  none.memory = nullptr;
  CHECK(GreensTable(test::Mevergnies(), grid, {}, none).source() == GreensTableSource::kBuilt);
  CHECK(GreensTable(test::Mevergnies(), grid, {}, none).source() == GreensTableSource::kBuilt);
}

TEST_CASE("Table memory cache: owned by the caller, bounded, least recently used first", "[soil][table][cache]") {
  GreensGridSpec grid = SmallGrid();
  grid.num_freqs = 4;
  GreensGridSpec grid2 = grid, grid3 = grid;
  grid2.r_max = 50.0;
  grid3.r_max = 40.0;
  GreensTableSettings probe;
  probe.use_disk_cache = false;
  probe.memory = std::make_shared<GreensTableCache>();
  (void)GreensTable(test::Mevergnies(), grid, {}, probe);
  const std::size_t one = probe.memory->bytes();  // the largest of the three tables
  REQUIRE(one > 0);
  REQUIRE(probe.memory->size() == 1);

  // Room for two tables of this size: a third drops the one used longest ago.
  GreensTableSettings opt = probe;
  opt.memory = std::make_shared<GreensTableCache>(2 * one);
  const GreensTable a(test::Mevergnies(), grid, {}, opt), b(test::Mevergnies(), grid2, {}, opt);
  CHECK(opt.memory->size() == 2);
  CHECK(GreensTable(test::Mevergnies(), grid, {}, opt).source() == GreensTableSource::kMemoryCache);  // a: newest
  const GreensTable c(test::Mevergnies(), grid3, {}, opt);
  CHECK(opt.memory->size() == 2);
  CHECK(opt.memory->bytes() <= opt.memory->max_bytes());
  CHECK(GreensTable(test::Mevergnies(), grid, {}, opt).source() == GreensTableSource::kMemoryCache);
  CHECK(GreensTable(test::Mevergnies(), grid2, {}, opt).source() == GreensTableSource::kBuilt);  // b went
  CHECK(b(12.3, 2) == GreensTable(test::Mevergnies(), grid2, {}, probe)(12.3, 2));  // b itself lives on

  // A table larger than the whole cache is not kept; two caches do not share.
  GreensTableSettings tiny = probe;
  tiny.memory = std::make_shared<GreensTableCache>(one / 2);
  CHECK(GreensTable(test::Mevergnies(), grid, {}, tiny).source() == GreensTableSource::kBuilt);
  CHECK(tiny.memory->size() == 0);
  GreensTableSettings other = probe;
  other.memory = std::make_shared<GreensTableCache>();
  CHECK(GreensTable(test::Mevergnies(), grid, {}, other).source() == GreensTableSource::kBuilt);
}

TEST_CASE("Table range and grid checks", "[soil][table]") {
  GreensGridSpec grid = SmallGrid();
  grid.num_freqs = 3;
  GreensTableSettings opt;
  opt.use_disk_cache = false;
  const GreensTable t(test::Mevergnies(), grid, {}, opt);
  REQUIRE_THROWS_WITH(t(0.4, 0), Catch::Matchers::Contains("r = 0.4") && Catch::Matchers::Contains("[0.5, 60]"));
  REQUIRE_THROWS_WITH(t(1.0, 3), Catch::Matchers::Contains("frequency index 3"));
  grid.r_max = 0.2;
  REQUIRE_THROWS_WITH(GreensTable(test::Mevergnies(), grid, {}, opt), Catch::Matchers::Contains("'r_max' = 0.2"));
}

TEST_CASE("Frequency-interpolated rows match integrated ones", "[soil][table]") {
  // df = 0.05 Hz, r_max = 40 m: the P-wave beat turns by 0.08 rad per stride, so the
  // stride-2 table interpolates every other frequency in f.
  GreensGridSpec grid;
  grid.df = 0.05;
  grid.num_freqs = 401;  // 0 .. 20 Hz
  grid.r_max = 40.0;
  GreensGridSpec exact_grid = grid;
  exact_grid.frequency_stride = 1;
  GreensTableSettings opt;
  opt.use_disk_cache = false;
  const GreensTable strided(test::Mevergnies(), grid, {}, opt), exact(test::Mevergnies(), exact_grid, {}, opt);
  // 4-point Lagrange in f of the phase-removed A(r): error ~(0.08)^4/24 of the beat.
  constexpr double kFreqInterpTol = 1e-5;  // [-] relative to |G|
  double worst = 0.0;
  for (std::size_t k = 1; k < grid.num_freqs; k += 2)
    for (double r : {0.5, 3.3, 17.0, 39.9}) {
      const Complex a = strided(r, k), b = exact(r, k);
      worst = std::max(worst, std::abs(a - b) / std::abs(b));
    }
  INFO("worst frequency-interpolation error " << worst);
  CHECK(worst < kFreqInterpTol);
  // Integrated frequencies are identical.
  CHECK(strided(12.0, 100) == exact(12.0, 100));
}
