// The support under one rail seat ([Kouroussis2015] section 2.2, Fig. 2): the railpad
// (k_p, d_p) between the rail above the sleeper and the sleeper (mass m), the ballast
// (k_b, d_b) between the sleeper and the foundation mass m_f, the foundation's spring
// and damper (k_f, d_f) to the fixed ground, and the coupling (k_c, d_c) between
// adjacent foundation masses. One rail line, values per rail seat; the railpad and
// ballast may be scaled per sleeper (transition zones).
//
// The one statement of that stencil: TrackModel (track_model.hpp) assembles it at every
// sleeper of a finite section, FloquetBay (floquet_bay.hpp) once, with the coupling
// closed on the Floquet neighbours. Each adds a link through StampLink, so the two
// assemble the same entries in the same order.
#pragma once

#include <array>

#include "railvib/track/track_params.hpp"

namespace railvib::track {

/// The local DOFs of a rail seat's support (vertical, positive downward).
enum SupportDof : int { kSupportRail = 0, kSupportSleeper = 1, kSupportFoundation = 2, kNumSupportDofs = 3 };
/// The far end of a link to the fixed ground.
inline constexpr int kSupportGround = -1;

/// A spring and a dashpot in parallel between local DOFs a and b (b = kSupportGround:
/// between a and the fixed ground).
struct SupportLink {
  int a;
  int b;
  double stiffness;  ///< [N/m]
  double damping;    ///< [N s/m]
};

/// A lumped mass on a local DOF.
struct SupportMass {
  int dof;
  double mass;  ///< [kg]
};

struct SupportStencil {
  /// Railpad (rail - sleeper), ballast (sleeper - foundation), foundation (foundation -
  /// ground), in that order; the railpad and ballast scaled.
  std::array<SupportLink, 3> links;
  /// Sleeper, foundation.
  std::array<SupportMass, 2> masses;
  /// k_c, d_c between this seat's foundation (a) and the next seat's (b), both
  /// kSupportFoundation of their seat.
  SupportLink coupling;

  const SupportLink& railpad() const { return links[0]; }
  const SupportLink& ballast() const { return links[1]; }
};

/// The stencil of one rail seat of `params`, its railpad and ballast stiffness and
/// damping multiplied by `scale` (> 0; 1: as the parameters give them).
SupportStencil RailSeatSupport(const TrackParams& params, double scale = 1.0);

/// Adds a link's value v (a stiffness, a damping or an impedance k + i omega d) between
/// global DOFs i and j through add(row, col, value): [v -v; -v v] on (i, j), in the order
/// (i,i), (j,j), (i,j), (j,i); j < 0 (the ground): v on (i,i) only.
template <typename Add, typename Value>
void StampLink(Add&& add, int i, int j, const Value& v) {
  add(i, i, v);
  if (j < 0) return;
  add(j, j, v);
  add(i, j, -v);
  add(j, i, -v);
}

}  // namespace railvib::track
