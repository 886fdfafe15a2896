#include "railvib/core/complex_fft.hpp"

#include <fftw3.h>

#include <map>
#include <mutex>
#include <utility>

#include "fftw_planner.hpp"
#include "railvib/core/error.hpp"

namespace railvib::fft {
namespace {

fftw_plan PlanFor(std::size_t n, Direction d) {
  static std::map<std::pair<std::size_t, int>, fftw_plan> plans;
  std::lock_guard<std::mutex> lock(internal::FftwPlannerMutex());  // the map and FFTW's planner
  const auto key = std::make_pair(n, static_cast<int>(d));
  auto it = plans.find(key);
  if (it != plans.end()) return it->second;
  // Plan on scratch arrays (FFTW_ESTIMATE does not touch them); execution uses
  // fftw_execute_dft on the caller's (aligned) arrays.
  fftw_complex* scratch = fftw_alloc_complex(n);
  fftw_plan p = fftw_plan_dft_1d(static_cast<int>(n), scratch, scratch,
                                 d == Direction::kForward ? FFTW_FORWARD : FFTW_BACKWARD,
                                 FFTW_ESTIMATE | FFTW_UNALIGNED);
  fftw_free(scratch);
  if (!p) throw InternalError("FFTW could not plan a complex DFT of size " + std::to_string(n));
  plans.emplace(key, p);
  return p;
}

}  // namespace

void ComplexDft(Complex* data, std::size_t n, Direction direction) {
  if (n == 0) return;
  fftw_plan p = PlanFor(n, direction);
  auto* io = reinterpret_cast<fftw_complex*>(data);
  fftw_execute_dft(p, io, io);
}

}  // namespace railvib::fft
