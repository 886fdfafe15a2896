// Speed targets of the foundation and screening issues (medians over repetitions):
//   modes and receptance (500 frequencies): < 0.2 s each;
//   screen, one vehicle, one speed, four distances, full excitation:
//     < 20 ms cached in the object, < 1 s for a new object (transfers from the disk cache), < 3 s cold;
//   re-evaluation after changing only k1, d1, k2, d2: < 5 ms.
// Run: ./build/bench/bench_screening --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "railvib/io/preset_loader.hpp"
#include "railvib/screening/coupled_bogie.hpp"
#include "railvib/screening/receptance_curves.hpp"
#include "railvib/screening/screening.hpp"

using namespace railvib;

namespace {
const io::SiteParams& Site() {
  static const io::SiteParams s = io::LoadSite("mevergnies");
  return s;
}
const io::VehicleParams& Thalys() {
  static const io::VehicleParams v = io::LoadVehicle("thalys");
  return v;
}
screening::ScreeningCase Case() {
  screening::ScreeningCase c;
  c.speed = 150.0 / 3.6;
  c.distances = {5.0, 10.0, 20.0, 40.0};
  c.excitation = screening::Excitation::kFull;
  return c;
}
}  // namespace

// `railvib modes`: track model, coupled eigen-analysis.
static void BM_Modes(benchmark::State& state) {
  for (auto _ : state) {
    const screening::TrackReceptance track(Site().track);
    const auto& b = Thalys().bogies.front();
    const vehicle::BogieModel bogie(vehicle::TypeOf(Thalys(), b), b.axle_spacing);
    const screening::CoupledBogie c(bogie, vehicle::HertzCoefficient(Thalys().contact, bogie.params()), &track,
                                    track.centre() + 0.3);
    benchmark::DoNotOptimize(c.Modes());
  }
}
BENCHMARK(BM_Modes)->Unit(benchmark::kMillisecond);

// `railvib receptance` with 500 frequencies.
static void BM_Receptance500(benchmark::State& state) {
  std::vector<double> f;
  for (int i = 0; i < 500; ++i) f.push_back(0.2 * i);
  for (auto _ : state) {
    const screening::TrackReceptance track(Site().track);
    const auto& b = Thalys().bogies.front();
    const vehicle::BogieModel bogie(vehicle::TypeOf(Thalys(), b), b.axle_spacing);
    const screening::CoupledBogie c(bogie, vehicle::HertzCoefficient(Thalys().contact, bogie.params()), &track,
                                    track.centre() + 0.3);
    benchmark::DoNotOptimize(screening::ComputeReceptanceCurves(c, track, track.centre(), f));
  }
}
BENCHMARK(BM_Receptance500)->Unit(benchmark::kMillisecond);

// A new Screening object: the soil table and the track and receiver transfers come from
// the disk cache after the first iteration in this environment (what a new process, a
// `screen` or a Python what-if, does).
static void BM_ScreenColdTransfers(benchmark::State& state) {
  for (auto _ : state) {
    const screening::Screening s(Site());
    benchmark::DoNotOptimize(s.Run(Thalys(), Case()));
  }
}
BENCHMARK(BM_ScreenColdTransfers)->Unit(benchmark::kMillisecond)->Iterations(3);

// Warm screening: site/speed/distance transfers cached, full outputs.
static void BM_ScreenCached(benchmark::State& state) {
  const screening::Screening s(Site());
  s.Run(Thalys(), Case());
  for (auto _ : state) benchmark::DoNotOptimize(s.Run(Thalys(), Case()));
}
BENCHMARK(BM_ScreenCached)->Unit(benchmark::kMillisecond);

// Tuning inner loop: new k1, d1, k2, d2, no track spectra.
static void BM_ScreenRetune(benchmark::State& state) {
  const screening::Screening s(Site());
  screening::ScreeningCase c = Case();
  c.track_spectra = false;
  s.Run(Thalys(), c);
  io::VehicleParams v = Thalys();
  double scale = 1.0;
  for (auto _ : state) {
    scale = scale > 1.5 ? 0.7 : scale * 1.01;
    auto& t = v.bogie_types[0];
    t.primary_stiffness = 2.09e6 * scale;
    t.primary_damping = 40e3 / scale;
    t.secondary_stiffness = 2.45e6 * scale;
    t.secondary_damping = 40e3 * scale;
    benchmark::DoNotOptimize(s.Run(v, c));
  }
}
BENCHMARK(BM_ScreenRetune)->Unit(benchmark::kMillisecond);

// main: bench/main.cpp (the program's store of reusable tables, then the benchmarks).
