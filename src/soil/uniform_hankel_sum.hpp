// Sums S(r_i) = sum_j c_j J0(k_j r_i) at many uniformly spaced distances r_i = r0 + i dr
// (internal header): the Hankel sums of the Green's table build
// (GreensFunction::EvaluateUniform; docs/ground-transfer.md, "Speed").
//
// J0 is the one of bessel.hpp: the power series for x = k r < 12, Hankel's expansion
// truncated after the x^-9 term for x >= 12. For the expansion,
//   J0(x) = sqrt(2/(pi x)) (1/2) [e^{i(x - pi/4)} sum_m beta_m x^-m + c.c. of the factors],
//   beta_m = p_m (m even), i q_m (m odd), P0 = sum p_m x^-m, Q0 = sum q_m x^-m,
// so on a block of rows [r_a, r_b] the nodes with k_j r_a >= 12 contribute
//   r^-1/2 sum_m r^-m [e^{-i pi/4} beta_m F_m^+(r) + e^{+i pi/4} conj(beta_m) F_m^-(r)] sqrt(2/pi)/2,
//   F_m^+-(r) = sum_j c_j k_j^{-1/2-m} e^{+-i k_j r}:
// exponential sums at non-uniform k_j and uniform r, i.e. type-1 non-uniform discrete
// Fourier transforms, which are evaluated by Gaussian gridding (Greengard & Lee 2004,
// "Accelerating the nonuniform fast Fourier transform", SIAM Review 46(3): oversampling
// 2, kSpread grid points each side, one FFT per term for both signs, the grids of Re c_j
// and Im c_j combined so that the transform's output is the term) in O(N log N + M kSpread)
// instead of O(N M) for N rows and M nodes. Terms m whose contribution is below
// kTermFloor of the leading one for every node of the block are skipped. The remaining
// nodes (k_j r_a < 12), and blocks too small for the transform to pay, are summed
// directly (the series, or the expansion with phasors recurred along r).
//
// Accuracy: the transform's error is below 5e-9 of sum_j |c_j| min(1, (k_j r)^-1/2) (the
// scale of the summed terms; measured 1.6e-9; kSpread in the .cpp), far below the quadrature tolerance of the Green's function
// (1e-6 of its scale); tested against the direct sum (test_greens_function.cpp).
#pragma once

#include <cstddef>
#include <span>

#include "railvib/core/types.hpp"

namespace railvib::soil::internal {

/// out[i - first] += sum_j c[j] J0(k[j] r_i), r_i = r0 + i dr, for rows i = first ..
/// first + out.size() - 1. k[j] > 0, nodes in any order (the series/expansion switch is
/// decided per node). @param fast false: every row summed directly (the reference the
/// transform is tested against).
void UniformHankelSum(std::span<const double> k, std::span<const Complex> c, double r0, double dr,
                      std::size_t first, std::span<Complex> out, bool fast = true);

}  // namespace railvib::soil::internal
