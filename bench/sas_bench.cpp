// One control-law sample of the SAS, fed the trim measurements with a small offset.
#include <benchmark/benchmark.h>

#include "bench_common.hpp"
#include "controllers/sas.hpp"

namespace {

using namespace wtsim;

void BM_SasStep(benchmark::State& state) {
  const auto& T = bench::trimmed();
  controllers::TrimSchedule ref;
  ref.points.push_back({bench::kTrimWind_mps, T.tr.surfaces, T.tr.euler(1)});
  models::Measurements m;
  m.rate_B = Eigen::Vector3d(0.01, -0.02, 0.005);
  m.phi = T.tr.euler(0);
  m.theta = T.tr.euler(1) + 0.01;
  m.psi = T.tr.euler(2);
  m.p_T = T.tr.x.segment<3>(models::sx::p) + Eigen::Vector3d(0, 0.01, -0.02);
  controllers::LawState s = T.sc.law->initial_state();
  const double dt = T.sc.computer.period_s;
  for (auto _ : state) {
    Eigen::Vector3d cmd = T.sc.law->step(ref, s, m, bench::kTrimWind_mps, dt);
    benchmark::DoNotOptimize(cmd.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_SasStep);

}  // namespace

BENCHMARK_MAIN();
