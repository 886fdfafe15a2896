// Speed of the verification path (issue 5 targets), as `railvib verify` runs it
// (comparison/verification.hpp): the screening of the case (with a fresh Screening
// object, its Green's function table from the disk cache after the first
// repetition), the whole train passing over the default 300 m flexible section at
// Mevergnies with the site's unevenness, and the ground response at four receivers
// (5, 10, 20, 40 m).
//   Thalys at 150 km/h: target < 60 s;  Eurostar at 150 km/h: target < 120 s.
// One iteration per repetition, three repetitions: read the median.
//
//   build/bench/bench_verify --benchmark_filter=Thalys
#include <benchmark/benchmark.h>

#include "railvib/core/units.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/comparison/verification.hpp"

using namespace railvib;

namespace {
void RunVerification(benchmark::State& state, const char* vehicle_name, double speed_kmh) {
  const auto site = io::LoadSite("mevergnies");
  const auto vehicle = io::LoadVehicle(vehicle_name);
  comparison::VerificationCase c;
  c.speed = units::KmhToMps(speed_kmh);
  c.distances = {5.0, 10.0, 20.0, 40.0};
  double steps = 0.0, td_seconds = 0.0;
  for (auto _ : state) {
    const screening::Screening screen(site);
    const auto v = comparison::RunVerification(screen, vehicle, c);
    benchmark::DoNotOptimize(v.receivers.front().ppv_ratio);
    steps = static_cast<double>(v.run.num_steps);
    td_seconds = v.run.wall_time;
  }
  state.counters["steps"] = steps;
  state.counters["time_domain_s"] = td_seconds;
}
}  // namespace

static void BM_VerifyThalys150(benchmark::State& state) { RunVerification(state, "thalys", 150.0); }
static void BM_VerifyEurostar150(benchmark::State& state) { RunVerification(state, "eurostar", 150.0); }

BENCHMARK(BM_VerifyThalys150)->Unit(benchmark::kSecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK(BM_VerifyEurostar150)->Unit(benchmark::kSecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);

// main: bench/main.cpp (the program's store of reusable tables, then the benchmarks).
