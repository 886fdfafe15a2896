// The ground transfer on layered soils (issue 12): the trapped-pole search of the split
// (layered_poles.hpp), and the transfer against exact identities and limits written
// separately: layers equal to the half-space, a thin soft top layer at low frequency, the
// mixed-domain transfer inverted over k_x against the point-load G(r), and convergence of
// the remainder's real-space sum in its reach.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "oracles/adaptive_quadrature.hpp"
#include "railvib/soil/greens_function.hpp"
#include "railvib/soil/greens_table.hpp"
#include "railvib/soil/ground_transfer.hpp"
#include "soil_test_util.hpp"

using namespace railvib;
using namespace railvib::soil;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * kPi;

/// The Mevergnies soil cut into three layers of its own material.
SoilParams EqualLayers() {
  SoilParams s = test::Mevergnies();
  for (double h : {0.7, 2.0, 5.0}) {
    SoilLayerParams l = s.half_space;
    l.thickness = h;
    s.layers.push_back(l);
  }
  return s;
}

/// A hysteretic two-layer soil with a strong contrast (c_S 97 over 217 m/s, xi = 3 %).
SoilParams Contrast() {
  SoilParams s;
  s.damping_model = "hysteretic";
  s.half_space = test::Hysteretic(200e6, 0.03);
  s.layers.push_back(test::Hysteretic(40e6, 0.03, 3.0));
  return s;
}

double MaxAbs(const std::vector<Complex>& v) {
  double m = 0.0;
  for (const Complex& x : v) m = std::max(m, std::abs(x));
  return m;
}
double MaxAbsDiff(const std::vector<Complex>& a, const std::vector<Complex>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}
}  // namespace

TEST_CASE("Layered poles: layers of the half-space's own material give its Rayleigh pole and residue",
          "[soil][layered][poles]") {
  // The homogeneous split has k_R and rho_R in closed form (Rayleigh's equation); the
  // layered search finds them from the stiffness-matrix kernel alone.
  constexpr double kTol = 1e-8;  // [-] Newton to 1e-10 (the pole within ~1e-12), the residue's circle rule ~1e-10
  const GreensFunction hom(test::Mevergnies()), lay(EqualLayers());
  for (double f : {1.0, 5.0, 20.0, 80.0}) {
    const GreensSplit a = hom.Split(kTwoPi * f), b = lay.Split(kTwoPi * f);
    INFO("f = " << f << " Hz");
    REQUIRE(a.poles.size() == 1);
    REQUIRE(b.poles.size() == 1);
    CHECK(std::abs(b.poles[0].wavenumber - a.poles[0].wavenumber) < kTol * std::abs(a.poles[0].wavenumber));
    CHECK(std::abs(b.poles[0].residue - a.poles[0].residue) < kTol * std::abs(a.poles[0].residue));
  }
}

TEST_CASE("Layered poles: a frequency one ulp away finds the same poles", "[soil][layered][poles]") {
  // The split is exact for any pole set, but the Green's table's remainder and the ground
  // transfer's closed form are consistent only for the same one. With Newton's test at the
  // kernel's round-off (1e-13 |k|), the test site at 21.214 Hz (bin 297 of the 1/14 Hz grid
  // of a 10 m screening) kept its fundamental mode at one omega and lost it one ulp away:
  // that bin's transfer was 20 % off. Two GreensFunctions (no shared pole memo), every
  // bin of that grid from 0.5 to 100 Hz.
  constexpr double kDf = 1.0 / 14.0;           // [Hz] the screening's grid at 150 km/h, 10 m
  constexpr double kPoleTol = 1e-9;            // [-] |dk_p| / |k_p|: both Newton runs to 1e-10
  const GreensFunction a(test::SoftOverStiff()), b(test::SoftOverStiff());
  std::size_t total = 0, differ = 0;
  for (int k = 7; k <= 1400; ++k) {
    const double w = BinAngularFrequency(static_cast<std::size_t>(k), kDf);
    const GreensSplit sa = a.Split(w), sb = b.Split(std::nextafter(w, 2.0 * w));
    total += sa.poles.size();
    bool same = sa.poles.size() == sb.poles.size();
    for (std::size_t i = 0; same && i < sa.poles.size(); ++i)
      same = std::abs(sa.poles[i].wavenumber - sb.poles[i].wavenumber) <= kPoleTol * std::abs(sa.poles[i].wavenumber);
    if (!same) {
      ++differ;
      UNSCOPED_INFO("f = " << k * kDf << " Hz: " << sa.poles.size() << " poles, one ulp up " << sb.poles.size());
    }
  }
  CHECK(differ == 0);
  CHECK(total >= 1394);  // the fundamental mode at least at every bin
}

