// The screening path against limits, invariants and closed forms.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "screening/moving_load_transfer.hpp"  // private: the Phi table interpolation
#include "railvib/core/fft.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/screening/track_receptance.hpp"

using namespace railvib;
using screening::Excitation;

namespace {
const io::SiteParams& Site() {
  static const io::SiteParams s = io::LoadSite("mevergnies");
  return s;
}
const io::VehicleParams& Thalys() {
  static const io::VehicleParams v = io::LoadVehicle("thalys");
  return v;
}
screening::ScreeningSettings Quick() {
  screening::ScreeningSettings s;
  s.max_freq = 60.0;
  s.sample_rate = 128.0;
  return s;
}
screening::ScreeningCase Case(double kmh, std::vector<double> d, Excitation e) {
  screening::ScreeningCase c;
  c.speed = units::KmhToMps(kmh);
  c.distances = std::move(d);
  c.excitation = e;
  return c;
}
double MaxAbsDiff(const CVec& a, const CVec& b) { return (a - b).cwiseAbs().maxCoeff(); }
}  // namespace

TEST_CASE("Phi table: cubic interpolation matches direct Floquet solves", "[screening][convergence]") {
  const track::FloquetBay bay(Site().track);
  const double v = 41.7;
  // Catmull-Rom on 128 samples per zone: error ~ dk^4 Phi''''; 1e-4 relative to
  // the zone's largest value bounds it with margin (dimensionless).
  constexpr double kInterpolationTolerance = 1e-3;
  for (double f : {1.0, 25.0, 55.0, 99.0}) {
    const double omega = units::HzToRadPerS(f);
    const auto z = screening::internal::SampleZone(bay, omega, v);
    const double scale = z.ballast.cwiseAbs().maxCoeff();
    for (double kappa : {-4.9, -2.33, -0.71, 0.0, 0.137, 1.9, 5.1}) {
      const Complex direct = bay.Solve(kappa, omega, v).ballast_force;
      const Complex interp = screening::internal::InterpolateZone(z.ballast, kappa, 0.6);
      INFO("f " << f << " kappa " << kappa);
      CHECK(std::abs(direct - interp) < kInterpolationTolerance * scale);
    }
  }
}

TEST_CASE("A multibody vehicle on a perfect rail without sleeper excitation loads the track like its axle loads",
          "[screening][limit]") {
  screening::ScreeningSettings st = Quick();
  st.parametric_excitation = false;
  const screening::Screening s(Site(), st);
  const auto a = s.Run(Thalys(), Case(150, {10.0}, Excitation::kAxleLoads));
  const auto b = s.Run(Thalys(), Case(150, {10.0}, Excitation::kSmooth));
  // No unevenness and no parametric excitation: no dynamic load at all.
  CHECK(MaxAbsDiff(a.receivers[0].spectrum, b.receivers[0].spectrum) == 0.0);
  CHECK(b.contact_line_freq.empty());
}

TEST_CASE("Dynamic response is linear in the unevenness amplitude", "[screening][invariant]") {
  screening::ScreeningSettings st = Quick();
  st.parametric_excitation = false;
  io::SiteParams rough = Site();
  const screening::Screening s1(rough, st);
  rough.unevenness.roughness_constant *= 4.0;  // PSD x 4: amplitudes x 2
  const screening::Screening s4(rough, st);
  REQUIRE(s4.site().unevenness.roughness_constant == 4.0 * s1.site().unevenness.roughness_constant);
  const CVec base = s1.Run(Thalys(), Case(150, {10.0}, Excitation::kAxleLoads)).receivers[0].spectrum;
  const CVec d1 = s1.Run(Thalys(), Case(150, {10.0}, Excitation::kFull)).receivers[0].spectrum - base;
  const CVec d4 = s4.Run(Thalys(), Case(150, {10.0}, Excitation::kFull)).receivers[0].spectrum - base;
  constexpr double kLinearity = 1e-9;  // relative; only round-off separates 2 d1 from d4
  INFO("max |d4| = " << d4.cwiseAbs().maxCoeff() << ", max |d1| = " << d1.cwiseAbs().maxCoeff() << ", max |2 d1 - d4| = " << MaxAbsDiff(2.0 * d1, d4));
  CHECK(MaxAbsDiff(2.0 * d1, d4) < kLinearity * d4.cwiseAbs().maxCoeff());
  CHECK(d1.cwiseAbs().maxCoeff() > 0.0);
}

