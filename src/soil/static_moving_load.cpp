// Boussinesq's field of a moving static load; see static_moving_load.hpp.
#include "railvib/soil/static_moving_load.hpp"

#include <cmath>
#include <numbers>

#include "bessel.hpp"

namespace railvib::soil {

StaticMovingLoad::StaticMovingLoad(const SoilParams& soil)
    : c0_((1.0 - soil.half_space.poisson_ratio) / (2.0 * std::numbers::pi * ShearModulus(soil.half_space))) {}

Complex StaticMovingLoad::DisplacementSpectrum(double speed, double y, double omega) const {
  const double x = std::abs(omega) * y / speed;
  double ek0, xek1;
  internal::ScaledBesselK0K1(x, ek0, xek1);
  return {2.0 * c0_ / speed * ek0 * std::exp(-x), 0.0};
}

double StaticMovingLoad::Velocity(double speed, double y, double t) const {
  const double x = speed * t;
  const double r2 = x * x + y * y;
  return -c0_ * speed * x / (r2 * std::sqrt(r2));
}

}  // namespace railvib::soil
