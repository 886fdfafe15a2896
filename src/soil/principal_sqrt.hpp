// The principal square root of x + i y for y >= 0, written out (std::sqrt's scaled hypot
// and branch handling cost as much as the rest of a pole's term or a kernel's layer): Re
// >= 0 and Im >= 0, +i|.| on the negative real axis. Shared by the split's poles
// (greens_split.cpp) and the layered kernel's vertical wavenumbers (layered_kernel.hpp).
#pragma once

#include <cmath>

#include "railvib/core/types.hpp"

namespace railvib::soil::internal {

/// @pre y >= 0.
inline Complex PrincipalSqrtUpper(double x, double y) {
  const double m = std::sqrt(x * x + y * y);
  if (x >= 0.0) {
    const double re = std::sqrt(0.5 * (m + x));
    return {re, re > 0.0 ? 0.5 * y / re : 0.0};
  }
  const double im = std::sqrt(0.5 * (m - x));
  return {0.5 * y / im, im};
}

}  // namespace railvib::soil::internal
