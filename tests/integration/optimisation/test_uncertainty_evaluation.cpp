// The screening runs of an uncertainty study (optimisation/uncertainty_evaluation.hpp):
//  - the soil-scale shortcut against a direct screening of the scaled soil;
//  - the level factor: the profile's PSD times a², the response affine in a (and a = 1
//    the plain run, bit for bit);
//  - results independent of the number of workers, bit for bit, and one Screening per
//    distinct site;
//  - similar soils: one reference Green's table for every sample soil, against each
//    soil's own table, and bit for bit across worker counts;
//  - for 2 % spreads on four inputs that share a Screening, the sample mean and variance
//    of PPV against the first-order estimate from central-difference elasticities.
// One Thalys bogie at 300 km/h on a coarse screening (40 Hz, 128 Hz sampling), 10 m.
#include <catch2/catch.hpp>

#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include "railvib/assessment/uncertainty_sampling.hpp"
#include "railvib/assessment/uncertainty_statistics.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/optimisation/uncertainty_evaluation.hpp"
#include "railvib/unevenness/profile.hpp"

namespace opt = railvib::optimisation;
namespace scr = railvib::screening;
using railvib::Vec;

namespace {

railvib::vehicle::VehicleParams OneBogie() {
  return railvib::io::LoadVehicle(std::string(RAILVIB_TEST_DATA_DIR) + "/thalys_one_bogie.toml");
}

scr::ScreeningSettings Coarse() {
  scr::ScreeningSettings s;
  s.max_freq = 40.0;
  s.sample_rate = 128.0;
  return s;
}

opt::UncertaintyRunSetup Setup(const railvib::site::SiteParams& base) {
  opt::UncertaintyRunSetup s;
  s.settings = Coarse();
  s.speed = railvib::units::KmhToMps(300.0);
  s.distances = {10.0};
  s.reference_density = base.soil.half_space.density;
  s.num_workers = 2;
  return s;
}

// Every sample's first receiver record.
std::vector<scr::ReceiverResult> Evaluate(const std::vector<opt::UncertainSample>& samples,
                                          const opt::UncertaintyRunSetup& setup, opt::UncertaintyRunStats* stats = nullptr) {
  std::vector<scr::ReceiverResult> out(samples.size());
  std::vector<int> calls(samples.size(), 0);
  const auto st = opt::EvaluateSamples(samples, setup, [&](std::size_t i, const scr::ScreeningResult& r) {
    out[i] = r.receivers.front();
    ++calls[i];
  });
  for (int c : calls) CHECK(c == 1);
  if (stats) *stats = st;
  return out;
}

double MaxAbsDiff(const Vec& a, const Vec& b) {
  REQUIRE(a.size() == b.size());
  return (a - b).cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("Soil scale: E and rho times s give 1/s times the velocity of the unscaled soil", "[optimisation][uncertainty]") {
  const auto base = railvib::io::LoadSite("mevergnies");
  const auto vehicle = OneBogie();
  auto scaled = base;
  constexpr double kS = 1.3;
  scaled.soil.half_space.young_modulus *= kS;
  scaled.soil.half_space.density *= kS;
  // Direct: a Screening of the scaled soil.
  scr::Screening direct_screen(scaled, Coarse());
  scr::ScreeningCase c;
  c.speed = railvib::units::KmhToMps(300.0);
  c.distances = {10.0};
  c.seed = 4;
  const auto direct = direct_screen.Run(vehicle, c).receivers.front();
  // Shortcut: the base soil's screening, scaled.
  opt::UncertaintyRunStats stats;
  const auto via = Evaluate({{base, vehicle, 1.0, 4}, {scaled, vehicle, 1.0, 4}}, Setup(base), &stats);
  CHECK(stats.num_sites == 1);
  CHECK(stats.num_soil_scaled == 1);
  // The Green's tables of the two soils are computed numerically on their own grids: their
  // agreement is the tables' accuracy, not round-off: measured 9.0e-9 of the PPV
  // (2026-12-17), so 1e-7 leaves a margin of 11.
  constexpr double kGreensAccuracy = 1e-7;
  const double diff = MaxAbsDiff(direct.velocity, via[1].velocity) / direct.indicators.ppv;
  INFO("max |v_direct - v_scaled| / PPV = " << diff);
  CHECK(diff < kGreensAccuracy);
  CHECK(via[1].indicators.ppv == Approx(direct.indicators.ppv).epsilon(kGreensAccuracy));
  CHECK(via[1].indicators.kb_fmax == Approx(direct.indicators.kb_fmax).epsilon(kGreensAccuracy));
  // And 1/s of the unscaled soil's (the shortcut itself, round-off only).
  constexpr double kRoundOff = 1e-14;
  CHECK(MaxAbsDiff(via[1].velocity * kS, via[0].velocity) <= kRoundOff * via[0].indicators.ppv);
}

TEST_CASE("Similar soils: sample soils on the base soil's table match their own tables", "[optimisation][uncertainty]") {
  // The view and the soil's own remainder table are two interpolations of one G_h, as
  // accurate as each other (test_greens_table.cpp); through the ground transfer their
  // difference moves the records by about 1e-5 of the PPV (1.3e-5 measured in `assess`
  // on 8 samples; doubling the table's points per wavelength moves PPV by 2e-5).
  constexpr double kSimilarTol = 1e-4;
  const auto base = railvib::io::LoadSite("mevergnies");
  const auto vehicle = OneBogie();
  std::vector<opt::UncertainSample> samples;
  for (const auto [e, rho] : {std::pair{1.0, 1.0}, std::pair{1.3, 1.0}, std::pair{0.8, 1.05}}) {
    auto site = base;
    site.soil.half_space.young_modulus *= e;
    site.soil.half_space.density *= rho;
    samples.push_back({site, vehicle, 1.0, 5});
  }
  auto own = Setup(base);
  own.settings.use_disk_cache = false;
  auto similar = own;
  similar.similarity_reference = base.soil;
  opt::UncertaintyRunStats stats;
  const auto a = Evaluate(samples, own);
  const auto b = Evaluate(samples, similar, &stats);
  CHECK(stats.num_similar_soil == samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    INFO("sample " << i);
    CHECK(MaxAbsDiff(a[i].velocity, b[i].velocity) <= kSimilarTol * a[i].indicators.ppv);
    CHECK(std::abs(b[i].indicators.ppv / a[i].indicators.ppv - 1.0) <= kSimilarTol);
  }
  // Deterministic: one worker gives the same records bit for bit.
  auto one = similar;
  one.num_workers = 1;
  const auto c = Evaluate(samples, one);
  for (std::size_t i = 0; i < samples.size(); ++i) CHECK(MaxAbsDiff(b[i].velocity, c[i].velocity) == 0.0);
  // A layered reference is not similar to anything: every soil its own table.
  auto layered = similar;
  layered.similarity_reference = railvib::io::LoadSite("mevergnies_layered").soil;
  opt::UncertaintyRunStats none;
  Evaluate({samples[1]}, layered, &none);
  CHECK(none.num_similar_soil == 0);
}

TEST_CASE("Level factor: the PSD times a^2 and the response affine in a, and a = 1 is the plain run",
          "[optimisation][uncertainty]") {
  const auto site = railvib::io::LoadSite("mevergnies");
  const auto vehicle = OneBogie();
  const auto p1 = opt::ScaledProfile(site, 3, 1.0), p2 = opt::ScaledProfile(site, 3, 2.5);
  constexpr double kRoundOff = 1e-13;
  CHECK(p2.Variance() == Approx(2.5 * 2.5 * p1.Variance()).epsilon(kRoundOff));
  CHECK(p1.Variance() == Approx(railvib::unevenness::RandomProfile(site.unevenness, 3).Variance()).epsilon(kRoundOff));
  const auto r = Evaluate({{site, vehicle, 0.0, 3}, {site, vehicle, 1.0, 3}, {site, vehicle, 2.5, 3}}, Setup(site));
  // v(a) = v(0) + a (v(1) - v(0)): the contact forces are linear in h (linearised Hertz);
  // the axle loads and the sleeper-passage lines do not depend on a.
  const Vec dyn = r[1].velocity - r[0].velocity;
  REQUIRE(dyn.cwiseAbs().maxCoeff() > 1e-3 * r[1].indicators.ppv);  // the unevenness does act
  constexpr double kLinear = 1e-10;  // round-off of the line sums and the inverse FFT
  CHECK(MaxAbsDiff(r[2].velocity - r[0].velocity, 2.5 * dyn) <= kLinear * dyn.cwiseAbs().maxCoeff());
  // a = 1 is the site's own realisation of the seed: the plain screening, bit for bit.
  scr::ScreeningSettings st = Coarse();
  st.num_threads = 1;
  scr::Screening screen(site, st);
  scr::ScreeningCase c;
  c.speed = railvib::units::KmhToMps(300.0);
  c.distances = {10.0};
  c.seed = 3;
  c.track_spectra = false;
  CHECK(MaxAbsDiff(screen.Run(vehicle, c).receivers.front().velocity, r[1].velocity) == 0.0);
}

TEST_CASE("Results do not depend on the number of workers, and vehicle-only samples share one Screening",
          "[optimisation][uncertainty]") {
  const auto site = railvib::io::LoadSite("mevergnies");
  std::vector<opt::UncertainSample> samples;
  for (int i = 0; i < 5; ++i) {
    auto v = OneBogie();
    v.bogie_types[0].wheelset_mass *= 1.0 + 0.02 * i;
    samples.push_back({site, v, 0.8 + 0.1 * i, static_cast<std::uint64_t>(10 + i)});
  }
  auto setup = Setup(site);
  opt::UncertaintyRunStats two, one;
  const auto a = Evaluate(samples, setup, &two);
  setup.num_workers = 1;
  const auto b = Evaluate(samples, setup, &one);
  for (std::size_t i = 0; i < samples.size(); ++i) CHECK(MaxAbsDiff(a[i].velocity, b[i].velocity) == 0.0);
  CHECK(two.num_sites == 1);
  CHECK(one.num_screenings == 1);
  CHECK(two.num_screenings == 2);  // one per worker
  CHECK(a[0].indicators.ppv != a[4].indicators.ppv);
}

// The issue's check: "for small input spreads, the Monte Carlo mean and variance agree
// with the first-order estimate from the elasticities".
//
// What the earlier version of this test did, and why it was 34 % off: it varied the soil's
// E (1 % CoV) and the wheelset mass with N = 10 Latin-hypercube samples, because a sample
// with its own E needs its own Screening (seconds). Its sampled Var(ln PPV) was 1.685e-4
// against the first order's 2.562e-4 from the population spreads (ratio 0.66), but
// 1.669e-4 (0.95 % off) from the same first order with the ten samples' own input
// variances and covariance (measured 2026-12-17, elasticities -1.49 for E and 0.58 for
// m_w). So the 34 % was the design's sampling error at N = 10 (about sqrt(2/(N - 1)) =
// 47 % for a variance), not the first order's, and a tolerance wide enough for it (4 SE =
// 190 %) could not catch a wrong elasticity.
//
// Here the inputs are ones that share the site's Screening (the bogie's masses and the
// unevenness level factor: milliseconds a sample), so N can be large enough for the
// sampling error to be small; the unevenness seed is fixed (it would add variance that no
// elasticity describes); the spreads are 2 % CoV (normal); the elasticities are central
// differences at the inputs' means (the same kernel and step as `railvib assess`). The
// comparisons:
//  1. population: the sample mean of PPV against PPV(mean), and the sample variance of
//     PPV against PPV(mean)² Σ (e_j c_j)² (FirstOrderShares), within the sampling error;
//  2. per sample, with the samples' own inputs (the sampling noise cancels):
//     ln PPV_i - [ln PPV(mean) + Σ_j e_j δ_ij], δ_ij = x_ij/μ_j - 1, must be small
//     against the spread of ln PPV: what is left is second order in δ (~ c²) and the
//     finite-difference error, so a wrong elasticity shows at once.
TEST_CASE("2 % spreads on four vehicle and unevenness inputs: the sampled mean and variance of PPV match the first-order "
          "estimate from the elasticities at the mean",
          "[optimisation][uncertainty]") {
  namespace as = railvib::assessment;
  const auto site = railvib::io::LoadSite("mevergnies");
  const auto vehicle = OneBogie();
  constexpr double kCov = 0.02;                // sd / mean of every input [-]
  constexpr std::size_t kN = 1000;             // Monte Carlo samples
  constexpr std::uint64_t kSampleSeed = 77;    // the design
  constexpr std::uint64_t kUnevennessSeed = 5; // the same realisation in every sample
  constexpr double kStep = 0.01;               // central-difference step in ln x (as assess)
  using Setter = void (*)(opt::UncertainSample&, double);
  struct Input {
    const char* name;
    double mean;
    Setter set;
  };
  const auto& bt = vehicle.bogie_types[0];
  const std::vector<Input> inputs{
      {"wheelset mass", bt.wheelset_mass, [](opt::UncertainSample& s, double v) { s.vehicle.bogie_types[0].wheelset_mass = v; }},
      {"bogie mass", bt.bogie_mass, [](opt::UncertainSample& s, double v) { s.vehicle.bogie_types[0].bogie_mass = v; }},
      {"car body mass", bt.car_body_mass, [](opt::UncertainSample& s, double v) { s.vehicle.bogie_types[0].car_body_mass = v; }},
      {"level factor", 1.0, [](opt::UncertainSample& s, double v) { s.level_factor = v; }},
  };
  const std::size_t k = inputs.size();
  std::vector<as::Distribution> dist(k);
  std::vector<double> cov(k);
  for (std::size_t j = 0; j < k; ++j) {
    dist[j].kind = as::DistributionKind::kNormal;
    dist[j].mean = inputs[j].mean;
    dist[j].sd = kCov * inputs[j].mean;
    const auto m = as::Moments(dist[j]);
    REQUIRE(m.mean == inputs[j].mean);
    cov[j] = m.std_dev / m.mean;
  }
  auto make = [&](const std::vector<double>& x) {
    opt::UncertainSample s{site, vehicle, 1.0, kUnevennessSeed};
    for (std::size_t j = 0; j < k; ++j) inputs[j].set(s, x[j]);
    return s;
  };
  const as::UnitDesign design(as::SamplingMethod::kMonteCarlo, kN, k, kSampleSeed);
  std::vector<std::vector<double>> x(kN, std::vector<double>(k));
  std::vector<opt::UncertainSample> samples;
  for (std::size_t i = 0; i < kN; ++i) {
    for (std::size_t j = 0; j < k; ++j) x[i][j] = as::Quantile(dist[j], design.At(i, j));
    samples.push_back(make(x[i]));
  }
  // The probes: the means, then each input at mean e^{+h} and mean e^{-h}.
  std::vector<double> mu(k);
  for (std::size_t j = 0; j < k; ++j) mu[j] = inputs[j].mean;
  samples.push_back(make(mu));
  for (std::size_t j = 0; j < k; ++j)
    for (double sign : {1.0, -1.0}) {
      auto p = mu;
      p[j] *= std::exp(sign * kStep);
      samples.push_back(make(p));
    }
  opt::UncertaintyRunStats stats;
  const auto r = Evaluate(samples, Setup(site), &stats);
  REQUIRE(stats.num_sites == 1);  // every sample on the site's one Screening
  auto ppv = [&](std::size_t i) { return r[i].indicators.ppv; };
  const double y0 = ppv(kN);
  // Every input matters, so the checks below see each one's elasticity (measured
  // 2026-12-17: wheelset mass 0.583, level factor 0.489, car body mass 0.363, bogie mass
  // 0.056): each must exceed a bound far above the differences' round-off (~1e-11).
  constexpr double kInputMatters = 0.02;  // |e| [-]
  std::vector<double> e(k);
  for (std::size_t j = 0; j < k; ++j) {
    e[j] = as::CentralElasticity(ppv(kN + 1 + 2 * j), ppv(kN + 2 + 2 * j), kStep);
    INFO(inputs[j].name << ": elasticity " << e[j]);
    CHECK(std::abs(e[j]) > kInputMatters);
  }
  const auto fo = as::FirstOrderShares(e, cov);
  REQUIRE(fo.valid);

  std::vector<double> y(kN), ln_y(kN), resid(kN);
  for (std::size_t i = 0; i < kN; ++i) {
    y[i] = ppv(i);
    ln_y[i] = std::log(y[i]);
    double lin = std::log(y0);
    for (std::size_t j = 0; j < k; ++j) lin += e[j] * (x[i][j] / mu[j] - 1.0);
    resid[i] = ln_y[i] - lin;
  }
  const auto sy = as::Summarise(y), sl = as::Summarise(ln_y), sr = as::Summarise(resid);
  const double n = static_cast<double>(kN);
  const double sd_fo = y0 * fo.relative_std;  // first-order sd of PPV [m/s]
  INFO("PPV(mean) " << y0 << " m/s, sampled mean " << sy.mean << "; first-order sd " << sd_fo << ", sampled sd "
                    << sy.std_dev << " (ratio of variances " << sy.std_dev * sy.std_dev / (sd_fo * sd_fo)
                    << "); residual of the linearisation: mean " << sr.mean << ", sd " << sr.std_dev
                    << " against sd(ln PPV) " << sl.std_dev);
  // 1. Population. Four standard errors of the Monte Carlo estimates (normal theory: the
  // mean's SE is sd/sqrt(N), a variance's relative SE sqrt(2/(N - 1)) = 4.5 % at N = 1000),
  // plus the second-order terms the first order leaves out: the mean moves by
  // ½ Σ ∂²y/∂δ_j² c_j², of relative size ~ Σ c_j² (each ∂² ln y/∂δ² and e(e - 1) below 1 in
  // size here), and the variance by a relative ~ Σ c_j² as well.
  constexpr double kStandardErrors = 4.0;
  const double second_order = static_cast<double>(k) * kCov * kCov;  // Σ c_j² [-]
  CHECK(std::abs(sy.mean - y0) <= kStandardErrors * sd_fo / std::sqrt(n) + second_order * y0);
  const double var_ratio = sy.std_dev * sy.std_dev / (sd_fo * sd_fo);
  CHECK(std::abs(var_ratio - 1.0) <= kStandardErrors * std::sqrt(2.0 / (n - 1.0)) + second_order);
  // 2. Per sample. The residual is second order in δ (~ c² = 4e-4 a sample against
  // sd(ln PPV) ~ 2e-2) plus the central difference's O(h²) error: its sd must stay below
  // 5 % of sd(ln PPV), i.e. the first order explains over 99.7 % of the sampled variance
  // (measured 2026-12-17: 1.06 %, residual sd 1.79e-4 against 1.70e-2; sampled variance
  // of PPV / first order 1.0074; mean off by 3.3e-7 m/s of 5.61e-4). The dominant input
  // has a share s >= 1/4 of the first-order variance, so its elasticity 20 % off leaves a
  // residual sd of at least 0.2 sqrt(s) sd(ln PPV) >= 0.1 sd(ln PPV): it fails (below).
  constexpr double kLinearisationResidual = 0.05;  // sd(residual) / sd(ln PPV) [-]
  CHECK(sr.std_dev <= kLinearisationResidual * sl.std_dev);
  CHECK(std::abs(sr.mean) <= second_order);
  // The check has power: the same residual with the dominant elasticity 20 % off fails it.
  std::size_t dom = 0;
  for (std::size_t j = 1; j < k; ++j)
    if (fo.terms[j] > fo.terms[dom]) dom = j;
  std::vector<double> wrong(kN);
  constexpr double kWrongBy = 0.2;  // the relative error put into the dominant elasticity [-]
  for (std::size_t i = 0; i < kN; ++i) wrong[i] = resid[i] - kWrongBy * e[dom] * (x[i][dom] / mu[dom] - 1.0);
  CHECK(as::Summarise(wrong).std_dev > kLinearisationResidual * sl.std_dev);
}
