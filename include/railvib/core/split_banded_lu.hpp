// Banded LU without pivoting, split at a separator so that one solve runs on two
// threads: the time domain's Newmark effective stiffness A = K + 2C/dt + 4M/dt^2 of
// the FE track (thousands of DOFs, half-bandwidth about 10), solved twice per time
// step (timedomain/newmark.hpp), which is where the verification spends most of its
// time.
//
// Method (a "twisted" or two-way Gaussian elimination). The unknowns are split into a
// top block T = [0, m), a separator S = [m, m + s) with s = b (the half-bandwidth) and a
// bottom block B = [m + s, n). With |i - j| <= b, T and B do not couple directly:
//   A = [A_TT  A_TS  0   ]
//       [A_ST  A_SS  A_SB]
//       [0     A_BS  A_BB].
// T is eliminated top-down (A_TT = L_T U_T, the usual banded LU), B bottom-up (A_BB =
// U_B L_B, U_B unit upper). The two eliminations touch disjoint entries except A_SS,
// which receives two additive Schur updates, so they commute; what is left of A_SS is
// the Schur complement
//   S = A_SS - A_ST A_TT^{-1} A_TS - A_SB A_BB^{-1} A_BS,
// factorised densely (s x s, within the band). A solve is
//   1. y_T = L_T^{-1} b_T  and  y_B = U_B^{-1} b_B, with the separator rows' sums
//      c_T = L_ST y_T and c_B = U_SB y_B                                (independent)
//   2. x_S = S^{-1} (b_S - c_T - c_B)                                   (s x s)
//   3. x_T = U_T^{-1} (y_T - U_TS x_S)  and  x_B = L_B^{-1} (y_B - L_BS x_S)  (independent)
// so steps 1 and 3 each run as two halves in parallel: about twice as fast on two
// cores, with the same flop count as one banded LU solve.
//
// Every operation and its order are fixed by the split alone, not by the threads: a
// solve on one thread and on two give bit-identical results. Against a single
// top-down banded LU (core/banded_solver.hpp) the results differ only by round-off
// (another elimination order). Small systems (n < kMinSplitSize) are not split: then
// the factorisation and the solve are exactly BasicBandedLU's.
//
// Speed of a split solve. A row's substitution x_i -= sum_j a_ij x_j over the b terms of
// the band is a chain of b dependent subtractions if summed in order (the adder's latency,
// b x 4 cycles, per row); the block solves instead sum the b - 1 terms that do not involve
// the row just solved in four interleaved partial sums (independent of the previous row,
// so they overlap with it), subtract the newest term last, and multiply by the stored
// reciprocal of the pivot rather than divide. About twice as fast (bench_verify); the
// results differ from the in-order sums by round-off.
//
// Pivots: as BasicBandedLU (no pivoting; safe for the symmetric positive definite
// effective stiffness); a pivot below kPivotTolerance times the largest |diagonal| is a
// NumericalError.
#pragma once

#include <memory>
#include <mutex>
#include <vector>

namespace railvib {

class SplitBandedLU {
 public:
  /// Smallest admissible |pivot| relative to the largest |diagonal entry| [-]
  /// (BasicBandedLU's).
  static constexpr double kPivotTolerance = 1e-13;
  /// Systems smaller than this many rows are not split (the thread hand-over would cost
  /// more than the half solve saves) [-].
  static constexpr int kMinSplitSize = 512;

  SplitBandedLU();
  /// @param n size; @param half_bandwidth sub/super-diagonals kept;
  /// @param num_threads 1 (serial) or 2 (a helper thread takes the bottom half).
  SplitBandedLU(int n, int half_bandwidth, int num_threads);
  ~SplitBandedLU();
  SplitBandedLU(SplitBandedLU&&) noexcept;
  SplitBandedLU& operator=(SplitBandedLU&&) noexcept;
  SplitBandedLU(const SplitBandedLU&) = delete;
  SplitBandedLU& operator=(const SplitBandedLU&) = delete;

  int size() const { return n_; }
  int half_bandwidth() const { return bw_; }
  /// Rows of the top block and of the separator (m and s of the file comment).
  int top_size() const { return m_; }
  int separator_size() const { return s_; }
  /// Whether solves use the helper thread.
  bool parallel() const;

  /// Adds v to entry (i, j). @pre |i - j| <= half_bandwidth, before Factorize().
  void Add(int i, int j, double v) { data_[Index(i, j)] += v; }
  double At(int i, int j) const { return data_[Index(i, j)]; }

  /// In-place factorisation. @throws NumericalError on a vanishing pivot.
  void Factorize();
  /// Solves A x = b in place (b becomes x). @pre Factorize() was called. Safe to call
  /// from several threads at once: one of them at a time uses the helper thread, the
  /// others solve serially (bit-identical results).
  void Solve(double* b) const;
  template <class V>
  void Solve(V& b) const {
    Solve(b.data());
  }

 private:
  struct Worker;
  std::size_t Index(int i, int j) const {
    return static_cast<std::size_t>(i) * static_cast<std::size_t>(2 * bw_ + 1) +
           static_cast<std::size_t>(j - i + bw_);
  }
  double& Ref(int i, int j) { return data_[Index(i, j)]; }
  // The solve's phases (file comment); c_top/c_bottom: the separator rows' sums.
  void ForwardTop(double* x, double* c_top) const;
  void ForwardBottom(double* x, double* c_bottom) const;
  void SolveSeparator(double* x, const double* c_top, const double* c_bottom) const;
  void BackwardTop(double* x) const;
  void BackwardBottom(double* x) const;
  void CheckPivot(int k, double scale) const;

  int n_ = 0;
  int bw_ = 0;
  int m_ = 0;  ///< top block [0, m)
  int s_ = 0;  ///< separator [m, m + s); bottom block [m + s, n)
  std::vector<double> data_;
  std::vector<double> inv_diag_;  ///< 1 / U(k, k) of the top and bottom blocks (split systems)
  std::unique_ptr<Worker> worker_;
  std::unique_ptr<std::mutex> worker_mutex_;
};

}  // namespace railvib