TEST_CASE("Layered ground transfer: its splits are those of the Green's table's rows", "[soil][layered][transfer]") {
  // Both take bin k's omega from BinAngularFrequency: the table (GreensGridSpec::omega) and
  // the transfer's closed form (GroundTransfer::split) then search the same frequency.
  constexpr double kDf = 1.0 / 14.0;  // [Hz]
  constexpr std::size_t kBins = 400;  // to 28.5 Hz, past the 21.214 Hz bin of the test above
  GroundTransferSettings settings;
  settings.max_receiver_distance = 20.0;
  const GroundTransfer transfer(test::SoftOverStiff(), TrackFootprint{0.6, 1.435}, kDf, kBins, settings);
  const GreensFunction table_side(test::SoftOverStiff());
  GreensGridSpec grid;
  grid.df = kDf;
  std::size_t mismatches = 0;
  for (std::size_t k = 1; k < kBins; ++k) {
    const GreensSplit a = transfer.split(k), b = table_side.Split(grid.omega(k));
    bool same = a.poles.size() == b.poles.size() && a.c_inf == b.c_inf && a.c2 == b.c2;
    for (std::size_t i = 0; same && i < a.poles.size(); ++i)
      same = a.poles[i].wavenumber == b.poles[i].wavenumber && a.poles[i].residue == b.poles[i].residue;
    if (!same) {
      ++mismatches;
      UNSCOPED_INFO("bin " << k << " (" << grid.frequency(k) << " Hz): the splits differ");
    }
  }
  CHECK(mismatches == 0);
}

TEST_CASE("Layered poles: the remainder is regular at every trapped pole", "[soil][layered][poles]") {
  // The second difference of g over +-|Im k_p| around Re k_p is about the pole's peak
  // |rho / Im k_p| (for rho/(k - k_p) exactly |rho/Im k_p| |(1-i)/2 + (-1-i)/2 + 2i| = peak).
  // In the remainder h = g - s it is only what the smooth rest of g bends over that span,
  // when k_p and rho are right; an unsubtracted or misplaced pole leaves about the peak.
  // Light damping (the hysteretic contrast, xi = 3 %): what is left is a small part of the
  // peak (measured <= 0.03). Heavy damping (the viscous test site at 40-80 Hz, omega beta/2 =
  // 5-10 %): the peak is as wide as the distance to the half-space's branch point or to the
  // next mode, which bend h on that span too (the residues check to 1e-8 by circles of three
  // radii); there the subtraction must still remove most of g's second difference (measured:
  // all but 9-17 %).
  constexpr double kCurvatureFraction = 0.05;  // [-] of the peak, light damping
  constexpr double kCurvatureRemoved = 0.2;    // [-] of g's second difference, any damping
  for (const SoilParams& soil : {test::SoftOverStiff(), Contrast()}) {
    const bool light = soil.damping_model == "hysteretic";
    const GreensFunction g(soil);
    std::size_t total = 0;
    for (double f : {5.0, 20.0, 40.0, 80.0}) {
      const double w = kTwoPi * f;
      const GreensSplit s = g.Split(w);
      total += s.poles.size();
      for (const GreensPole& p : s.poles) {
        const double k = p.wavenumber.real(), b = -p.wavenumber.imag();
        const double peak = std::abs(p.residue) / b;
        auto h = [&](double x) { return g.Kernel(x, w) - s.AtK(x); };
        auto gk = [&](double x) { return g.Kernel(x, w); };
        const double curv_h = std::abs(h(k - b) - 2.0 * h(k) + h(k + b));
        const double curv_g = std::abs(gk(k - b) - 2.0 * gk(k) + gk(k + b));
        INFO("f = " << f << " Hz, k_p = " << p.wavenumber << ": second difference of g " << curv_g / peak
                    << ", of h " << curv_h / peak << " of the peak");
        CHECK(b > 0.0);
        CHECK(curv_h < kCurvatureRemoved * curv_g);
        if (light) CHECK(curv_h < kCurvatureFraction * peak);
      }
    }
    // Every profile carries at least its fundamental mode at each frequency.
    CHECK(total >= 4);
  }
}

