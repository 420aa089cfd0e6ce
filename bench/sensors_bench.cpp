// One SensorSuite::update step per IMU variant of the default config, at the trim truth.
// Registered at start-up, one benchmark per variant name: BM_SensorSuiteUpdate/<imu>.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "bench_common.hpp"
#include "models/plant.hpp"
#include "models/sensors/suite.hpp"

namespace {

using namespace wtsim;

models::SensorTruth trim_truth(const bench::Trimmed& T) {
  models::PlantState xdot;
  models::PlantOutputs o;
  models::plant_derivatives(T.sc.plant, 0.0, T.tr.x.data(), T.u, xdot.data(), &o);
  models::SensorTruth tr;
  tr.w_B = T.tr.x.segment<3>(models::sx::w);
  tr.w_dot_B = o.w_dot_B;
  tr.f_cm_B = o.specific_force_B;
  tr.R_TB = o.R_TB;
  tr.euler = models::euler_321(o.R_TB);
  tr.p_T = T.tr.x.segment<3>(models::sx::p);
  return tr;
}

// Each iteration is one update at the next event tick of the suite's fastest chain, so every
// stage that acts at that rate does its work (sampling, noise, filters, holds).
void BM_SensorSuiteUpdate(benchmark::State& state, const std::string& imu) {
  const auto& T = bench::trimmed();
  const models::SuiteParams& p = T.sc.imus.at(imu);
  models::SensorSuite suite(p, T.sc.clock, 1);
  models::SensorTruth truth = trim_truth(T);
  suite.initialise(truth);
  Tick step = 0;
  for (const auto& [period, phase] : suite.event_periods())
    if (period > 0) step = step == 0 ? period : std::min(step, period);
  if (step == 0) step = 1000;  // no periodic stage: one update per ms
  Tick k = 0;
  for (auto _ : state) {
    k += step;
    truth.t_s = T.sc.clock.seconds(k);
    suite.update(k, truth);
    benchmark::DoNotOptimize(&suite.read());
    benchmark::ClobberMemory();
  }
  state.counters["update_period_ms"] = T.sc.clock.seconds(step) * 1e3;
}

}  // namespace

int main(int argc, char** argv) {
  for (const auto& [name, params] : bench::trimmed().sc.imus)
    benchmark::RegisterBenchmark(("BM_SensorSuiteUpdate/" + name).c_str(), BM_SensorSuiteUpdate, name);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
