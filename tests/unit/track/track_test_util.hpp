// The track the track tests share.
#pragma once

#include "railvib/track/track_params.hpp"

namespace railvib::track::test {

/// The Mevergnies track ([Kouroussis2015], as the track presets give it), N_n elements per bay.
inline TrackParams MevergniesTrack(int elements_per_bay = 4) {
  TrackParams p;
  p.rail = {210e9, 3055e-8, 7850.0, 76.9e-4};
  p.support = {0.6, 120e6, 4e3, 150.0, 47e6, 72e3};
  p.foundation = {380.0, 72e6, 680e3, 160e6, -155e3};
  p.elements_per_bay = elements_per_bay;
  return p;
}

}  // namespace railvib::track::test