TEST_CASE("Layered ground transfer: layers of the half-space's material reproduce the homogeneous transfer",
          "[soil][layered][transfer]") {
  const TrackFootprint track{0.6, 1.435};
  const double df = 2.0;
  const std::size_t n = 41;
  GroundTransferSettings settings;
  settings.max_receiver_distance = 150.0;
  const GroundTransfer hom(test::Mevergnies(), track, df, n, settings), lay(EqualLayers(), track, df, n, settings);
  // Same closed-form split (same pole); the remainders by the two kernels' algebra and the
  // layered round-off floor of the quadratures: 1e-5 of the transfer's scale [-].
  constexpr double kTol = 1e-5;
  const double v = 150.0 / 3.6;
  for (double d : {5.0, 40.0, 150.0}) {
    for (std::size_t k : {1, 5, 20, 40}) {
      const double w = kTwoPi * df * k;
      const Complex a = hom.Floquet(k, d, w / v), b = lay.Floquet(k, d, w / v);
      INFO("d = " << d << " m, f = " << df * k << " Hz: " << a << " vs " << b);
      CHECK(std::abs(a - b) < kTol * std::abs(a) + 1e-14);
    }
    constexpr int kRing = 256;
    for (std::size_t k : {1, 15}) {
      std::vector<Complex> a(kRing), b(kRing);
      hom.FloquetRing(k, d, -kPi / track.sleeper_spacing, a);
      lay.FloquetRing(k, d, -kPi / track.sleeper_spacing, b);
      INFO("ring, d = " << d << " m, f = " << df * k << " Hz");
      // The remainder tables interpolate G_h to ~1e-4 of it [-].
      constexpr double kRingTol = 1e-3;
      CHECK(MaxAbsDiff(a, b) < kRingTol * MaxAbs(a));
    }
  }
}

TEST_CASE("Layered ground transfer: a thin soft top layer at low frequency is the bottom material's",
          "[soil][layered][transfer][limit]") {
  // At 1-2 Hz the Rayleigh wavelength (~90-180 m) is 180-360 times the 0.5 m layer: the
  // moving load's field is that of the half-space below, to a few per cent, and much
  // nearer to it than to a half-space of the top material.
  SoilParams thin = test::SoftOverStiff();
  thin.layers[0].thickness = 0.5;
  SoilParams top = test::Mevergnies();
  top.half_space = thin.layers[0];
  top.half_space.thickness = 0.0;
  const TrackFootprint track{0.6, 1.435};
  const double df = 0.5;
  const GroundTransfer g_thin(thin, track, df, 5), g_bottom(test::Mevergnies(), track, df, 5),
      g_top(top, track, df, 5);
  constexpr double kTol = 0.05;  // [-]
  const double v = 100.0 / 3.6;
  for (std::size_t k : {2, 4})
    for (double d : {10.0, 40.0}) {
      const double w = kTwoPi * df * k;
      const Complex a = g_thin.Floquet(k, d, w / v), b = g_bottom.Floquet(k, d, w / v), c = g_top.Floquet(k, d, w / v);
      INFO("f = " << df * k << " Hz, d = " << d << " m: thin " << a << ", bottom " << b << ", top " << c);
      CHECK(std::abs(a - b) < kTol * std::abs(b));
      CHECK(std::abs(a - b) < 0.25 * std::abs(a - c));
    }
}

TEST_CASE("Layered mixed-domain transfer inverted over k_x is the point-load G", "[soil][layered][mixed]") {
  // G(r = y) = (1/pi) int_0^inf G~(k_x, y) dk_x, with G~ = GreensSplit::Mixed (closed forms,
  // the trapped poles among them) + GreensFunction::MixedRemainder (its own q integral),
  // against G(r) by the Hankel integral of the same kernel (railvib greens).
  constexpr double kTol = 1e-4;  // [-] nested quadratures of ~1e-6 each
  const SoilParams soil = Contrast();
  const GreensFunction g(soil);
  for (double f : {5.0, 30.0}) {
    const double w = kTwoPi * f;
    const GreensSplit s = g.Split(w);
    for (double y : {4.0, 20.0}) {
      auto integrand = [&](double kx) { return s.Mixed(kx, y) + g.MixedRemainder(kx, y, w); };
      std::vector<double> b = {0.0};
      const double ks_top = w / std::sqrt(ShearModulus(soil.layers[0]) / soil.layers[0].density);
      const double ks_hs = w / std::sqrt(ShearModulus(soil.half_space) / soil.half_space.density);
      for (double x : {0.5 * ks_hs, ks_hs, ks_top, 1.2 * ks_top}) b.push_back(x);
      for (const GreensPole& p : s.poles) b.push_back(p.wavenumber.real());
      b.push_back(1.2 * ks_top + 40.0 / y);
      std::sort(b.begin(), b.end());
      Complex sum = 0.0;
      for (std::size_t i = 0; i + 1 < b.size(); ++i)
        sum += oracles::IntegrateAdaptive(integrand, b[i], b[i + 1], 1e-17, 400);
      const Complex inverted = sum / kPi, direct = g(y, w);
      INFO("f = " << f << " Hz, y = " << y << " m: " << inverted << " vs " << direct << ", " << s.poles.size()
                  << " poles");
      CHECK(std::abs(inverted - direct) < kTol * std::abs(direct));
    }
  }
}