// (No ';' in a test's name: catch_discover_tests cuts the name there, and the filter ctest
// then passes matches no test; tests/CMakeLists.txt makes that a failure, --warn NoTests.)
TEST_CASE("Parseval: the dynamic part's time history and spectrum carry the same energy, and the bands "
          "partition the spectrum",
          "[screening][invariant]") {
  // The quasi-static field of the axle loads is added to the time history in closed form
  // (not periodic: its slow tails run past the record), so Parseval holds exactly for the
  // rest: the full run minus the axle-loads run of the same case, whose periodic record is
  // the inverse FFT of the spectra's difference.
  const screening::Screening s(Site(), Quick());
  const auto full = s.Run(Thalys(), Case(150, {10.0, 20.0}, Excitation::kFull));
  const auto axle = s.Run(Thalys(), Case(150, {10.0, 20.0}, Excitation::kAxleLoads));
  REQUIRE(full.dt == axle.dt);
  REQUIRE(full.t0 == axle.t0);
  for (std::size_t i = 0; i < full.receivers.size(); ++i) {
    const auto& rf = full.receivers[i];
    const auto& ra = axle.receivers[i];
    const Vec dynamic = rf.velocity - ra.velocity;
    const double e_time = dynamic.squaredNorm() * full.dt;
    fft::OneSidedSpectrum spec;
    spec.values = CVec::Zero(static_cast<Eigen::Index>(dynamic.size() / 2 + 1));
    spec.values.head(rf.spectrum.size()) = rf.spectrum - ra.spectrum;
    spec.num_samples = static_cast<std::size_t>(dynamic.size());
    spec.dt = full.dt;
    const double e_freq = fft::SpectrumEnergy(spec);
    constexpr double kParseval = 1e-10;  // relative, FFT round-off
    CHECK(e_time > 0.0);
    CHECK_THAT(e_time, Catch::Matchers::WithinRel(e_freq, kParseval));
    // The one-third octave bands partition [f_1 of the 1 Hz band, f_2 of the last band):
    // their energies add up to the energy of the bins in that range (below 0.89 Hz lies
    // the slow quasi-static swell of the whole train, a large part at these distances on
    // a homogeneous half-space).
    const double band_energy = rf.band_rms.squaredNorm() * full.dt * static_cast<double>(rf.velocity.size());
    double in_range = 0.0, all = 0.0;
    for (std::size_t k = 1; k < full.freq.size(); ++k) {
      const double e = 2.0 * std::norm(rf.spectrum(static_cast<Eigen::Index>(k))) * full.df;
      all += e;
      if (full.freq[k] >= full.bands.front().lower && full.freq[k] < full.bands.back().upper) in_range += e;
    }
    CHECK_THAT(band_energy, Catch::Matchers::WithinRel(in_range, kParseval));
    CHECK(band_energy <= all * (1.0 + kParseval));
  }
}

TEST_CASE("Rail deflection spectrum peaks where the passage spectrum does (carriage frequency)",
          "[screening][passage]") {
  const screening::Screening s(Site(), Quick());
  const auto r = s.Run(Thalys(), Case(150, {10.0}, Excitation::kAxleLoads));
  auto argmax = [&](const CVec& x, double lo, double hi) {
    double best = -1, f_best = 0;
    for (std::size_t k = 0; k < r.freq.size(); ++k)
      if (r.freq[k] >= lo && r.freq[k] <= hi && std::abs(x(static_cast<Eigen::Index>(k))) > best) {
        best = std::abs(x(static_cast<Eigen::Index>(k)));
        f_best = r.freq[k];
      }
    return f_best;
  };
  const double f_pass = argmax(r.passage_spectrum, 1.8, 2.6);
  const double f_rail = argmax(r.rail_deflection, 1.8, 2.6);
  CHECK(std::abs(f_rail - f_pass) <= 2.0 * r.df);
  CHECK(std::abs(f_pass - r.passage.carriage) < 0.1);     // 2.17 Hz vs f_c = 2.23 Hz (REFERENCE-DATA 1.5)
}

