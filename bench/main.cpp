// The main of every benchmark executable (bench/CMakeLists.txt): the benchmarks' tables
// are the programs', in the cache directory ($RAILVIB_CACHE_DIR, ...; io/directory_store.hpp),
// then Google Benchmark's runner.
#include <benchmark/benchmark.h>

#include "railvib/io/directory_store.hpp"

int main(int argc, char** argv) {
  railvib::io::InstallDefaultStore();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
