// A parallel loop on std::threads for independent work items (frequency bins,
// receivers): items are handed out one at a time from an atomic counter, so
// uneven items balance; the calling thread works too; the first exception stops
// the handing out and is rethrown on the calling thread after every thread joined.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace railvib {

/// Calls body(i) for i = 0 .. n-1 on up to num_threads threads (the caller's
/// included); body must be safe to call concurrently for different i.
template <class F>
void ParallelFor(int n, int num_threads, F&& body) {
  const int nt = std::max(1, std::min(num_threads, n));
  if (nt == 1) {
    for (int i = 0; i < n; ++i) body(i);
    return;
  }
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    try {
      for (int i = next++; i < n; i = next++) body(i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = n;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < nt; ++t) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace railvib
