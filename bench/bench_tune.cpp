// Suspension-tuning and sensitivity benchmarks (Google Benchmark), Thalys at
// Mevergnies:
//  - BM_Tune: the default `railvib tune` (k1, d1, k2, d2 against the 8-80 Hz band
//    maximum, 100 and 150 km/h, 10 and 20 m, seeds 1, 2, 3), including the site/speed
//    caches of a fresh Screening object; issue 13 target < 5 s wall on this machine
//    (measure the whole process too: `time railvib tune`, medians of 5).
//  - BM_Sensitivity: `railvib sensitivity` for the 9 vehicle parameters x 2 speeds x
//    2 distances x 3 seeds, every indicator, on a Screening whose site/speed caches
//    are warm (what the elasticities themselves cost); issue 13 target < 2 s.
//  - BM_SensitivityFresh: the same including the cache fill (the whole command).
//  - one screening re-evaluation after changing only k1, d1, k2, d2 (one speed, two
//    distances, one seed, warm caches), and one objective evaluation (two speeds x
//    three seeds plus the modes).
//
//   build/bench/bench_tune --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "railvib/core/units.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/optimisation/sensitivity.hpp"
#include "railvib/optimisation/vehicle_tuning.hpp"

using namespace railvib;
namespace opt = railvib::optimisation;

namespace {

opt::TuningSetup Setup() {
  opt::TuningSetup s;
  using SP = opt::SuspensionParameter;
  s.parameters = {SP::kPrimaryStiffness, SP::kPrimaryDamping, SP::kSecondaryStiffness, SP::kSecondaryDamping};
  s.speeds = {units::KmhToMps(100.0), units::KmhToMps(150.0)};
  s.distances = {10.0, 20.0};
  s.seeds = {1, 2, 3};
  s.constraints = opt::DefaultRideConstraints(opt::VehicleClass::kPassenger);
  return s;
}

// Changes only the four suspension values, differently at every call.
vehicle::VehicleParams Perturbed(const vehicle::VehicleParams& base, int i) {
  const double f = 1.0 + 0.01 * (i % 7 + 1);
  std::vector<double> p{base.bogie_types[0].primary_stiffness * f, base.bogie_types[0].primary_damping / f,
                        base.bogie_types[0].secondary_stiffness * f, base.bogie_types[0].secondary_damping / f};
  return opt::ApplySuspensionParameters(base, Setup().parameters, opt::BogieScope::kAll, p);
}

void BM_Tune(benchmark::State& state) {
  const auto vehicle = io::LoadVehicle("thalys");
  const auto site = io::LoadSite("mevergnies");
  int evaluations = 0, iterations = 0;
  double change_db = 0.0;
  bool ok = false;
  for (auto _ : state) {
    const screening::Screening screen(site);  // fresh caches: part of a tune run
    const screening::TrackReceptance track(site.track);
    const auto res = opt::TuneSuspension(screen, track, vehicle, Setup());
    evaluations = res.num_objective_evaluations;
    iterations = res.optimiser.num_iterations;
    change_db = res.significance.mean;
    ok = res.converged && res.constraints_met;
    benchmark::DoNotOptimize(res.optimiser.final_cost);
  }
  state.counters["objective_evaluations"] = evaluations;
  state.counters["lm_iterations"] = iterations;
  state.counters["change_db"] = change_db;
  state.counters["converged_and_constraints_met"] = ok ? 1 : 0;
}
BENCHMARK(BM_Tune)->Unit(benchmark::kSecond)->Iterations(1);

opt::SensitivitySetup SensitivitySetup() {
  opt::SensitivitySetup s;
  s.speeds = {units::KmhToMps(100.0), units::KmhToMps(150.0)};
  s.distances = {10.0, 20.0};
  s.seeds = {1, 2, 3};
  return s;  // every parameter of every bogie type (Thalys: one type, 9 parameters), every indicator
}

void BM_Sensitivity(benchmark::State& state) {
  const auto vehicle = io::LoadVehicle("thalys");
  const screening::Screening screen(io::LoadSite("mevergnies"));
  auto warm = SensitivitySetup();
  warm.seeds = {1};
  warm.all_vehicle_parameters = false;
  warm.vehicle_parameters = {{0, opt::SuspensionParameter::kPrimaryStiffness}};
  opt::ComputeSensitivities(screen, vehicle, warm);  // fill the site/speed caches
  int runs = 0;
  std::size_t entries = 0;
  for (auto _ : state) {
    const auto r = opt::ComputeSensitivities(screen, vehicle, SensitivitySetup());
    runs = r.num_screening_runs;
    entries = r.entries.size();
    benchmark::DoNotOptimize(r.entries.data());
  }
  state.counters["screening_runs"] = runs;
  state.counters["elasticities"] = static_cast<double>(entries);
}
BENCHMARK(BM_Sensitivity)->Unit(benchmark::kSecond)->Iterations(1);

void BM_SensitivityFresh(benchmark::State& state) {
  const auto vehicle = io::LoadVehicle("thalys");
  const auto site = io::LoadSite("mevergnies");
  for (auto _ : state) {
    const screening::Screening screen(site);  // fresh caches: part of a `railvib sensitivity` run
    const auto r = opt::ComputeSensitivities(screen, vehicle, SensitivitySetup());
    benchmark::DoNotOptimize(r.entries.data());
  }
}
BENCHMARK(BM_SensitivityFresh)->Unit(benchmark::kSecond)->Iterations(1);

void BM_ScreeningReevaluation(benchmark::State& state) {
  const auto vehicle = io::LoadVehicle("thalys");
  const screening::Screening screen(io::LoadSite("mevergnies"));
  screening::ScreeningCase c;
  c.speed = units::KmhToMps(150.0);
  c.distances = {10.0, 20.0};
  c.track_spectra = false;
  screen.Run(vehicle, c);  // fill the site/speed caches
  int i = 0;
  for (auto _ : state) {
    const auto res = screen.Run(Perturbed(vehicle, i++), c);
    benchmark::DoNotOptimize(res.receivers[0].indicators.ppv);
  }
}
BENCHMARK(BM_ScreeningReevaluation)->Unit(benchmark::kMillisecond);

void BM_ObjectiveEvaluation(benchmark::State& state) {
  const auto vehicle = io::LoadVehicle("thalys");
  const auto site = io::LoadSite("mevergnies");
  const screening::Screening screen(site);
  const screening::TrackReceptance track(site.track);
  const opt::SuspensionObjective objective(screen, track, vehicle, Setup());  // fills the caches
  std::vector<double> r;
  int i = 0;
  for (auto _ : state) {
    auto p = objective.start();
    for (auto& x : p) x *= 1.0 + 0.01 * (i % 7 + 1);
    ++i;
    objective.Residuals(p, r);
    benchmark::DoNotOptimize(r.data());
  }
}
BENCHMARK(BM_ObjectiveEvaluation)->Unit(benchmark::kMillisecond);

}  // namespace

// main: bench/main.cpp (the program's store of reusable tables, then the benchmarks).
