// The bare-physics reference (issue 8): classical fixed-step RK4 of the plant right-hand side
// from the trim state, 10 s at the sensor rate (5 ms), constant inputs, no events, no output.
// The full simulator's cost per simulated second is compared with this.
#include <benchmark/benchmark.h>

#include "bench_common.hpp"
#include "models/plant.hpp"
#include "sim/rk4.hpp"

namespace {

using namespace wtsim;
using models::PlantState;

constexpr double kDuration_s = 10.0;
constexpr double kStep_s = 0.005;

/// n steps of the engine's RK4 (sim/rk4.hpp), the quaternion renormalised after each; returns
/// the rhs evaluations.
long rk4(const models::PlantParams& P, const models::PlantInputs& u, PlantState& x, double h, long n) {
  double work[5 * models::sx::kSize];
  double t = 0;
  for (long i = 0; i < n; ++i) {
    sim::rk4_step(models::sx::kSize, h, x.data(), work, [&](double c, const double* xs, double* k) {
      models::plant_derivatives(P, t + c * h, xs, u, k);
    });
    x.segment<4>(models::sx::q).normalize();
    t += h;
  }
  return 4 * n;
}

void BM_Rk4_10s_5ms(benchmark::State& state) {
  const auto& T = bench::trimmed();
  // A small pitch-rate disturbance so the integration does real work instead of sitting at trim.
  PlantState x0 = T.tr.x;
  x0(models::sx::w + 1) = 0.05;
  const long n = static_cast<long>(kDuration_s / kStep_s + 0.5);
  long evals = 0;
  for (auto _ : state) {
    PlantState x = x0;
    evals = rk4(T.sc.plant, T.u, x, kStep_s, n);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["rhs_evals"] = static_cast<double>(evals);
  state.counters["sim_s"] = kDuration_s;
  state.counters["rtf"] = benchmark::Counter(kDuration_s, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Rk4_10s_5ms)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
