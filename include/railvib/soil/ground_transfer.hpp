// The ground transfer of a track: from the loads that the sleepers put into the soil to
// the vertical surface displacement at a receiver beside the line ([Kouroussis2015]
// section 2.4; DESIGN.md "The screening path" step 4; docs/ground-transfer.md). It is the
// one ground component of both solution paths: the screening uses its Floquet form, the
// time-domain verification its sleeper-by-sleeper form and the Floquet form for the
// quasi-static loads beyond its finite track.
//
// Geometry. Track along x, sleepers at x_j = j L (j in Z), receiver at (0, d), d from the
// track centre line. A sleeper's load (one-rail ballast force F, DESIGN.md) acts on the
// soil as two vertical point loads F at its rail seats (x_j, +-g/2), g the track gauge,
// at offsets y+- = d -+ g/2 from the receiver.
//
// Method. G = G_s + G_h with the closed-form split of greens_split.hpp. For Floquet loads
// F_j = e^{-i kappa x_j} on every sleeper (the steady response of the periodic track to a
// moving load), Poisson's summation formula turns the sum over the infinite track exactly
// into wavenumbers:
//   W(kappa) = sum_j e^{-i kappa x_j} [G(r_j+) + G(r_j-)]
//            = (1/L) sum_m [G~(kappa + 2 pi m/L, y+) + G~(kappa + 2 pi m/L, y-)],
// and G~ = G~_s + G~_h with G~_s = GreensSplit::Mixed in closed form, so the long-range
// parts (the static 1/r field, whose sum along an infinite line diverges logarithmically
// as omega -> 0, and the Rayleigh waves) are summed exactly. The aliases m != 0 (the
// sleepers' discreteness) are kept while e^{-(|kappa_m| - k_w) y+} > 1e-16, k_w the
// largest Re k of the split. The remainder G~_h is obtained in one of two ways:
//  - Floquet (one wavenumber): G~_h by its own wavenumber integral
//    (GreensFunction::MixedRemainder). This is the form for the moving constant load
//    (kappa = omega/v, beyond the shear wavenumber), whose G~_h is exponentially small
//    while the real-space terms are not: a sum over sleepers would cancel to a few per
//    mille of its terms and keep the table's interpolation error.
//  - FloquetRing (all n wavenumbers kappa_0 - i 2 pi/(n L) of a ring of n bays, the
//    screening's profile period; the dynamic loads): G_h summed in real space over the
//    sleepers within its reach R_h(f) = max(remainder_reach, remainder_reach_wavelengths
//    lambda_S(f)), with a cosine taper over the outer taper_fraction of R_h, from a table
//    (greens_table.hpp, part kRemainder), folded modulo n and transformed by one FFT
//    (exact: e^{-i kappa_i x_j} is n-periodic in j up to e^{-i kappa_0 x_j}). Its error is
//    absolute, about the table's, small against the propagating wavenumbers that carry
//    the dynamic loads' field.
// For explicit loads at given sleepers (the time-domain path),
//   G(r+) + G(r-) = GreensSplit::RealSpace(r+-) + tapered G_h(r+-).
// Convergence in the reach and the taper is tested (test_ground_transfer.cpp) against an
// independent wavenumber-integral oracle (oracles/moving_load_half_space.hpp).
//
// Frequencies f_k = k df, k = 1 .. num_freqs-1 (f = 0: the static displacement of an
// infinite line load is unbounded; the transfer serves velocities, which vanish there).
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "railvib/core/archive.hpp"
#include "railvib/core/types.hpp"
#include "railvib/soil/greens_function.hpp"
#include "railvib/soil/greens_split.hpp"
#include "railvib/soil/greens_table.hpp"
#include "railvib/soil/soil_params.hpp"

