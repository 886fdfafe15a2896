#include "railvib/core/split_banded_lu.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <sstream>
#include <thread>

#include "railvib/core/error.hpp"

namespace railvib {

namespace {

/// Busy-wait polls before sleeping: a half solve takes about 100 us, the hand-over a few,
/// and the Newmark step around the solves some tens of us. Spinning through that avoids a
/// sleep/wake round trip per hand-over, whose system calls cost more than the solve on a
/// virtual machine (measured on `verify`: 2.5 s of system time at 4000 polls, 0.4 s at
/// 200000, and 12 % less wall time); past the polls the waiter sleeps, so a loaded
/// machine's other core stays usable.
constexpr int kSpinPolls = 200000;

/// A counter one thread posts and the other waits on: spinning first, then sleeping on a
/// condition variable. (Not std::atomic::wait/notify_one, as before: one `verify` hung
/// with both threads asleep in it. GCC 12's notify_one skips the wake when it reads no
/// waiter count, and that read may pass our release store of the value (a store-load
/// reordering) while the waiter reads the old value and sleeps.) The poster takes the
/// mutex between its store and its notify, so a waiter that found the old value under
/// the mutex is already waiting when the notify comes.
struct Signal {
  std::atomic<unsigned> value{0};
  std::mutex mutex;
  std::condition_variable cv;

  void Post(unsigned v) {
    value.store(v, std::memory_order_release);
    { const std::lock_guard<std::mutex> lock(mutex); }
    cv.notify_one();
  }
  /// Waits until value != old; returns the new value.
  unsigned WaitChange(unsigned old) {
    for (int i = 0; i < kSpinPolls; ++i) {
      const unsigned v = value.load(std::memory_order_acquire);
      if (v != old) return v;
    }
    std::unique_lock<std::mutex> lock(mutex);
    unsigned v;
    cv.wait(lock, [&] { return (v = value.load(std::memory_order_acquire)) != old; });
    return v;
  }
  /// Waits until value == target (value only grows towards it).
  void WaitFor(unsigned target) {
    unsigned v = value.load(std::memory_order_acquire);
    while (v != target) v = WaitChange(v);
  }
};

}  // namespace

/// The helper thread: on an odd job number it runs the bottom half's forward sweep, on
/// an even one its backward sweep, then posts the job number to `done`.
struct SplitBandedLU::Worker {
  Signal go;
  Signal done;
  const SplitBandedLU* lu = nullptr;  // set with each job (the solver may have moved)
  double* x = nullptr;
  double* c_bottom = nullptr;
  bool stop = false;
  std::thread thread;

