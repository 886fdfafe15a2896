#include "railvib/track/track_model.hpp"

#include <algorithm>
#include <cmath>

#include "railvib/core/error.hpp"
#include "railvib/track/rail_beam_element.hpp"
#include "railvib/track/support_stencil.hpp"

namespace railvib::track {

TrackModel::TrackModel(const TrackParams& params, int num_sleepers, std::vector<double> support_scale)
    : params_(params), num_sleepers_(num_sleepers), scale_(std::move(support_scale)) {
  RAILVIB_DEMAND(num_sleepers >= 2, "a track model needs at least two sleepers");
  if (scale_.empty()) scale_.assign(num_sleepers, 1.0);
  RAILVIB_DEMAND(static_cast<int>(scale_.size()) == num_sleepers, "one support factor per sleeper");
  for (double s : scale_) RAILVIB_DEMAND(s > 0.0, "support factors must be positive");

  const int nn = params.elements_per_bay;
  num_rail_nodes_ = (num_sleepers - 1) * nn + 1;
  rail_dof_.resize(num_rail_nodes_);
  sleeper_dof_.resize(num_sleepers);
  int next = 0;
  for (int node = 0; node < num_rail_nodes_; ++node) {
    rail_dof_[node] = next;
    next += 2;
    if (node % nn == 0) {
      sleeper_dof_[node / nn] = next;
      next += 2;
    }
  }
  num_dofs_ = next;

  std::vector<Triplet> mt, ct, kt;
  const double l = params.support.sleeper_spacing / nn;
  const Matrix4 ke = BeamElementStiffness(RailBendingStiffness(params.rail), l);
  const Matrix4 me = BeamElementMass(RailMassPerLength(params.rail), l);
  for (int e = 0; e < num_rail_nodes_ - 1; ++e) {
    const int d[4] = {rail_dof_[e], rail_dof_[e] + 1, rail_dof_[e + 1], rail_dof_[e + 1] + 1};
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) {
        kt.emplace_back(d[a], d[b], ke(a, b));
        mt.emplace_back(d[a], d[b], me(a, b));
      }
  }
  // The support stencil (support_stencil.hpp) at every sleeper, the foundation coupled to
  // the next sleeper's.
  auto into = [](std::vector<Triplet>& t) { return [&t](int i, int j, double v) { t.emplace_back(i, j, v); }; };
  for (int j = 0; j < num_sleepers; ++j) {
    const SupportStencil st = RailSeatSupport(params, scale_[j]);
    const int dof[kNumSupportDofs] = {rail_dof_[sleeper_node(j)], sleeper_dof(j), foundation_dof(j)};
    auto global = [&dof](int local) { return local == kSupportGround ? -1 : dof[local]; };
    for (const SupportLink& l : st.links) {
      StampLink(into(kt), global(l.a), global(l.b), l.stiffness);
      StampLink(into(ct), global(l.a), global(l.b), l.damping);
    }
    for (const SupportMass& m : st.masses) mt.emplace_back(dof[m.dof], dof[m.dof], m.mass);
    if (j + 1 < num_sleepers) {
      StampLink(into(kt), foundation_dof(j), foundation_dof(j + 1), st.coupling.stiffness);
      StampLink(into(ct), foundation_dof(j), foundation_dof(j + 1), st.coupling.damping);
    }
  }
  mass_.resize(num_dofs_, num_dofs_);
  damping_.resize(num_dofs_, num_dofs_);
  stiffness_.resize(num_dofs_, num_dofs_);
  mass_.setFromTriplets(mt.begin(), mt.end());
  damping_.setFromTriplets(ct.begin(), ct.end());
  stiffness_.setFromTriplets(kt.begin(), kt.end());
}

RailPoint TrackModel::Locate(double x) const {
  const double l = params_.support.sleeper_spacing / params_.elements_per_bay;
  RAILVIB_DEMAND(x >= -1e-9 && x <= length() + 1e-9, "rail position outside the track model");
  int e = static_cast<int>(std::floor(x / l));
  e = std::clamp(e, 0, num_rail_nodes_ - 2);
  const double xi = std::clamp((x - e * l) / l, 0.0, 1.0);
  RailPoint p;
  p.dofs[0] = rail_dof_[e];
  p.dofs[1] = rail_dof_[e] + 1;
  p.dofs[2] = rail_dof_[e + 1];
  p.dofs[3] = rail_dof_[e + 1] + 1;
  p.weights = HermiteShape(xi, l);
  return p;
}

double TrackModel::BallastStiffness(int j) const { return RailSeatSupport(params_, scale_[j]).ballast().stiffness; }
double TrackModel::BallastDamping(int j) const { return RailSeatSupport(params_, scale_[j]).ballast().damping; }

}  // namespace railvib::track