namespace railvib::soil {

/// Numerical controls of the remainder sum (see the file comment).
struct GroundTransferSettings {
  double remainder_reach = 150.0;            ///< R_0, smallest reach of G_h [m] > 0
  double remainder_reach_wavelengths = 3.0;  ///< reach of G_h in shear wavelengths [-] >= 0
  double taper_fraction = 0.2;               ///< cosine taper over this outer fraction of the reach [-] in [0, 1)
  double points_per_wavelength = 12.0;       ///< G_h table samples per Rayleigh wavelength [-] >= 4
  /// FloquetRing drops the closed-form terms at |kappa| > k_w + ring_cut_exponent / y+
  /// (below e^{-ring_cut_exponent} of their value at the soil's waves; e^{-16} = 1e-7,
  /// below the screening's kernel tolerance 1e-5) [-] > 0.
  double ring_cut_exponent = 16.0;
  /// Farthest receiver served. The remainder's sleepers around a receiver at d are those
  /// within R_h(f) + min(d, this) of it: the reach is counted beyond the receiver's own
  /// distance, so that a far receiver still sums G_h's r^-2 body waves from the track
  /// (with the reach counted from the receiver alone, a receiver beyond R_h would see
  /// none of them) [m] >= 0.
  double max_receiver_distance = 0.0;
  /// The wavenumber quadrature of the splits and the remainder table.
  GreensSettings greens{};
};

/// The keys of the [screening.ground] preset table (the bounds the constructor enforces).
template <class Archive>
void Serialize(Archive& a, GroundTransferSettings& s) {
  a.Value("remainder_reach_m", s.remainder_reach, Bound::Positive(), "R_0, smallest reach of the remainder G_h");
  a.Value("remainder_reach_wavelengths", s.remainder_reach_wavelengths, Bound::NonNegative(),
          "reach of G_h in shear wavelengths (the larger of the two reaches is used)");
  a.Value("taper_fraction", s.taper_fraction, Bound::ClosedOpen(0.0, 1.0),
          "cosine taper of G_h over this outer fraction of the reach");
  a.Value("points_per_wavelength", s.points_per_wavelength, Bound::Range(4.0, 1e3),
          "G_h table samples per Rayleigh wavelength");
  a.Value("ring_cut_exponent", s.ring_cut_exponent, Bound::Positive(),
          "the Floquet ring drops closed-form terms below e^-this of their value at the soil's waves");
  a.Value("max_receiver_distance_m", s.max_receiver_distance, Bound::NonNegative(),
          "farthest receiver served (0: set by each run from its receivers)");
  a.Table("greens", s.greens, "the wavenumber quadrature (soil/greens_function.hpp GreensSettings)");
}

/// Where the track loads the soil: sleeper spacing and the rail seats' distance.
struct TrackFootprint {
  double sleeper_spacing = 0.6;  ///< L [m] > 0
  double track_gauge = 1.435;    ///< g, distance between the two rail seats of a sleeper [m] >= 0
};

/// Smallest receiver distance from the track centre line: 1 m beyond the outer rail seat [m].
double MinReceiverDistance(const TrackFootprint& track);

/// A finite loaded section of the track, |x| <= half_length: the sleepers' weight is 1 up
/// to half_length - clearance - taper, falls by a half cosine to 0 at half_length -
/// clearance, and is 0 beyond (the time-domain run's flexible section, away from its ends).
struct TrackSection {
  double half_length = 0.0;  ///< [m] > clearance + taper
  double clearance = 10.0;   ///< [m] >= 0
  double taper = 20.0;       ///< [m] > 0
  double Weight(double x) const;
  bool operator==(const TrackSection&) const = default;
};

class GroundTransfer {
 public:
  /// Builds the splits and the remainder table (or takes it from the caches) for
  /// f_k = k df, k < num_freqs. @throws ConfigError on bad settings or soil.
  GroundTransfer(const SoilParams& soil, const TrackFootprint& track, double df, std::size_t num_freqs,
                 const GroundTransferSettings& settings = {}, const GreensTableSettings& table_options = {});
  ~GroundTransfer();
  GroundTransfer(GroundTransfer&&) noexcept;
  GroundTransfer& operator=(GroundTransfer&&) noexcept;

  /// The rail seats within `reach` of a receiver at distance d: sleeper index, distance
  /// and taper weight, for FloquetRing to reuse over the bins that share a reach.
  struct Seats {
    double distance = 0.0, reach = 0.0;  ///< [m]
    std::vector<long> j;
    std::vector<double> r, w;
  };
  Seats SeatsWithin(double d, double reach) const;

  /// out[i] = W(kappa_0 - i 2 pi/(n L)) at f_k for i = 0 .. n-1 (n = out.size()): the
  /// displacement at the receiver at distance d per unit Floquet sleeper load [m/N].
  /// `seats` (optional) is used if it was made for d and this bin's reach.
  /// @pre 1 <= k < num_freqs, d >= MinReceiverDistance.
  void FloquetRing(std::size_t k, double d, double kappa0, std::span<Complex> out,
                   const Seats* seats = nullptr) const;
  /// The same sum over the sleepers of a finite section only, weighted by
  /// section.Weight(x_j), with the full G (SleeperGreens) [m/N].
  void SectionRing(std::size_t k, double d, double kappa0, const TrackSection& section,
                   std::span<Complex> out) const;
  /// W(kappa) at f_k, one wavenumber, with the remainder by its wavenumber integral [m/N].
  Complex Floquet(std::size_t k, double d, double kappa) const;
  /// out[s] = G(r_s+) + G(r_s-) at f_k for a unit load at both rail seats of a sleeper at
  /// x[s] [m/N]. @pre 1 <= k < num_freqs.
  void SleeperGreens(std::size_t k, double d, std::span<const double> x, std::span<Complex> out) const;

  std::size_t num_freqs() const;
  double df() const;
  const TrackFootprint& track() const;
  const GroundTransferSettings& settings() const;
  const GreensSplit& split(std::size_t k) const;
  /// R_h(f_k), the reach of the remainder sum [m].
  double remainder_reach(std::size_t k) const;
  /// The reach used for a receiver at d: remainder_reach(k) + min(d, max_receiver_distance) [m].
  double remainder_reach(std::size_t k, double d) const;
  const GreensTable& remainder_table() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace railvib::soil