TEST_CASE("Layered FloquetRing converges in the remainder's reach", "[soil][layered][transfer][convergence]") {
  // With the trapped modes in the split, the remainder holds body and leaky waves only:
  // its real-space sum converges in the reach R as for the half-space (test_ground_transfer).
  // Without the poles the modes' r^-1/2 field would be cut at R and the changes would not
  // fall with R.
  const SoilParams soil = test::SoftOverStiff();
  const TrackFootprint track{0.6, 1.435};
  const double df = 2.5;
  const std::vector<GroundTransfer> reaches = test::ReachLadder(soil, track, df, 33, 100.0);
  constexpr int kRing = 512;
  constexpr double kMinRatio = 1.3;  // [-] as for the half-space: a quarter removed per doubling
  constexpr double kMaxError = 0.07; // [-] of the peak W, as for the half-space
  // Where W itself is damped away (80 Hz at 100 m: e^{-45} of its low-frequency value on
  // this soil, viscous damping omega beta/2 = 10 %) the change is compared with the
  // largest W at that distance over the band, which is what a time history sums; and
  // changes at that level of it are converged as far as the test can see [-].
  constexpr double kBandFloor = 1e-3;
  const std::vector<std::size_t> bins = {2, 8, 32};
  for (double d : {5.0, 40.0, 100.0}) {
    std::vector<double> peak(bins.size()), first(bins.size()), second(bins.size());
    double band_peak = 0.0;
    for (std::size_t b = 0; b < bins.size(); ++b) {
      const test::ReachChange c = test::RingReachChange(reaches, bins[b], d, kRing);
      peak[b] = c.peak;
      first[b] = c.first;
      second[b] = c.second;
      band_peak = std::max(band_peak, peak[b]);
    }
    for (std::size_t b = 0; b < bins.size(); ++b) {
      INFO("f = " << df * bins[b] << " Hz, d = " << d << " m: changes " << first[b] / peak[b] << ", "
                  << second[b] / peak[b] << " of the bin's peak; the bin's peak " << peak[b] / band_peak
                  << " of the band's");
      CHECK((first[b] < kMaxError * peak[b] || first[b] < kBandFloor * band_peak));
      CHECK((first[b] > kMinRatio * second[b] || second[b] < kBandFloor * band_peak));
    }
  }
}

TEST_CASE("Layered remainder interpolant equals the direct remainder at random wavenumbers",
          "[soil][layered][interpolant]") {
  // A layered soil's wavenumber integrals (the moving-load transfer's q-integrals, the
  // remainder table's Hankel plans) evaluate h = g - s from one piecewise Chebyshev
  // interpolant per frequency (remainder_interpolant.hpp: 16 nodes a panel, built to 1e-10
  // of the panel's largest |g|, or to the kernel's round-off 1e-12 (1 + (k/|k_S|)^2)).
  // Checked against the direct h = Kernel - Split at random k: uniform over the waves'
  // range (where the branch points and the trapped poles are), within 5 |Im k_p| of each
  // pole (where g peaks and h is the difference of two large terms), and log-uniform up
  // to the interpolant's end.
  // The bound is relative to |g(k)| times the round-off growth: 1e-8, a hundred times the
  // build's own tolerance, because the build's is relative to the panel's largest |g|,
  // which beside a pole's peak exceeds |g(k)| (measured worst 4e-11, at 0.5 Hz; INFO) [-].
  constexpr double kTol = 1e-8;
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const SoilParams& soil : {test::SoftOverStiff(), Contrast()}) {
    const GreensFunction g(soil);
    for (double f_hz : {0.5, 2.0, 10.0, 40.0, 100.0}) {
      const double omega = kTwoPi * f_hz;
      double k_top = 0.0;
      const std::size_t panels = g.RemainderInterpolantPanels(omega, &k_top);
      INFO("f = " << f_hz << " Hz: " << panels << " panels up to k = " << k_top << " rad/m");
      REQUIRE(panels > 0);  // else the integrals fall back to the direct kernel
      const GreensSplit split = g.Split(omega);
      double ks_max = 0.0, ks_min = 1e300;
      for (const SoilLayerParams* l : {&soil.half_space, &soil.layers.front()}) {
        const Complex ks = MakeComplexMaterial(*l, soil.damping_model, omega).ks;
        ks_max = std::max(ks_max, ks.real());
        ks_min = std::min(ks_min, std::abs(ks));
      }
      std::vector<double> ks;
      for (int i = 0; i < 300; ++i) ks.push_back(1.5 * ks_max * unit(rng));
      for (const GreensPole& p : split.poles)
        for (int i = 0; i < 40; ++i)
          ks.push_back(p.wavenumber.real() + 5.0 * p.wavenumber.imag() * (2.0 * unit(rng) - 1.0));
      for (int i = 0; i < 200; ++i) ks.push_back(1.5 * ks_max * std::pow(k_top / (1.5 * ks_max), unit(rng)));
      double worst = 0.0, worst_k = 0.0;
      for (double k : ks) {
        const Complex gk = g.Kernel(k, omega);
        const Complex direct = gk - split.AtK(k);
        const double cond = 1.0 + (k / ks_min) * (k / ks_min);
        const double e = std::abs(g.Remainder(k, omega) - direct) / (cond * std::abs(gk));
        if (e > worst) {
          worst = e;
          worst_k = k;
        }
      }
      INFO("worst error " << worst << " of |g| (1 + (k/|k_S|)^2) at k = " << worst_k << " rad/m");
      CHECK(worst < kTol);
    }
  }
}

