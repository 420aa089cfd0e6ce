// One evaluation of the plant right-hand side at the default config's trim state (35 m/s).
#include <benchmark/benchmark.h>

#include "bench_common.hpp"
#include "models/plant.hpp"

namespace {

using namespace wtsim;

void BM_PlantDerivatives(benchmark::State& state) {
  const auto& T = bench::trimmed();
  models::PlantState xdot;
  for (auto _ : state) {
    models::plant_derivatives(T.sc.plant, 1.0, T.tr.x.data(), T.u, xdot.data());
    benchmark::DoNotOptimize(xdot.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PlantDerivatives);

// With the outputs the engine asks for at every event (sensor truth, log row).
void BM_PlantDerivativesWithOutputs(benchmark::State& state) {
  const auto& T = bench::trimmed();
  models::PlantState xdot;
  models::PlantOutputs out;
  for (auto _ : state) {
    models::plant_derivatives(T.sc.plant, 1.0, T.tr.x.data(), T.u, xdot.data(), &out);
    benchmark::DoNotOptimize(xdot.data());
    benchmark::DoNotOptimize(&out);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PlantDerivativesWithOutputs);

}  // namespace

BENCHMARK_MAIN();