  Worker() : thread([this] { Run(); }) {}
  ~Worker() {
    stop = true;
    go.Post(go.value.load(std::memory_order_relaxed) + 1);
    thread.join();
  }
  void Run() {
    unsigned seen = 0;
    for (;;) {
      seen = go.WaitChange(seen);
      if (stop) return;
      if (seen % 2 == 1)
        lu->ForwardBottom(x, c_bottom);
      else
        lu->BackwardBottom(x);
      done.Post(seen);
    }
  }
};

SplitBandedLU::SplitBandedLU() = default;
SplitBandedLU::~SplitBandedLU() = default;
SplitBandedLU::SplitBandedLU(SplitBandedLU&&) noexcept = default;
SplitBandedLU& SplitBandedLU::operator=(SplitBandedLU&&) noexcept = default;

SplitBandedLU::SplitBandedLU(int n, int half_bandwidth, int num_threads)
    : n_(n), bw_(half_bandwidth),
      data_(static_cast<std::size_t>(n) * static_cast<std::size_t>(2 * half_bandwidth + 1), 0.0) {
  RAILVIB_DEMAND(n >= 0 && half_bandwidth >= 0, "SplitBandedLU: size and half-bandwidth must be >= 0");
  if (n >= kMinSplitSize && bw_ >= 1 && n >= 4 * bw_ + 4) {
    s_ = bw_;
    m_ = (n - s_) / 2;
  } else {
    s_ = 0;
    m_ = n;
  }
  if (num_threads >= 2 && s_ > 0) {
    worker_ = std::make_unique<Worker>();
    worker_mutex_ = std::make_unique<std::mutex>();
  }
}

bool SplitBandedLU::parallel() const { return worker_ != nullptr; }

void SplitBandedLU::CheckPivot(int k, double scale) const {
  const double mag = std::abs(data_[Index(k, k)]);
  if (!(mag > kPivotTolerance * scale) || !std::isfinite(mag)) {
    std::ostringstream s;
    s << "banded LU: pivot " << mag << " at row " << k << " is negligible against the largest diagonal "
      << scale << " (matrix singular or nearly so: a free rigid-body motion, or a bad frequency or time step)";
    throw NumericalError(s.str());
  }
}

void SplitBandedLU::Factorize() {
  double scale = 0.0;
  for (int i = 0; i < n_; ++i) scale = std::max(scale, std::abs(At(i, i)));
  if (s_ > 0) inv_diag_.assign(static_cast<std::size_t>(n_), 0.0);
  // Top block, top-down (rows up to m + s - 1 receive updates).
  for (int k = 0; k < m_; ++k) {
    CheckPivot(k, scale);
    const double inv = 1.0 / At(k, k);
    if (s_ > 0) inv_diag_[static_cast<std::size_t>(k)] = inv;
    const int last = std::min(n_ - 1, k + bw_);
    for (int i = k + 1; i <= last; ++i) {
      double& lik = Ref(i, k);
      if (lik == 0.0) continue;
      lik *= inv;
      const double l = lik;
      for (int j = k + 1; j <= last; ++j) Ref(i, j) -= l * At(k, j);
    }
  }
  if (s_ == 0) return;
  // Bottom block, bottom-up (rows down to m receive updates).
  for (int k = n_ - 1; k >= m_ + s_; --k) {
    CheckPivot(k, scale);
    const double inv = 1.0 / At(k, k);
    inv_diag_[static_cast<std::size_t>(k)] = inv;
    const int first = std::max(m_, k - bw_);
    for (int i = k - 1; i >= first; --i) {
      double& uik = Ref(i, k);
      if (uik == 0.0) continue;
      uik *= inv;
      const double u = uik;
      for (int j = first; j < k; ++j) Ref(i, j) -= u * At(k, j);
    }
  }
  // The separator's Schur complement, dense within the band.
  const int end = m_ + s_;
  for (int k = m_; k < end; ++k) {
    CheckPivot(k, scale);
    const double inv = 1.0 / At(k, k);
    for (int i = k + 1; i < end; ++i) {
      double& lik = Ref(i, k);
      lik *= inv;
      const double l = lik;
      for (int j = k + 1; j < end; ++j) Ref(i, j) -= l * At(k, j);
    }
  }
}

namespace {

// sum_{t < len} a[t] x[t] in four interleaved partial sums (the file comment of the
// header, "Speed of a split solve").
inline double Dot4(const double* a, const double* x, int len) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  int t = 0;
  for (; t + 4 <= len; t += 4) {
    s0 += a[t] * x[t];
    s1 += a[t + 1] * x[t + 1];
    s2 += a[t + 2] * x[t + 2];
    s3 += a[t + 3] * x[t + 3];
  }
  for (; t < len; ++t) s0 += a[t] * x[t];
  return (s0 + s1) + (s2 + s3);
}

}  // namespace

void SplitBandedLU::ForwardTop(double* x, double* c_top) const {
  const int w = 2 * bw_ + 1;
  if (s_ == 0) {  // unsplit: BasicBandedLU's order exactly
    for (int i = 0; i < m_; ++i) {
      const double* row = &data_[static_cast<std::size_t>(i) * w];
      double sum = x[i];
      for (int j = std::max(0, i - bw_); j < i; ++j) sum -= row[j - i + bw_] * x[j];
      x[i] = sum;
    }
    return;
  }
  for (int i = 1; i < m_; ++i) {  // terms j = j0 .. i-1, the newest (j = i-1) last
    const double* row = &data_[static_cast<std::size_t>(i) * w];
    const int j0 = std::max(0, i - bw_);
    x[i] = (x[i] - Dot4(row + (j0 - i + bw_), x + j0, i - 1 - j0)) - row[bw_ - 1] * x[i - 1];
  }
  for (int i = m_; i < m_ + s_; ++i) {
    const double* row = &data_[static_cast<std::size_t>(i) * w];
    double c = 0.0;
    for (int j = std::max(0, i - bw_); j < m_; ++j) c += row[j - i + bw_] * x[j];
    c_top[i - m_] = c;
  }
}