TEST_CASE("Layered remainder table: 12 rows per Rayleigh wavelength converge the ring transfer",
          "[soil][layered][transfer][convergence]") {
  // The dynamic lines sum the remainder table G_h over the sleepers (FloquetRing). Its
  // rows are 12 per Rayleigh wavelength of the slowest material (GroundTransferSettings::
  // points_per_wavelength, as for a half-space: the trapped modes are in the split, and
  // what remains runs at the body waves' k_S); before kLayeredMethodVersion 6 a layered
  // soil's table had twice as many. Against a table of 48 rows per wavelength, on the
  // layered test site's soil, at the screening's receivers and across its band.
  const SoilParams soil = test::SoftOverStiff();
  const TrackFootprint track{0.6, 1.435};
  const double df = 2.5;
  const std::size_t n = 41;  // to 100 Hz
  GroundTransferSettings coarse, fine;
  coarse.max_receiver_distance = fine.max_receiver_distance = 100.0;
  fine.points_per_wavelength = 4.0 * coarse.points_per_wavelength;
  REQUIRE(coarse.points_per_wavelength == 12.0);
  const GroundTransfer a(soil, track, df, n, coarse), b(soil, track, df, n, fine);
  // Cubic interpolation of an e^{-i k_S r} wave at 12 points per Rayleigh wavelength errs
  // by up to (2 pi / 12)^4 / 24 * 9/16 = 2e-3 of it, and G_h is a part of W only: measured
  // at most 1.1e-4 of the bin's peak |W| (INFO), and the screening's PPV on the test site
  // moves by 2e-5 (docs/ground-transfer.md). Bound [-]:
  constexpr double kTol = 5e-4;
  // Where W is damped away (100 Hz at 40 and 100 m: the bin's peak is 1e-8 and 3e-9 of the
  // band's at that distance on this soil, and the change 1 % and 2 % of it) the bin's
  // peak is replaced by this share of the band's peak |W|, which is what a time history
  // sums (measured changes there: 1e-10 of the band's peak) [-].
  constexpr double kBandFloor = 1e-3;
  constexpr int kRing = 256;
  const std::vector<std::size_t> bins = {2, 8, 20, 40};
  for (double d : {10.0, 40.0, 100.0}) {
    std::vector<double> peak, diff;
    for (std::size_t k : bins) {
      std::vector<Complex> wa(kRing), wb(kRing);
      a.FloquetRing(k, d, -kPi / track.sleeper_spacing, wa);
      b.FloquetRing(k, d, -kPi / track.sleeper_spacing, wb);
      peak.push_back(MaxAbs(wb));
      diff.push_back(MaxAbsDiff(wa, wb));
    }
    const double band_peak = *std::max_element(peak.begin(), peak.end());
    for (std::size_t i = 0; i < bins.size(); ++i) {
      INFO("d = " << d << " m, f = " << df * bins[i] << " Hz: change " << diff[i] / peak[i] << " of the bin's peak |W|, "
                  << diff[i] / band_peak << " of the band's; the bin's peak " << peak[i] / band_peak << " of the band's");
      CHECK(diff[i] < kTol * std::max(peak[i], kBandFloor * band_peak));
    }
  }
}
