// The screening runs of an uncertainty study (optimisation/uncertainty_evaluation.hpp):
//  - the soil-scale shortcut against a direct screening of the scaled soil;
//  - the level factor: the profile's PSD times a², the response affine in a (and a = 1
//    the plain run, bit for bit);
//  - results independent of the number of workers, bit for bit, and one Screening per
//    distinct site;
//  - for 1 % spreads on E and a wheelset mass, the sample mean and variance of ln(PPV)
//    against the first-order estimate from central-difference elasticities.
// One Thalys bogie at 300 km/h on a coarse screening (40 Hz, 128 Hz sampling), 10 m.
#include <catch2/catch.hpp>

#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include "railvib/assessment/uncertainty_sampling.hpp"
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
  s.max_freq_hz = 40.0;
  s.sample_rate_hz = 128.0;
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

TEST_CASE("1 % spreads on E and the wheelset mass: mean and variance of ln(PPV) match the first-order estimate",
          "[optimisation][uncertainty]") {
  const auto site = railvib::io::LoadSite("mevergnies");
  const auto vehicle = OneBogie();
  namespace as = railvib::assessment;
  as::Distribution e_dist, m_dist;
  e_dist.kind = m_dist.kind = as::DistributionKind::kLognormal;
  e_dist.mean = site.soil.half_space.young_modulus;
  e_dist.sd = 0.01 * e_dist.mean;
  m_dist.mean = vehicle.bogie_types[0].wheelset_mass;
  m_dist.sd = 0.01 * m_dist.mean;
  constexpr std::size_t kN = 10;
  constexpr std::uint64_t kSeed = 5;  // the unevenness realisation, the same in every sample
  const as::UnitDesign design(as::SamplingMethod::kLatinHypercube, kN, 2, 77);
  std::vector<opt::UncertainSample> samples;
  std::vector<double> ln_e, ln_m;
  auto make = [&](double e, double m) {
    opt::UncertainSample s{site, vehicle, 1.0, kSeed};
    s.site.soil.half_space.young_modulus = e;
    s.vehicle.bogie_types[0].wheelset_mass = m;
    return s;
  };
  for (std::size_t i = 0; i < kN; ++i) {
    const double e = as::Quantile(e_dist, design.At(i, 0)), m = as::Quantile(m_dist, design.At(i, 1));
    ln_e.push_back(std::log(e));
    ln_m.push_back(std::log(m));
    samples.push_back(make(e, m));
  }
  // Central differences in ln p at the medians, step h.
  constexpr double kH = 0.01;
  const double e0 = as::Quantile(e_dist, 0.5), m0 = as::Quantile(m_dist, 0.5);
  samples.push_back(make(e0, m0));
  samples.push_back(make(e0 * std::exp(kH), m0));
  samples.push_back(make(e0 * std::exp(-kH), m0));
  samples.push_back(make(e0, m0 * std::exp(kH)));
  samples.push_back(make(e0, m0 * std::exp(-kH)));
  const auto r = Evaluate(samples, Setup(site));
  auto ln_ppv = [&](std::size_t i) { return std::log(r[i].indicators.ppv); };
  const double el_e = (ln_ppv(kN + 1) - ln_ppv(kN + 2)) / (2 * kH), el_m = (ln_ppv(kN + 3) - ln_ppv(kN + 4)) / (2 * kH);
  INFO("elasticities: E " << el_e << ", m_w " << el_m);
  REQUIRE(std::abs(el_e) > 0.05);  // both inputs matter
  REQUIRE(std::abs(el_m) > 0.005);
  // Sample moments of ln PPV and of the inputs.
  auto mean_of = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  auto cov = [&](const std::vector<double>& a, const std::vector<double>& b) {
    const double ma = mean_of(a), mb = mean_of(b);
    double s = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - ma) * (b[i] - mb);
    return s / static_cast<double>(a.size() - 1);
  };
  std::vector<double> y;
  for (std::size_t i = 0; i < kN; ++i) y.push_back(ln_ppv(i));
  const double mean_mc = mean_of(y), var_mc = cov(y, y);
  // First order with the population spreads (sigma of ln p from the lognormal's parameters).
  const double s2_e = std::log1p(0.01 * 0.01), s2_m = s2_e;
  const double var_fo = el_e * el_e * s2_e + el_m * el_m * s2_m;
  INFO("mean " << mean_mc << " vs " << ln_ppv(kN) << "; var " << var_mc << " vs " << var_fo);
  // Monte Carlo sampling errors of the mean and the variance (normal theory; a Latin
  // hypercube does no worse), 4 SE.
  CHECK(std::abs(mean_mc - ln_ppv(kN)) <= 4.0 * std::sqrt(var_fo / kN));
  CHECK(std::abs(var_mc - var_fo) <= 4.0 * var_fo * std::sqrt(2.0 / (kN - 1)));
  // The same first order with the samples' own input moments: the design's noise cancels
  // and what remains is the linearisation. PPV is a maximum over time, whose slope changes
  // where the maximum moves to another peak (sensitivity.hpp), so the central difference
  // at the medians is not the slope everywhere within +-2 sigma: allowed 3 % of the
  // variance and a tenth of the first-order sd in the mean (measured 2026-12-17: 0.95 %
  // and 0.06 sd).
  constexpr double kLinearisationVar = 0.03, kLinearisationMeanInSd = 0.1;
  const double mean_fo = ln_ppv(kN) + el_e * (mean_of(ln_e) - std::log(e0)) + el_m * (mean_of(ln_m) - std::log(m0));
  const double var_fo_s = el_e * el_e * cov(ln_e, ln_e) + el_m * el_m * cov(ln_m, ln_m) + 2 * el_e * el_m * cov(ln_e, ln_m);
  INFO("first order with the samples' input moments: mean " << mean_fo << ", var " << var_fo_s);
  CHECK(std::abs(mean_mc - mean_fo) <= kLinearisationMeanInSd * std::sqrt(var_fo_s));
  CHECK(var_mc == Approx(var_fo_s).epsilon(kLinearisationVar));
}
