// GreensTable: interpolation accuracy against direct evaluation, determinism across
// thread counts, memory and disk caches (reuse, corrupt and mismatched files), range checks.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <tuple>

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

namespace {
// The Mevergnies soil with E times e and rho times p (nu and damping kept).
SoilParams Stiffer(double e, double p) {
  SoilParams s = test::Mevergnies();
  s.half_space.young_modulus *= e;
  s.half_space.density *= p;
  return s;
}
GreensGridSpec RemainderGrid() {
  GreensGridSpec g;
  g.df = 2.5;
  g.num_freqs = 41;  // 0 .. 100 Hz
  g.r_min = 0.5;
  g.r_max = 40.0;
  g.points_per_wavelength = 12.0;
  g.max_spacing = 1e9;
  g.frequency_stride = 1;
  g.part = GreensPart::kRemainder;
  g.reach_wavelengths = 3.0;
  g.r_extra = 20.0;
  return g;
}
}  // namespace

// The similarity itself, from the wavenumber integrals of the two soils (no table):
// G(r, omega) = mu0/(mu s) G0(r/s, omega), s = c_S/c_S0, for the full G and the remainder,
// with the frequency-dependent viscous damping of the Mevergnies soil.
TEST_CASE("Similar homogeneous soils: G scales with mu and c_S at the same frequency", "[soil][table][similarity]") {
  // Both sides are integrals to the quadrature's rel_tol 1e-6 of their own scale; the
  // remainder is compared against its row's largest value (it has zeros).
  constexpr double kIntegralTol = 1e-5;
  SoilParams hysteretic = test::Mevergnies();
  hysteretic.damping_model = "hysteretic";
  hysteretic.half_space.hysteretic_damping_ratio = 0.03;
  hysteretic.half_space.viscous_damping = 0.0;
  for (const auto& [damping, e, p] : {std::tuple{"viscous", 1.44, 1.0}, std::tuple{"viscous", 0.7, 1.1},
                                      std::tuple{"hysteretic", 1.44, 1.0}}) {
    const SoilParams s0 = std::string(damping) == "viscous" ? test::Mevergnies() : hysteretic;
    SoilParams s1 = s0;
    s1.half_space.young_modulus *= e;
    s1.half_space.density *= p;
    const GreensFunction g0(s0), g1(s1);
    const double mu_ratio = ShearModulus(s0.half_space) / ShearModulus(s1.half_space);
    const double s = std::sqrt(e / p);
    for (double f : {5.0, 40.0, 90.0}) {
      const double omega = 2.0 * std::numbers::pi * f;
      const std::vector<double> r{1.0, 3.7, 12.0, 35.0};
      std::vector<double> r0;
      for (double x : r) r0.push_back(x / s);
      for (GreensPart part : {GreensPart::kFull, GreensPart::kRemainder}) {
        std::vector<Complex> a(r.size()), b(r.size());
        g1.Evaluate(omega, r, a, part);
        g0.Evaluate(omega, r0, b, part);
        double scale = 0.0;
        for (const Complex& v : a) scale = std::max(scale, std::abs(v));
        for (std::size_t i = 0; i < r.size(); ++i) {
          const Complex expected = mu_ratio / s * b[i];
          INFO(damping << " e " << e << " p " << p << " f " << f << " r " << r[i] << " part " << static_cast<int>(part));
          CHECK(std::abs(a[i] - expected) <= kIntegralTol * (part == GreensPart::kFull ? std::abs(a[i]) : scale));
        }
      }
    }
  }
}

