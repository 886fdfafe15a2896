#include "moving_load_transfer.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "railvib/core/complex_fft.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/parallel.hpp"
#include "railvib/core/progress.hpp"
#include "railvib/core/units.hpp"

namespace railvib::screening::internal {
namespace {

double ZoneStep(double l) { return units::kTwoPi / l / kKappaSamples; }

}  // namespace

ZoneSamples SampleZone(const track::FloquetBay& bay, double omega, double speed) {
  const double l = bay.params().support.sleeper_spacing;
  const double dk = ZoneStep(l);
  ZoneSamples out{CVec(kKappaSamples + 3), CVec(kKappaSamples + 3)};
  std::array<double, kKappaSamples + 3> kappas;
  for (int m = 0; m < kKappaSamples + 3; ++m) kappas[m] = -units::kPi / l + (m - 1) * dk;
  std::array<track::FloquetResponse, kKappaSamples + 3> r;
  bay.SolveMany(omega, speed, kappas, r);  // the frequency's part of the bay assembled once
  for (int m = 0; m < kKappaSamples + 3; ++m) {
    out.ballast(m) = r[m].ballast_force;
    out.rail(m) = r[m].rail_at_sleeper;
  }
  return out;
}

namespace {

/// Catmull-Rom through s[i-1], s[i], s[i+1], s[i+2], in the form p1 + t/2 (c1 + t (c2 + t c3)).
struct ZoneSegment {
  Complex p1, c1, c2, c3;
  ZoneSegment(const CVec& s, int i) {
    const Complex p0 = s(i - 1), p2 = s(i + 1), p3 = s(i + 2);
    p1 = s(i);
    c1 = p2 - p0;
    c2 = 2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3;
    c3 = 3.0 * (p1 - p2) + p3 - p0;
  }
  Complex At(double t) const { return p1 + 0.5 * t * (c1 + t * (c2 + t * c3)); }
};

/// The segment index of kappa over the zone samples, and the offset t in it.
int ZoneIndex(double kappa, double l, double& t) {
  const double u = (kappa + units::kPi / l) / ZoneStep(l) + 1.0;  // position in samples
  const int i = std::clamp(static_cast<int>(std::floor(u)), 1, kKappaSamples);
  t = u - i;
  return i;
}

}  // namespace

Complex InterpolateZone(const CVec& s, double kappa, double l) {
  double t = 0.0;
  const int i = ZoneIndex(kappa, l, t);
  return ZoneSegment(s, i).At(t);
}

void SampleTrack(const track::FloquetBay& bay, SpeedTransfer& s, int num_threads) {
  s.zones.assign(s.num_bins, ZoneSamples{});
  s.phi_static_ballast = CVec::Zero(s.num_bins);
  s.phi_static_rail = CVec::Zero(s.num_bins);
  ParallelFor(s.num_bins, num_threads, [&](int k) {
    const double omega = units::kTwoPi * k * s.df;
    s.zones[k] = SampleZone(bay, omega, s.speed);
    const track::FloquetResponse q = bay.Solve(omega / s.speed, omega, s.speed);
    s.phi_static_ballast(k) = q.ballast_force;
    s.phi_static_rail(k) = q.rail_at_sleeper;
  });
}

void SetLines(SpeedTransfer& s) {
  s.first_line.assign(s.num_bins, 0);
  for (int k = 0; k < s.num_bins; ++k) {
    const double omega = units::kTwoPi * k * s.df;
    s.first_line[k] = std::lround(omega / s.speed / s.dphi) - s.period_bays / 2;
  }
}

void ZoneLines(const SpeedTransfer& s, int k, const CVec& zone, double l, CVec& out) {
  const int n = s.period_bays;
  const double omega = units::kTwoPi * k * s.df;
  const long first = s.first_line[k];
  out.resize(n);
  // About N / kKappaSamples lines per segment: each segment's coefficients once.
  int current = 0;
  ZoneSegment segment(zone, 1);
  for (int i = 0; i < n; ++i) {
    double t = 0.0;
    const int j = ZoneIndex(omega / s.speed - static_cast<double>(first + i) * s.dphi, l, t);
    if (j != current) {
      segment = ZoneSegment(zone, j);
      current = j;
    }
    out(i) = segment.At(t);
  }
}

ReceiverTransfer BuildReceiverTransfer(const SpeedTransfer& s, const soil::GroundTransfer& ground,
                                       double kernel_tolerance, double distance,
                                       const std::optional<soil::TrackSection>& section, int num_threads,
                                       bool dynamic, const ProgressFn& progress) {
  ReceiverTransfer out;
  out.distance = distance;
  out.section = section;
  out.static_spectrum = CVec::Zero(s.num_bins);
  out.psi_static = CVec::Zero(s.num_bins);
  // The moving loads' line takes about half of a receiver's first build, the dynamic
  // lines the other half.
  ProgressCounter counter(progress, static_cast<std::size_t>(s.num_bins), 0.0, dynamic ? 0.5 : 1.0);
  ParallelFor(s.num_bins, num_threads, [&](int k) {
    const ProgressTick tick{counter};
    if (k == 0) return;  // V(0) = 0: the velocity of a steady state has no mean
    const double omega = units::kTwoPi * k * s.df;
    // The moving constant loads' line n = 0 (kappa = omega/v) at every bin, by the
    // transfer's accurate single-kappa form.
    out.psi_static(k) = Complex(0.0, omega) * s.phi_static_ballast(k) *
                        ground.Floquet(static_cast<std::size_t>(k), distance, omega / s.speed);
  });
  if (dynamic) {
    const ProgressFn second_half = progress ? ProgressFn([&](double f) { progress(0.5 + 0.5 * f); }) : ProgressFn{};
    AddDynamicLines(s, ground, kernel_tolerance, out, num_threads, second_half);
  }
  return out;
}

void AddDynamicLines(const SpeedTransfer& s, const soil::GroundTransfer& ground, double kernel_tolerance,
                     ReceiverTransfer& out, int num_threads, const ProgressFn& progress) {
  if (out.has_dynamic) return;
  const int n = s.period_bays;
  const double distance = out.distance;
  std::vector<CVec> psi(s.num_bins);
  // Most bins share the smallest reach of the remainder sum: their seats once.
  const soil::GroundTransfer::Seats seats =
      ground.SeatsWithin(distance, ground.remainder_reach(static_cast<std::size_t>(s.num_bins - 1), distance));
  ProgressCounter counter(progress, static_cast<std::size_t>(s.num_bins));
  ParallelFor(s.num_bins, num_threads, [&](int k) {
    const ProgressTick tick{counter};
    if (k == 0) return;
    const double omega = units::kTwoPi * k * s.df;
    const long first = s.first_line[k];
    CVec w(n);
    const double kappa0 = omega / s.speed - static_cast<double>(first) * s.dphi;
    const std::span<Complex> ws(w.data(), static_cast<std::size_t>(n));
    if (out.section)
      ground.SectionRing(static_cast<std::size_t>(k), distance, kappa0, *out.section, ws);
    else
      ground.FloquetRing(static_cast<std::size_t>(k), distance, kappa0, ws, &seats);
    CVec phi;
    ZoneLines(s, k, s.zones[k].ballast, ground.track().sleeper_spacing, phi);
    psi[k] = Complex(0.0, omega) * phi.cwiseProduct(w);
  });
  // Windows: the smallest range holding every |Psi| above the tolerance.
  out.windows.assign(s.num_bins, Window{});
  out.values.clear();
  for (int k = 0; k < s.num_bins; ++k) {
    const CVec& p = psi[k];
    Window w;
    w.offset = out.values.size();
    const double peak = p.size() ? p.cwiseAbs2().maxCoeff() : 0.0;  // squared magnitudes: no hypot
    if (peak > 0.0) {
      const double floor = kernel_tolerance * kernel_tolerance * peak;
      int lo = 0, hi = static_cast<int>(p.size()) - 1;
      while (lo < hi && std::norm(p(lo)) < floor) ++lo;
      while (hi > lo && std::norm(p(hi)) < floor) --hi;
      w.begin = s.first_line[k] + lo;
      w.length = hi - lo + 1;
      for (int i = lo; i <= hi; ++i) out.values.emplace_back(p(i));
    }
    out.windows[k] = w;
  }
  out.has_dynamic = true;
}

}  // namespace railvib::screening::internal