void SplitBandedLU::ForwardBottom(double* x, double* c_bottom) const {
  const int w = 2 * bw_ + 1;
  const int first = m_ + s_;
  for (int k = n_ - 2; k >= first; --k) {  // terms j = k+1 .. jmax, the newest (j = k+1) last
    const double* row = &data_[static_cast<std::size_t>(k) * w];
    const int jmax = std::min(n_ - 1, k + bw_);
    x[k] = (x[k] - Dot4(row + bw_ + 2, x + k + 2, jmax - k - 1)) - row[bw_ + 1] * x[k + 1];
  }
  for (int i = m_; i < first; ++i) {
    const double* row = &data_[static_cast<std::size_t>(i) * w];
    double c = 0.0;
    const int jmax = std::min(n_ - 1, i + bw_);
    for (int j = first; j <= jmax; ++j) c += row[j - i + bw_] * x[j];
    c_bottom[i - m_] = c;
  }
}

void SplitBandedLU::SolveSeparator(double* x, const double* c_top, const double* c_bottom) const {
  const int end = m_ + s_;
  for (int i = m_; i < end; ++i) {  // unit lower
    double r = x[i] - c_top[i - m_] - c_bottom[i - m_];
    for (int j = m_; j < i; ++j) r -= At(i, j) * x[j];
    x[i] = r;
  }
  for (int i = end - 1; i >= m_; --i) {  // upper
    double r = x[i];
    for (int j = i + 1; j < end; ++j) r -= At(i, j) * x[j];
    x[i] = r / At(i, i);
  }
}

void SplitBandedLU::BackwardTop(double* x) const {
  const int w = 2 * bw_ + 1;
  if (s_ == 0) {  // unsplit: BasicBandedLU's order exactly
    for (int i = m_ - 1; i >= 0; --i) {
      const double* row = &data_[static_cast<std::size_t>(i) * w];
      double sum = x[i];
      const int jmax = std::min(n_ - 1, i + bw_);
      for (int j = i + 1; j <= jmax; ++j) sum -= row[j - i + bw_] * x[j];
      x[i] = sum / row[bw_];
    }
    return;
  }
  // Split: m_ < n_ - 1, so every top row has its term j = i+1 (the newest, last).
  for (int i = m_ - 1; i >= 0; --i) {
    const double* row = &data_[static_cast<std::size_t>(i) * w];
    const int jmax = std::min(n_ - 1, i + bw_);
    const double sum = (x[i] - Dot4(row + bw_ + 2, x + i + 2, jmax - i - 1)) - row[bw_ + 1] * x[i + 1];
    x[i] = sum * inv_diag_[static_cast<std::size_t>(i)];
  }
}

void SplitBandedLU::BackwardBottom(double* x) const {
  const int w = 2 * bw_ + 1;
  for (int k = m_ + s_; k < n_; ++k) {  // terms j = j0 .. k-1, the newest (j = k-1) last
    const double* row = &data_[static_cast<std::size_t>(k) * w];
    const int j0 = std::max(m_, k - bw_);
    const double sum = (x[k] - Dot4(row + (j0 - k + bw_), x + j0, k - 1 - j0)) - row[bw_ - 1] * x[k - 1];
    x[k] = sum * inv_diag_[static_cast<std::size_t>(k)];
  }
}

void SplitBandedLU::Solve(double* b) const {
  // The separator rows' sums: on the stack for the usual half-bandwidths.
  constexpr int kStackSums = 64;
  double stack_sums[2 * kStackSums];
  std::vector<double> heap_sums;
  double* c_top = stack_sums;
  if (s_ > kStackSums) {
    heap_sums.resize(static_cast<std::size_t>(2 * s_));
    c_top = heap_sums.data();
  }
  double* c_bottom = c_top + s_;
  std::unique_lock<std::mutex> lock;
  if (worker_) lock = std::unique_lock<std::mutex>(*worker_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    ForwardTop(b, c_top);
    ForwardBottom(b, c_bottom);
    SolveSeparator(b, c_top, c_bottom);
    BackwardTop(b);
    BackwardBottom(b);
    return;
  }
  Worker& w = *worker_;
  const unsigned job = w.go.value.load(std::memory_order_relaxed);
  w.lu = this;
  w.x = b;
  w.c_bottom = c_bottom;
  w.go.Post(job + 1);
  ForwardTop(b, c_top);
  w.done.WaitFor(job + 1);
  SolveSeparator(b, c_top, c_bottom);
  w.go.Post(job + 2);
  BackwardTop(b);
  w.done.WaitFor(job + 2);
}

}  // namespace railvib
