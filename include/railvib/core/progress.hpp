// Progress of long computations, reported through an optional callback (the library does
// no I/O: the CLI draws the bar, cli_common.hpp ProgressBar).
#pragma once

#include <cstddef>
#include <functional>
#include <mutex>

namespace railvib {

/// Called with the fraction done, in [0, 1].
using ProgressFn = std::function<void(double)>;

/// Counts the finished items of a loop that may run on several threads, and reports
/// from + (to - from) done/total through `report` (when set), one call at a time.
class ProgressCounter {
 public:
  ProgressCounter(const ProgressFn& report, std::size_t total, double from = 0.0, double to = 1.0)
      : report_(report), total_(total), from_(from), to_(to) {}

  /// One more item finished.
  void Done() {
    if (!report_ || total_ == 0) return;
    std::lock_guard lock(mutex_);
    ++done_;
    report_(from_ + (to_ - from_) * static_cast<double>(done_) / static_cast<double>(total_));
  }

 private:
  const ProgressFn& report_;
  std::size_t total_;
  double from_, to_;
  std::size_t done_ = 0;
  std::mutex mutex_;
};

/// Marks one item of a ProgressCounter done when it goes out of scope, on every path out
/// of a loop body (early returns and exceptions included):
/// `const ProgressTick tick{counter};` at the top of the body.
class ProgressTick {
 public:
  explicit ProgressTick(ProgressCounter& counter) : counter_(counter) {}
  ~ProgressTick() { counter_.Done(); }
  ProgressTick(const ProgressTick&) = delete;
  ProgressTick& operator=(const ProgressTick&) = delete;

 private:
  ProgressCounter& counter_;
};

}  // namespace railvib
