// Soil Green's function benchmarks (Google Benchmark): the cold table build for the
// Mevergnies soil ([Kouroussis2015] Table 4: E = 129 MPa, rho = 1600 kg/m^3, nu = 0.3,
// viscous beta = 4e-4 s) over 0.5-150 m and 0-100 Hz at df = 0.05 Hz (target < 2 s on
// 2 cores), its load from the disk cache (target < 20 ms), and the screening's hot call
// (G at ~300 sleeper distances for one frequency); and one frequency's row of the layered
// test site's remainder table (the layered cold run's inner loop).
//
//   build-soil/bench/bench_soil --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <vector>

#include "railvib/io/directory_store.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/soil/greens_function.hpp"
#include "railvib/soil/greens_table.hpp"

using namespace railvib;
using namespace railvib::soil;

namespace {

SoilParams Mevergnies() {
  SoilParams s;
  s.damping_model = "viscous";
  s.half_space.young_modulus = 129e6;
  s.half_space.density = 1600.0;
  s.half_space.poisson_ratio = 0.3;
  s.half_space.viscous_damping = 4e-4;
  return s;
}

GreensGridSpec ScreeningGrid() {
  GreensGridSpec g;
  g.df = 0.05;
  g.num_freqs = 2001;  // 0 .. 100 Hz
  g.r_min = 0.5;
  g.r_max = 150.0;
  return g;
}

std::string BenchCacheDir() {
  return (std::filesystem::temp_directory_path() / "railvib_bench_soil_cache").string();
}

void BM_GreensTableCold(benchmark::State& state) {
  GreensTableSettings o;
  o.use_disk_cache = false;
  o.num_threads = static_cast<unsigned>(state.range(0));
  std::size_t samples = 0;
  for (auto _ : state) {
    const GreensTable t(Mevergnies(), ScreeningGrid(), {}, o);
    samples = t.num_samples();
    benchmark::DoNotOptimize(samples);
  }
  state.counters["samples"] = static_cast<double>(samples);
}
BENCHMARK(BM_GreensTableCold)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

void BM_GreensTableDiskCache(benchmark::State& state) {
  GreensTableSettings o;
  o.store = std::make_shared<const railvib::io::DirectoryStore>(BenchCacheDir());
  { const GreensTable warm(Mevergnies(), ScreeningGrid(), {}, o); }  // make sure the file exists
  for (auto _ : state) {
    const GreensTable t(Mevergnies(), ScreeningGrid(), {}, o);
    if (t.source() != GreensTableSource::kDiskCache) state.SkipWithError("table was not loaded from disk");
    benchmark::DoNotOptimize(t.num_samples());
  }
}
BENCHMARK(BM_GreensTableDiskCache)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GreensTableLookup(benchmark::State& state) {
  GreensTableSettings o;
  o.store = std::make_shared<const railvib::io::DirectoryStore>(BenchCacheDir());
  const GreensTable t(Mevergnies(), ScreeningGrid(), {}, o);
  std::vector<double> r;
  for (int i = 0; i < 300; ++i) r.push_back(3.0 + 0.6 * i * 0.8);  // ~300 sleepers
  std::vector<Complex> out(r.size());
  std::size_t k = 0;
  for (auto _ : state) {
    t.Evaluate(k, r, out);
    benchmark::DoNotOptimize(out.data());
    k = (k + 7) % t.num_freqs();
  }
  state.SetItemsProcessed(static_cast<long long>(state.iterations() * r.size()));
}
BENCHMARK(BM_GreensTableLookup)->Unit(benchmark::kMicrosecond);

// One row of the layered site's remainder table at the top frequency, 100 Hz: its 3000
// distances (0.5-250 m at the table's step, c_R / (12 f) since kLayeredMethodVersion 6;
// c_R / (24 f) before) by the Hankel sums of
// EvaluateUniform (the transform of uniform_hankel_sum.hpp), the inner loop of the
// layered cold run's table. The remainder interpolant of the frequency is rebuilt each
// time (EvaluateUniform drops it), as in a table build.
void BM_LayeredRemainderRow(benchmark::State& state) {
  const GreensFunction g(io::LoadSite("mevergnies_layered").soil);
  const double f = static_cast<double>(state.range(0));
  const double dr = 98.0 / f / 12.0;
  std::vector<Complex> out(static_cast<std::size_t>(250.0 / dr));
  for (auto _ : state) {
    g.EvaluateUniform(2.0 * 3.141592653589793 * f, 0.5, dr, out, GreensPart::kRemainder);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["rows"] = static_cast<double>(out.size());
}
BENCHMARK(BM_LayeredRemainderRow)->Arg(25)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace

// main: bench/main.cpp (the program's store of reusable tables, then the benchmarks).