TEST_CASE("Similar soils' remainder tables: one reference, views as accurate as the soil's own", "[soil][table][similarity]") {
  // A view and the soil's own table are two cubic interpolations of the same G_h, each at
  // 12 points per Rayleigh wavelength of its soil, at different points. Against the
  // wavenumber integral, the view's largest error over the rows may exceed the own
  // table's by this factor (measured: about 1; the errors' size depends on where the
  // points fall) ...
  constexpr double kErrorRatio = 2.0;
  // ... and both stay below this fraction of the row's largest |G_h| (cubic interpolation
  // of G_h near r = r_min, where it varies fastest on the wavelength scale).
  constexpr double kTableTol = 5e-3;
  const SoilParams s0 = test::Mevergnies();
  auto cache = std::make_shared<GreensTableCache>();
  GreensSimilarity sim;
  sim.reference = s0;
  sim.use_disk_cache = false;
  cache->SetSimilarity(sim);
  GreensTableSettings with_view;
  with_view.use_disk_cache = false;
  with_view.memory = cache;
  GreensTableSettings own;
  own.use_disk_cache = false;
  for (const auto [e, p] : {std::pair{1.44, 1.0}, std::pair{0.6, 1.05}, std::pair{1.0, 1.0}}) {
    const SoilParams s1 = Stiffer(e, p);
    const GreensTable view(s1, RemainderGrid(), {}, with_view);
    const GreensTable direct(s1, RemainderGrid(), {}, own);
    const GreensFunction g(s1);
    REQUIRE(view.source() == GreensTableSource::kSimilarSoil);
    REQUIRE(direct.source() == GreensTableSource::kBuilt);
    CHECK(view.key() != direct.key());
    double err_view = 0.0, err_direct = 0.0;
    for (std::size_t k = 1; k < RemainderGrid().num_freqs; k += 3) {
      // The view reports the soil's own reach: a ground transfer sums the same sleepers.
      REQUIRE(view.r_max(k) == direct.r_max(k));
      std::vector<double> r;
      for (double x = 0.5; x <= direct.r_max(k); x += 0.37) r.push_back(x);
      std::vector<Complex> a(r.size()), b(r.size()), exact(r.size());
      view.Evaluate(k, r, a);
      direct.Evaluate(k, r, b);
      g.Evaluate(BinAngularFrequency(k, RemainderGrid().df), r, exact, GreensPart::kRemainder);
      double scale = 0.0;
      for (const Complex& v : exact) scale = std::max(scale, std::abs(v));
      for (std::size_t i = 0; i < r.size(); ++i) {
        err_view = std::max(err_view, std::abs(a[i] - exact[i]) / scale);
        err_direct = std::max(err_direct, std::abs(b[i] - exact[i]) / scale);
      }
      CHECK_THROWS_AS(view(view.r_max(k) * 1.01, k), ConfigError);
    }
    INFO("e " << e << " p " << p << " view " << err_view << " own " << err_direct);
    CHECK(err_view <= kErrorRatio * err_direct);
    CHECK(err_view <= kTableTol);
    CHECK(err_direct <= kTableTol);
  }
  CHECK(cache->size() == 0);  // views and the reference are not among the cached tables
}

TEST_CASE("Similar soils: only homogeneous soils with the same nu and damping, within the range", "[soil][table][similarity]") {
  auto cache = std::make_shared<GreensTableCache>();
  GreensSimilarity sim;
  sim.reference = test::Mevergnies();
  sim.use_disk_cache = false;
  cache->SetSimilarity(sim);
  GreensTableSettings opt;
  opt.use_disk_cache = false;
  opt.memory = cache;
  GreensGridSpec grid = RemainderGrid();
  grid.num_freqs = 5;
  auto source = [&](const SoilParams& s, const GreensGridSpec& g) { return GreensTable(s, g, {}, opt).source(); };
  CHECK(source(Stiffer(1.2, 1.0), grid) == GreensTableSource::kSimilarSoil);
  SoilParams nu = Stiffer(1.2, 1.0);
  nu.half_space.poisson_ratio = 0.31;
  CHECK(source(nu, grid) == GreensTableSource::kBuilt);
  SoilParams beta = Stiffer(1.2, 1.0);
  beta.half_space.viscous_damping *= 2.0;
  CHECK(source(beta, grid) == GreensTableSource::kBuilt);
  CHECK(source(Stiffer(5.0, 1.0), grid) == GreensTableSource::kBuilt);   // s = 2.24 > 2
  CHECK(source(Stiffer(0.2, 1.0), grid) == GreensTableSource::kBuilt);   // s = 0.45 < 0.5
  GreensGridSpec full = grid;
  full.part = GreensPart::kFull;
  full.reach_wavelengths = 0.0;
  CHECK(source(Stiffer(1.2, 1.0), full) == GreensTableSource::kBuilt);  // views serve remainders only
  // The similarity's own checks.
  GreensSimilarity layered = sim;
  layered.reference.layers.push_back(layered.reference.half_space);
  layered.reference.layers.back().thickness = 2.0;
  CHECK_THROWS_AS(cache->SetSimilarity(layered), ConfigError);
  GreensSimilarity bad_range = sim;
  bad_range.min_scale = 1.5;
  bad_range.max_scale = 1.2;
  CHECK_THROWS_AS(cache->SetSimilarity(bad_range), ConfigError);
  cache->SetSimilarity(std::nullopt);
  CHECK(source(Stiffer(1.2, 1.0), grid) == GreensTableSource::kBuilt);
}