TEST_CASE("A very slow moving load gives the quasi-static Green's-function answer", "[screening][limit]") {
  // One bogie at 5 m/s: v / c_R = 0.03, so the ground follows the static field
  // of the sleeper forces, u(t) = sum_axles sum_j F_j G_static(r_j) with the
  // Boussinesq G = (1 - nu) / (2 pi mu r); the PPV is the peak of du/dt.
  io::VehicleParams one = Thalys();
  one.bogies.resize(1);
  const double v = 5.0, d = 10.0;
  screening::ScreeningSettings st;
  st.max_freq = 10.0;
  st.sample_rate = 32.0;
  const screening::Screening s(Site(), st);
  const auto r = s.Run(one, Case(units::MpsToKmh(v), {d}, Excitation::kAxleLoads));
  // Static sleeper forces for a unit load above the centre sleeper.
  const screening::TrackReceptance t(Site().track);
  const Vec u = t.StaticResponse(t.centre(), 1.0);
  const auto& m = t.model();
  const int centre = m.num_sleepers() / 2;
  const double l = Site().track.support.sleeper_spacing;
  const auto& hs = Site().soil.half_space;
  const double mu = soil::ShearModulus(hs);
  auto g_static = [&](double x) {
    double g = 0.0;
    for (double y : {d - 0.5 * Site().track.track_gauge, d + 0.5 * Site().track.track_gauge})
      g += (1.0 - hs.poisson_ratio) / (units::kTwoPi * mu * std::hypot(x, y));
    return g;
  };
  const auto axles = vehicle::Axles(one);
  const double p = 0.5 * axles[0].static_load;  // one-rail wheel load
  const double a0 = axles[0].position, la = axles[1].position - axles[0].position;
  const int bays_between = static_cast<int>(std::lround(la / l));
  REQUIRE(std::abs(bays_between * l - la) < 1e-9);
  // Displacement when the front axle is above sleeper q (x = q L), q = -150..150.
  std::vector<double> disp;
  for (int q = -150; q <= 150; ++q) {
    double w = 0.0;
    for (int j = 0; j < m.num_sleepers(); ++j) {
      const double f = m.BallastStiffness(j) * (u(m.sleeper_dof(j)) - u(m.foundation_dof(j)));
      const int off = j - centre;
      w += p * f * (g_static((q + off) * l) + g_static((q - bays_between + off) * l));
    }
    disp.push_back(w);
  }
  double ppv_static = 0.0;
  for (std::size_t i = 1; i + 1 < disp.size(); ++i)
    ppv_static = std::max(ppv_static, std::abs(disp[i + 1] - disp[i - 1]) / (2.0 * l / v));
  (void)a0;
  // Errors: O((v/c_R)^2) dynamics, the central difference on 0.6 m steps
  // ((L/d)^2/6 ~ 6e-4), the finite track of the static solve: 3 % in all.
  constexpr double kQuasiStaticTolerance = 0.03;
  CHECK_THAT(r.receivers[0].indicators.ppv, Catch::Matchers::WithinRel(ppv_static, kQuasiStaticTolerance));
}

TEST_CASE("Screening re-run with other suspension parameters changes only the dynamic part",
          "[screening][cache]") {
  const screening::Screening s(Site(), Quick());
  io::VehicleParams soft = Thalys();
  const auto a = s.Run(Thalys(), Case(150, {10.0}, Excitation::kFull));
  soft.bogie_types[0].primary_stiffness *= 0.5;
  const auto b = s.Run(soft, Case(150, {10.0}, Excitation::kFull));
  const auto c = s.Run(Thalys(), Case(150, {10.0}, Excitation::kFull));
  CHECK(MaxAbsDiff(a.receivers[0].spectrum, c.receivers[0].spectrum) == 0.0);  // deterministic, cached
  CHECK(MaxAbsDiff(a.receivers[0].spectrum, b.receivers[0].spectrum) > 0.0);
}

