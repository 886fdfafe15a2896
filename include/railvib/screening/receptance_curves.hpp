// Frequency response curves of one bogie on the track ([Kouroussis2015]
// Figs. 5-6) and of the track alone: for a unit vertical force on the front
// wheelset of the coupled vehicle/track system, the front wheel's displacement
// (the wheel receptance including the track, Fig. 6) and the car body and bogie
// displacements (Fig. 5); and the rail's point receptance above a sleeper and
// at midspan (no vehicle). Displacements positive downward, [m/N].
#pragma once

#include <vector>

#include "railvib/core/types.hpp"
#include "railvib/screening/coupled_bogie.hpp"

namespace railvib::screening {

struct ReceptanceCurves {
  std::vector<double> freq;  ///< [Hz]
  CVec wheel;                ///< z_w1 / F_1, vehicle and track coupled
  CVec car_body;             ///< z_c / F_1
  CVec bogie;                ///< z_b / F_1
  CVec track_above_sleeper;  ///< rail point receptance above a sleeper
  CVec track_midspan;        ///< rail point receptance at midspan
};

/// @pre the coupled bogie's front wheel sits at midspan of `track`'s centre bay,
/// and `sleeper_x` is a sleeper near it.
ReceptanceCurves ComputeReceptanceCurves(const CoupledBogie& coupled, const TrackReceptance& track,
                                         double sleeper_x, const std::vector<double>& freq);

}  // namespace railvib::screening
