#include "moving_load_transfer.hpp"

#include <algorithm>
#include <cmath>

#include "railvib/core/complex_fft.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/parallel.hpp"
#include "railvib/core/units.hpp"

namespace railvib::screening::internal {
namespace {

double ZoneStep(double l) { return units::kTwoPi / l / kKappaSamples; }

}  // namespace

ZoneSamples SampleZone(const track::FloquetBay& bay, double omega, double speed) {
  const double l = bay.params().support.sleeper_spacing;
  const double dk = ZoneStep(l);
  ZoneSamples out{CVec(kKappaSamples + 3), CVec(kKappaSamples + 3)};
  for (int m = 0; m < kKappaSamples + 3; ++m) {
    const double kappa = -units::kPi / l + (m - 1) * dk;
    const track::FloquetResponse r = bay.Solve(kappa, omega, speed);
    out.ballast(m) = r.ballast_force;
    out.rail(m) = r.rail_at_sleeper;
  }
  return out;
}

Complex InterpolateZone(const CVec& s, double kappa, double l) {
  const double dk = ZoneStep(l);
  const double u = (kappa + units::kPi / l) / dk + 1.0;  // position in samples
  int i = static_cast<int>(std::floor(u));
  i = std::clamp(i, 1, kKappaSamples);
  const double t = u - i;
  // Catmull-Rom through s[i-1], s[i], s[i+1], s[i+2].
  const Complex p0 = s(i - 1), p1 = s(i), p2 = s(i + 1), p3 = s(i + 2);
  return p1 + 0.5 * t * (p2 - p0 + t * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + t * (3.0 * (p1 - p2) + p3 - p0)));
}

void BuildTrackTransfer(const track::FloquetBay& bay, SpeedTransfer& s, int num_threads) {
  const int n = s.period_bays;
  const double l = bay.params().support.sleeper_spacing;
  s.first_line.assign(s.num_bins, 0);
  s.phi_ballast.assign(s.num_bins, CVec());
  s.phi_rail.assign(s.num_bins, CVec());
  ParallelFor(s.num_bins, num_threads, [&](int k) {
    const double omega = units::kTwoPi * k * s.df;
    const ZoneSamples z = SampleZone(bay, omega, s.speed);
    const CVec& zb = z.ballast;
    const CVec& zr = z.rail;
    const long nc = std::lround(omega / s.speed / s.dphi);
    const long first = nc - n / 2;
    s.first_line[k] = first;
    CVec b(n), r(n);
    for (int i = 0; i < n; ++i) {
      const double kappa = omega / s.speed - static_cast<double>(first + i) * s.dphi;
      b(i) = InterpolateZone(zb, kappa, l);
      r(i) = InterpolateZone(zr, kappa, l);
    }
    s.phi_ballast[k] = std::move(b);
    s.phi_rail[k] = std::move(r);
  });
}

ReceiverTransfer BuildReceiverTransfer(const SpeedTransfer& s, const soil::GreensTable& greens,
                                       const track::TrackParams& track, const ScreeningSettings& settings,
                                       double distance, int num_threads) {
  const int n = s.period_bays;
  const double l = track.support.sleeper_spacing;
  const double half_gauge = 0.5 * track.track_gauge;
  const double r_max = settings.max_distance_m;
  const double r_taper = (1.0 - settings.taper_fraction) * r_max;
  // Sleepers j with a rail seat within r_max: |x_j| <= sqrt(r_max^2 - (d - g/2)^2).
  const double near = std::abs(distance - half_gauge);
  const int j_max = static_cast<int>(std::floor(std::sqrt(std::max(0.0, r_max * r_max - near * near)) / l));
  RAILVIB_DEMAND(2 * j_max + 1 <= n, "sleeper sum longer than the profile period");
  std::vector<double> radii, weights;
  std::vector<int> index;
  auto taper = [&](double r) {
    if (r <= r_taper) return 1.0;
    if (r >= r_max) return 0.0;
    return 0.5 * (1.0 + std::cos(units::kPi * (r - r_taper) / (r_max - r_taper)));
  };
  for (int j = -j_max; j <= j_max; ++j) {
    const double x = j * l;
    for (double y : {distance - half_gauge, distance + half_gauge}) {
      const double r = std::hypot(x, y);
      const double w = taper(r);
      if (w <= 0.0) continue;
      radii.push_back(r);
      weights.push_back(w);
      index.push_back(j);
    }
  }
  ReceiverTransfer out;
  out.distance = distance;
  out.windows.resize(s.num_bins);
  std::vector<CVec> psi(s.num_bins);
  ParallelFor(s.num_bins, num_threads, [&](int k) {
    const double omega = units::kTwoPi * k * s.df;
    std::vector<Complex> g(radii.size());
    greens.Evaluate(static_cast<std::size_t>(k), radii, g);
    CVec seq = CVec::Zero(n);
    for (std::size_t i = 0; i < radii.size(); ++i) {
      const int j = index[i];
      seq((j + n) % n) += weights[i] * g[i] * std::exp(Complex(0.0, -omega * j * l / s.speed));
    }
    fft::ComplexDft(seq, fft::Direction::kBackward);  // W_n = sum_j s_j e^{+2 pi i n j / N}
    CVec p(n);
    const long first = s.first_line[k];
    for (int i = 0; i < n; ++i) {
      const long line = first + i;
      p(i) = Complex(0.0, omega) * s.phi_ballast[k](i) * seq(static_cast<int>(((line % n) + n) % n));
    }
    psi[k] = std::move(p);
  });
  // Windows: the smallest range holding every |Psi| above the tolerance.
  for (int k = 0; k < s.num_bins; ++k) {
    const CVec& p = psi[k];
    Window w;
    w.offset = out.values.size();
    const double peak = p.size() ? p.cwiseAbs().maxCoeff() : 0.0;
    if (peak > 0.0) {
      const double floor = settings.kernel_tolerance * peak;
      int lo = 0, hi = static_cast<int>(p.size()) - 1;
      while (lo < hi && std::abs(p(lo)) < floor) ++lo;
      while (hi > lo && std::abs(p(hi)) < floor) --hi;
      w.begin = s.first_line[k] + lo;
      w.length = hi - lo + 1;
      for (int i = lo; i <= hi; ++i) out.values.emplace_back(p(i));
    }
    out.windows[k] = w;
  }
  return out;
}

}  // namespace railvib::screening::internal
