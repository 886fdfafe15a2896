#include "railvib/track/support_stencil.hpp"

namespace railvib::track {

SupportStencil RailSeatSupport(const TrackParams& params, double scale) {
  const SupportParams& s = params.support;
  const FoundationParams& f = params.foundation;
  SupportStencil st{};
  st.links = {SupportLink{kSupportRail, kSupportSleeper, scale * s.railpad_stiffness, scale * s.railpad_damping},
              SupportLink{kSupportSleeper, kSupportFoundation, scale * s.ballast_stiffness, scale * s.ballast_damping},
              SupportLink{kSupportFoundation, kSupportGround, f.stiffness, f.damping}};
  st.masses = {SupportMass{kSupportSleeper, s.sleeper_mass}, SupportMass{kSupportFoundation, f.mass}};
  st.coupling = SupportLink{kSupportFoundation, kSupportFoundation, f.coupling_stiffness, f.coupling_damping};
  return st;
}

}  // namespace railvib::track