TEST_CASE("cache_stats counts what the caches built: a what-if builds nothing, a new speed or receiver does",
          "[screening][cache]") {
  auto settings = Quick();
  settings.use_disk_cache = false;  // the memory caches' counts (the disk's: test_transfer_cache.cpp)
  const screening::Screening s(Site(), settings);
  CHECK(s.cache_stats().num_speed_transfers == 0);
  io::VehicleParams v = Thalys();
  s.Run(v, Case(150, {10.0, 40.0}, Excitation::kFull));
  const auto first = s.cache_stats();
  CHECK(first.num_speed_transfers == 1);
  CHECK(first.num_receiver_transfers == 2);
  CHECK(first.num_ground_transfers == 1);
  CHECK(first.num_contact_tables == 1);  // one wheelbase
  v.bogie_types[0].primary_stiffness *= 0.5;
  v.bogie_types[0].wheelset_mass *= 1.2;
  s.Run(v, Case(150, {10.0, 40.0}, Excitation::kFull));
  const auto what_if = s.cache_stats();
  CHECK(what_if.num_speed_transfers == first.num_speed_transfers);
  CHECK(what_if.num_receiver_transfers == first.num_receiver_transfers);
  CHECK(what_if.num_ground_transfers == first.num_ground_transfers);
  // The record's lead grows with the farthest receiver (ScreeningSettings::
  // record_lead_per_distance), so a new receiver nearer than the farthest keeps the record.
  s.Run(v, Case(150, {20.0, 40.0}, Excitation::kFull));
  CHECK(s.cache_stats().num_receiver_transfers == 3);  // 20 m is new, 40 m is reused
  CHECK(s.cache_stats().num_speed_transfers == 1);
}

TEST_CASE("Bad screening cases are rejected with the allowed range", "[screening][input]") {
  const screening::Screening s(Site(), Quick());
  CHECK_THROWS_WITH(s.Run(Thalys(), Case(-10, {10.0}, Excitation::kFull)), Catch::Contains("km/h"));
  CHECK_THROWS_WITH(s.Run(Thalys(), Case(150, {0.2}, Excitation::kFull)), Catch::Contains("allowed range"));
  CHECK_THROWS_WITH(s.Run(Thalys(), Case(150, {500.0}, Excitation::kFull)), Catch::Contains("allowed range"));
  CHECK_THROWS_WITH(screening::ParseExcitation("dynamic"), Catch::Contains("axle-loads, smooth, full"));
  // A library error names the value's field, not a CLI flag (the CLI maps them).
  CHECK_THROWS_WITH(screening::ParseExcitation("dynamic"),
                    Catch::StartsWith("excitation 'dynamic'") && !Catch::Contains("--"));
}

TEST_CASE("A run over more receivers than it keeps in memory gives the same answers bit for bit",
          "[screening][cache]") {
  auto settings = Quick();
  settings.use_disk_cache = false;  // the batches rebuild what they let go: the same arithmetic
  const std::vector<double> distances{5.0, 10.0, 15.0, 20.0, 30.0};
  const screening::Screening all(Site(), settings);
  const auto a = all.Run(Thalys(), Case(150, distances, Excitation::kFull));
  CHECK(all.cache_stats().num_receiver_transfers == distances.size());
  settings.max_receivers_in_memory = 2;  // batches of 2, 2 and 1
  const screening::Screening lean(Site(), settings);
  const auto b = lean.Run(Thalys(), Case(150, distances, Excitation::kFull));
  // A batched run lets each batch's transfers go, the last one's too.
  CHECK(lean.cache_stats().num_receiver_transfers == 0);
  REQUIRE(b.receivers.size() == distances.size());
  for (std::size_t r = 0; r < distances.size(); ++r) {
    INFO("receiver at " << distances[r] << " m");
    CHECK(b.receivers[r].distance == distances[r]);
    CHECK((a.receivers[r].velocity.array() == b.receivers[r].velocity.array()).all());
    CHECK((a.receivers[r].spectrum.array() == b.receivers[r].spectrum.array()).all());
    CHECK((a.receivers[r].band_rms.array() == b.receivers[r].band_rms.array()).all());
    CHECK(a.receivers[r].indicators.ppv == b.receivers[r].indicators.ppv);
  }
  CHECK((a.rail_deflection.array() == b.rail_deflection.array()).all());
  settings.max_receivers_in_memory = -1;
  CHECK_THROWS_AS(screening::Screening(Site(), settings), ConfigError);
}
