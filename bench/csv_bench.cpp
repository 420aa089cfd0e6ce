// Output costs: one time-history row through CsvWriter into a string sink, one number through
// io::format_number, and SHA-256 of 1 MB.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/sha256.hpp"
#include "sim/simulation.hpp"

namespace {

using namespace wtsim;

// Numbers with the spread of digits a real row has (angles, forces, flags).
std::vector<double> sample_row(std::size_t n) {
  std::vector<double> r(n);
  for (std::size_t i = 0; i < n; ++i) r[i] = std::sin(1.0 + 0.37 * static_cast<double>(i)) * std::pow(10.0, static_cast<double>(i % 5) - 2);
  return r;
}

void BM_CsvRow(benchmark::State& state) {
  const std::size_t width = sim::time_history_columns(bench::trimmed().sc).size();
  const std::vector<double> row = sample_row(width);
  std::string sink;
  sink.reserve(1 << 20);
  io::CsvWriter csv(sink);
  csv.row(row);  // the first row sets the width and sizes the line buffer
  for (auto _ : state) {
    if (sink.size() > (1u << 20) - 1024) sink.clear();  // keep the sink in cache, no reallocation
    csv.row(row);
    benchmark::ClobberMemory();
  }
  state.counters["columns"] = static_cast<double>(width);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(width));
}
BENCHMARK(BM_CsvRow);

void BM_FormatNumber(benchmark::State& state) {
  double v = -1.2345678901234567e-3;
  for (auto _ : state) {
    std::string s = io::format_number(v);
    benchmark::DoNotOptimize(s.data());
    v += 1.0e-7;
  }
}
BENCHMARK(BM_FormatNumber);

void BM_FormatNumberTo(benchmark::State& state) {
  double v = -1.2345678901234567e-3;
  char buf[io::kMaxNumberChars];
  for (auto _ : state) {
    char* end = io::format_number_to(buf, v);
    benchmark::DoNotOptimize(end);
    v += 1.0e-7;
  }
}
BENCHMARK(BM_FormatNumberTo);

void BM_Sha256_1MB(benchmark::State& state) {
  const std::string data(1 << 20, 'x');
  for (auto _ : state) {
    io::Sha256 h;
    h.update(data);
    auto d = h.digest();
    benchmark::DoNotOptimize(d.data());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(data.size()));
  state.SetLabel("libnettle");  // nettle picks the SHA extensions itself when the CPU has them
}
BENCHMARK(BM_Sha256_1MB)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
