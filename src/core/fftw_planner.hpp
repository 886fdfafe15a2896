// FFTW's planner is not thread-safe: every plan creation in railvib (the r2c/c2r
// plans of core/fft.cpp and the complex plans of core/complex_fft.cpp) holds this
// one mutex, so planning from concurrent threads (screening receivers, Green's
// tables, parallel verification runs) never overlaps. Executing a plan on new
// arrays is thread-safe and needs no lock.
#pragma once

#include <mutex>

namespace railvib::fft::internal {

inline std::mutex& FftwPlannerMutex() {
  static std::mutex m;
  return m;
}

}  // namespace railvib::fft::internal
