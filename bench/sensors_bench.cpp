// One SensorSuite::sample per IMU variant of the default config, at the trim truth.
// Registered at start-up, one benchmark per variant name: BM_SensorSuiteSample/<imu>.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <limits>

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

// Each iteration is one sample at the suite's next event tick (SensorSuite::sample, as the engine
// takes them between control samples), so every chain does its work at its own rate and phase:
// sampling, noise, filters, holds. (SensorSuite::update at a control sample leaves a chain that
// holds between its events alone, so timing update() would time mostly nothing.)
void BM_SensorSuiteSample(benchmark::State& state, const std::string& imu) {
  const auto& T = bench::trimmed();
  const models::SuiteParams& p = T.sc.imus.at(imu);
  models::SensorSuite suite(p, T.sc.clock, 1);
  models::SensorTruth truth = trim_truth(T);
  suite.initialise(truth);
  Tick k = -1;
  long samples = 0;
  for (auto _ : state) {
    k = suite.next_event(k);
    if (k == std::numeric_limits<Tick>::max()) k = 0;  // no sampled stage: tick 0 again
    truth.t_s = T.sc.clock.seconds(k);
    suite.sample(k, truth);
    ++samples;
    benchmark::DoNotOptimize(&suite.read());
    benchmark::ClobberMemory();
  }
  // Samples per simulated second: what one second of a run costs is this times the time above.
  if (k > 0) state.counters["samples_per_s"] = static_cast<double>(samples) / T.sc.clock.seconds(k);
}

}  // namespace

int main(int argc, char** argv) {
  for (const auto& [name, params] : bench::trimmed().sc.imus)
    benchmark::RegisterBenchmark(("BM_SensorSuiteSample/" + name).c_str(), BM_SensorSuiteSample, name);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
