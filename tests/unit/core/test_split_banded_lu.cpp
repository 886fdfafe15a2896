// Tests of core/split_banded_lu.hpp: the split (two-way) banded LU against a dense LU,
// its serial and two-thread solves bit for bit (also when called from several threads
// at once), small systems exactly as BasicBandedLU, and a singular matrix refused.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <thread>
#include <vector>

#include <Eigen/Dense>

#include "railvib/core/banded_solver.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/split_banded_lu.hpp"
#include "railvib/core/types.hpp"

using railvib::Mat;
using railvib::RealBandedLU;
using railvib::SplitBandedLU;
using railvib::Vec;

namespace {

/// A symmetric, diagonally dominant band matrix like the Newmark effective stiffness
/// (off-diagonals of both signs, fixed seed).
Mat RandomBand(int n, int bw, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Mat a = Mat::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j <= std::min(n - 1, i + bw); ++j) a(i, j) = a(j, i) = u(rng);
  for (int i = 0; i < n; ++i) a(i, i) = 2.0 * bw + 1.0 + u(rng);
  return a;
}

template <class Lu>
void Fill(Lu& lu, const Mat& a, int bw) {
  const int n = static_cast<int>(a.rows());
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - bw); j <= std::min(n - 1, i + bw); ++j) lu.Add(i, j, a(i, j));
  lu.Factorize();
}

Vec RandomVector(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec v(n);
  for (int i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}

bool BitEqual(const Vec& a, const Vec& b) {
  return a.size() == b.size() && std::equal(a.data(), a.data() + a.size(), b.data());
}

// Diagonally dominant (condition number about 3): a backward-stable solve agrees with
// the dense one to a few hundred round-offs of the solution's largest entry [-].
constexpr double kRoundOffTolerance = 1e-13;

}  // namespace

TEST_CASE("SplitBandedLU solves a large band system like a dense LU", "[core][banded]") {
  for (const int bw : {1, 4, 10}) {
    const int n = 1201;
    const Mat a = RandomBand(n, bw, 7u + static_cast<unsigned>(bw));
    SplitBandedLU lu(n, bw, 1);
    Fill(lu, a, bw);
    // Split into two halves of (n - bw) / 2 rows around a separator of bw rows.
    CHECK(lu.separator_size() == bw);
    CHECK(lu.top_size() == (n - bw) / 2);
    const Vec b = RandomVector(n, 11u);
    const Vec x_ref = a.partialPivLu().solve(b);
    Vec x = b;
    lu.Solve(x);
    INFO("half-bandwidth " << bw);
    CHECK((x - x_ref).lpNorm<Eigen::Infinity>() <= kRoundOffTolerance * x_ref.lpNorm<Eigen::Infinity>());
  }
}

TEST_CASE("SplitBandedLU: two threads give the serial solve bit for bit, also under concurrent callers",
          "[core][banded]") {
  const int n = 2000, bw = 10;
  const Mat a = RandomBand(n, bw, 3u);
  SplitBandedLU serial(n, bw, 1), parallel(n, bw, 2);
  Fill(serial, a, bw);
  Fill(parallel, a, bw);
  REQUIRE_FALSE(serial.parallel());
  REQUIRE(parallel.parallel());
  constexpr int kRightHandSides = 8;
  std::vector<Vec> expected;
  for (int r = 0; r < kRightHandSides; ++r) {
    Vec x = RandomVector(n, 100u + static_cast<unsigned>(r));
    serial.Solve(x);
    expected.push_back(x);
  }
  // Many solves in a row on the helper thread (the hand-over is reused each time).
  for (int repeat = 0; repeat < 50; ++repeat) {
    const int r = repeat % kRightHandSides;
    Vec x = RandomVector(n, 100u + static_cast<unsigned>(r));
    parallel.Solve(x);
    REQUIRE(BitEqual(x, expected[r]));
  }
  // Several threads at once: one uses the helper, the others solve serially.
  std::vector<Vec> got(kRightHandSides);
  std::vector<std::thread> pool;
  for (int r = 0; r < kRightHandSides; ++r)
    pool.emplace_back([&, r] {
      Vec x = RandomVector(n, 100u + static_cast<unsigned>(r));
      for (int k = 0; k < 5; ++k) {
        Vec y = x;
        parallel.Solve(y);
        got[r] = y;
      }
    });
  for (auto& t : pool) t.join();
  for (int r = 0; r < kRightHandSides; ++r) CHECK(BitEqual(got[r], expected[r]));
  // A moved solver keeps working (the helper thread follows it).
  SplitBandedLU moved = std::move(parallel);
  Vec x = RandomVector(n, 100u);
  moved.Solve(x);
  CHECK(BitEqual(x, expected[0]));
}

TEST_CASE("SplitBandedLU: the hand-over never loses a wake-up, spinning or asleep", "[core][banded][threads]") {
  // Solves with pauses between them of none (the helper still spinning), 50 us and 2 ms
  // (the helper asleep on its condition variable): each hand-over's wake-up must arrive.
  // A lost one leaves both threads asleep for good (seen in `verify` with
  // std::atomic::wait); the watchdog turns that into a failure instead of a hung test.
  constexpr auto kWatchdog = std::chrono::seconds(120);  // the loop takes about 1 s
  const int n = 2000, bw = 10;
  const Mat a = RandomBand(n, bw, 5u);
  SplitBandedLU serial(n, bw, 1), parallel(n, bw, 2);
  Fill(serial, a, bw);
  Fill(parallel, a, bw);
  Vec expected = RandomVector(n, 7u);
  serial.Solve(expected);
  std::atomic<bool> finished{false};
  std::thread watchdog([&] {
    const auto end = std::chrono::steady_clock::now() + kWatchdog;
    while (!finished.load() && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!finished.load()) {
      std::fprintf(stderr, "SplitBandedLU hand-over: no progress for 120 s (a lost wake-up)\n");
      std::abort();
    }
  });
  bool all_equal = true;
  for (int k = 0; k < 1500; ++k) {
    Vec x = RandomVector(n, 7u);
    parallel.Solve(x);
    all_equal = all_equal && BitEqual(x, expected);
    if (k % 3 == 1) std::this_thread::sleep_for(std::chrono::microseconds(50));
    if (k % 10 == 9) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  finished.store(true);
  watchdog.join();
  CHECK(all_equal);
}

TEST_CASE("SplitBandedLU below its split size is BasicBandedLU exactly", "[core][banded]") {
  const int n = SplitBandedLU::kMinSplitSize - 1, bw = 6;
  const Mat a = RandomBand(n, bw, 5u);
  SplitBandedLU split(n, bw, 2);
  RealBandedLU plain(n, bw);
  Fill(split, a, bw);
  Fill(plain, a, bw);
  CHECK(split.separator_size() == 0);
  CHECK_FALSE(split.parallel());
  Vec x = RandomVector(n, 9u), y = x;
  split.Solve(x);
  plain.Solve(y);
  CHECK(BitEqual(x, y));
}

TEST_CASE("SplitBandedLU refuses a singular matrix in either half and in the separator", "[core][banded]") {
  const int n = 1000, bw = 3;
  const Mat a = RandomBand(n, bw, 1u);
  for (const int row : {10, 500, 900}) {  // top block, separator (m = 498), bottom block
    Mat s = a;
    s.row(row).setZero();
    s.col(row).setZero();
    SplitBandedLU lu(n, bw, 1);
    INFO("zero row " << row);
    CHECK_THROWS_AS(Fill(lu, s, bw), railvib::NumericalError);
  }
}
