#include "sim/batch.hpp"
#include "models/common/units.hpp"

#include <fnmatch.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <limits>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>
#include <nlohmann/json.hpp>

#include "models/common/random.hpp"
#include "sim/io/csv.hpp"
#include "sim/interrupt.hpp"
#include "sim/io/files.hpp"
#include "sim/io/text.hpp"
#include "sim/run_dir.hpp"
#include "sim/thread_pool.hpp"
#include "models/sensors/suite.hpp"
#include "wtsim/version.hpp"

namespace wtsim::sim {

namespace {

/// Writes the time history, in the file's units, to a CSV file.
class CsvRows final : public RowSink {
 public:
  explicit CsvRows(io::AtomicFile& f) : csv_(f) {}
  void begin(const std::vector<std::string>& columns) override { csv_.header(columns); }
  void row(const double* v, std::size_t n) override { csv_.row(v, n); }

 private:
  io::CsvWriter csv_;
};

/// Keeps, in SI units, what the metrics read: the test axis, and the true rates, attitude,
/// surfaces and commands of the settled-window metrics (sim/metrics.hpp).
class TraceRows final : public SiRowSink {
 public:
  TraceRows(const TestAxis& axis, RunTrace& trace) : axis_(axis), trace_(trace) {}
  std::vector<std::size_t> begin(const RecordLayout& layout) override {
    const Col cols[kN] = {Col::t,  Col::sas_on, axis_.rate, axis_.meas, axis_.surface, Col::p,      Col::q,
                          Col::r,  Col::phi,    Col::theta, Col::de,    Col::da,       Col::dr,     Col::de_cmd,
                          Col::da_cmd, Col::dr_cmd, Col::psi, Col::phi_meas, Col::theta_meas, Col::psi_meas};
    for (std::size_t k = 0; k < kN; ++k) at_[k] = layout.index(cols[k]);
    return {at_, at_ + kN};
  }
  void row(const double* si, std::size_t) override {
    TraceSample s{si[at_[0]], si[at_[2]], si[at_[3]], si[at_[4]]};
    for (int k = 0; k < 3; ++k) {
      s.pqr[k] = si[at_[5 + k]];
      s.defl[k] = si[at_[10 + k]];
      s.cmd[k] = si[at_[13 + k]];
    }
    s.phi = si[at_[8]];
    s.theta = si[at_[9]];
    s.sas_on = si[at_[1]] != 0 ? 1 : 0;
    s.att_err = std::max({std::fabs(si[at_[17]] - s.phi), std::fabs(si[at_[18]] - s.theta),
                          std::fabs(models::sensors::wrap_angle(si[at_[19]] - si[at_[16]]))});
    trace_.push(s);
  }

 private:
  static constexpr std::size_t kN = 20;
  TestAxis axis_;
  RunTrace& trace_;
  std::size_t at_[kN] = {};
};

/// `seeded`: the batch flies several global seeds, so the file name carries this run's.
void execute(const Scenario& sc, const std::string& dir, bool history, bool seeded, BatchRun& r) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string name =
      seeded ? run_dir::run_file(r.cs->id, r.imu, r.global_seed) : run_dir::run_file(r.cs->id, r.imu);
  std::string sha;
  r.result = fly(sc, *r.cs, sc.imus.at(r.imu), r.seed, history ? dir + "/" + name : "", r.trace, &sha);
  if (!sha.empty()) r.files[name] = sha;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Cell for a metric that may be absent (−1): empty text.
void metric_cell(io::CsvWriter& csv, double v, double scale) {
  if (v < 0) csv.cell(std::string_view(""));
  else csv.cell(v * scale);
}

/// The transient and settled-window metrics (docs/analysis.md "Metrics"), empty where absent.
void settled_cells(io::CsvWriter& csv, const RunMetrics& m) {
  const double deg = units::kDegPerRad;
  const SettledMetrics& s = m.settled;
  metric_cell(csv, m.peak_transient, deg);
  metric_cell(csv, s.q_off_rms, deg);
  metric_cell(csv, s.start_s, 1.0);
  for (double v : {s.q_rms, s.theta_rms, s.p_rms, s.r_rms, s.phi_rms}) metric_cell(csv, v, deg);
  for (int k : {0, 1, 2}) metric_cell(csv, s.surf_rate_rms[k], deg);  // elevator, aileron, rudder
  for (int k : {0, 1, 2}) metric_cell(csv, s.cmd_levels[k], 1.0);
  for (int k : {0, 1, 2}) metric_cell(csv, s.cmd_step_on[k], deg);
  metric_cell(csv, s.limit_cycle_q, deg);
}

std::string summary_csv(const std::vector<BatchRun>& runs) {
  std::string out;
  io::CsvWriter csv(out);
  csv.header(summary_columns());
  for (const auto& r : runs) {
    summary_cells(csv, r);
    csv.end_row();
  }
  return out;
}

}  // namespace

const std::vector<std::string>& summary_columns() {
  static const std::vector<std::string> kColumns = {
      "case", "imu", "seed", "surface", "input", "amplitude_deg", "pulse_width_s", "wind_mps",
      "wind_end_mps", "status", "peak_p_deg_s", "peak_q_deg_s", "peak_r_deg_s", "max_offset_m",
      "max_attitude_deg", "slack_samples", "guard_reengaged", "reengage_s", "sim_s", "osc_index_deg_s",
      "time_to_peak_s", "rate_rms_error_deg_s", "surface_rate_rms_deg_s", "diff_vs_ideal_deg_s",
      "meas_step_deg_s", "peak_transient_deg_s", "q_off_rms_deg_s", "settled_start_s", "q_settled_rms_deg_s",
      "theta_settled_rms_deg", "p_settled_rms_deg_s", "r_settled_rms_deg_s", "phi_settled_rms_deg",
      "de_rate_settled_rms_deg_s", "da_rate_settled_rms_deg_s", "dr_rate_settled_rms_deg_s",
      "de_cmd_levels_settled", "da_cmd_levels_settled", "dr_cmd_levels_settled", "de_cmd_step_on_deg",
      "da_cmd_step_on_deg", "dr_cmd_step_on_deg", "limit_cycle_q_deg_s", "attitude_error_rms_deg",
      "attitude_error_peak_deg", "attitude_error_settled_rms_deg", "attitude_error_input_rms_deg", "message"};
  return kColumns;
}

void summary_cells(io::CsvWriter& csv, const BatchRun& r) {
  const CaseSpec& c = *r.cs;
  const RunSummary& s = r.result.summary;
  csv.cell(c.id).cell(r.imu).cell(r.global_seed).cell(to_string(c.surface)).cell(c.input)
      .cell((c.signal ? c.signal->amplitude_rad() : 0.0) * units::kDegPerRad)
      .cell(c.signal ? c.signal->pulse_width_s() : 0.0).cell(c.wind_mps).cell(c.wind_end_mps)
      .cell(to_string(r.result.status))
      .cell(s.peak_p * units::kDegPerRad).cell(s.peak_q * units::kDegPerRad).cell(s.peak_r * units::kDegPerRad)
      .cell(s.max_offset_m).cell(s.max_attitude * units::kDegPerRad)
      .cell(static_cast<long>(s.slack_samples)).cell(s.guard_reengaged ? 1L : 0L)
      .cell(s.reengage_s).cell(r.result.sim_s);
  const RunMetrics& m = r.metrics;
  metric_cell(csv, m.osc_index, units::kDegPerRad);
  metric_cell(csv, m.time_to_peak_s, 1.0);
  csv.cell(m.rate_rms_error * units::kDegPerRad).cell(m.surface_rate_rms * units::kDegPerRad);
  metric_cell(csv, m.diff_vs_ideal, units::kDegPerRad);
  csv.cell(m.meas_step * units::kDegPerRad);
  settled_cells(csv, m);
  csv.cell(m.att_err_rms * units::kDegPerRad).cell(m.att_err_peak * units::kDegPerRad);
  metric_cell(csv, m.att_err_settled_rms, units::kDegPerRad);
  metric_cell(csv, m.att_err_input_rms, units::kDegPerRad);
  csv.cell(r.result.message);
}

TestAxis test_axis(const CaseSpec& c) {
  if (c.surface == models::kAileron) return {Col::p, Col::p_meas, Col::da};
  if (c.surface == models::kRudder) return {Col::r, Col::r_meas, Col::dr};
  return {Col::q, Col::q_meas, Col::de};
}

RunResult fly(const Scenario& sc, const CaseSpec& c, const models::SuiteParams& imu, std::uint64_t seed,
              const std::string& path, RunTrace& trace, std::string* sha256) {
  trace = RunTrace{};
  trace.dt_s = 1.0 / sc.run.log_rate_hz;
  if (c.signal) trace.input_start_s = c.input_start_s;
  trace.off_on_case = !c.signal && c.sas_off_s && c.sas_on_s;
  RunResult res;
  try {
    std::optional<io::AtomicFile> file;
    // Run files: atomic under their final names; the summary and manifest are also made durable.
    if (!path.empty()) file.emplace(path, io::AtomicFile::Durability::atomic);
    std::optional<CsvRows> csv;
    if (file) csv.emplace(*file);
    TraceRows metrics(test_axis(c), trace);
    res = simulate(sc, c, imu, seed, csv ? &*csv : nullptr, &metrics);
    // The record up to a failure is still worth keeping: it shows what went wrong.
    if (file) {
      const std::string h = file->commit();
      if (sha256) *sha256 = h;
    }
  } catch (const Interrupted&) {
    throw;  // the file's temporary is gone with it; the batch stops
  } catch (const std::exception& e) {  // I/O failure: the run's status says so
    res.status = RunStatus::error;
    res.message = e.what();
  }
  return res;
}

bool glob_match(const std::string& p, const std::string& s) {
  // fnmatch(3) with only '*' and '?' special: '[' and '\\' are escaped so they match themselves,
  // and no FNM_PATHNAME/FNM_PERIOD, so '*' also matches '/' and a leading '.'.
  std::string pat;
  pat.reserve(p.size());
  for (const char ch : p) {
    if (ch == '[' || ch == '\\') pat.push_back('\\');
    pat.push_back(ch);
  }
  return ::fnmatch(pat.c_str(), s.c_str(), 0) == 0;
}

std::uint64_t case_seed(std::uint64_t global, const std::string& id) { return derive_seed(global, "case/" + id); }

std::vector<std::pair<const CaseSpec*, std::string>> select_runs(const Scenario& sc, const BatchOptions& o) {
  std::vector<std::string> imus = o.imus.empty() ? sc.run.imus : o.imus;
  if (imus.size() == 1 && imus[0] == "all") {  // --imu all: every variant the config defines
    imus.clear();
    for (const auto& [k, v] : sc.imus) imus.push_back(k);
  }
  for (const auto& n : imus)
    if (!sc.imus.count(n)) {
      std::string known;
      for (const auto& [k, v] : sc.imus) known += (known.empty() ? "" : ", ") + k;
      throw std::invalid_argument("--imu: unknown sensor variant \"" + n + "\" (known: " + known + ")");
    }
  std::vector<const CaseSpec*> cases;
  for (const auto& p : o.case_patterns) {
    bool any = false;
    for (const auto& c : sc.cases) any = any || glob_match(p, c.id);
    if (!any) {
      std::string ids;
      for (const auto& c : sc.cases) ids += (ids.empty() ? "" : ", ") + c.id;
      throw std::invalid_argument("--cases: expected ids or globs matching the config's cases (" + ids +
                                  "), found \"" + p + "\" which matches none");
    }
  }
  for (const auto& c : sc.cases) {
    bool sel = o.case_patterns.empty();
    for (const auto& p : o.case_patterns) sel = sel || glob_match(p, c.id);
    if (sel) cases.push_back(&c);
  }
  std::sort(cases.begin(), cases.end(), [](const CaseSpec* a, const CaseSpec* b) { return a->id < b->id; });
  std::vector<std::string> sorted_imus = imus;
  std::sort(sorted_imus.begin(), sorted_imus.end());
  sorted_imus.erase(std::unique(sorted_imus.begin(), sorted_imus.end()), sorted_imus.end());
  std::vector<std::pair<const CaseSpec*, std::string>> out;
  for (const CaseSpec* c : cases)
    for (const auto& i : sorted_imus) out.emplace_back(c, i);
  return out;
}

std::uint64_t parse_seed_count(const std::string& text, std::uint64_t first) {
  std::uint64_t n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
  if (!digits || (ec == std::errc() && (end != text.data() + text.size() || n < 1)))
    throw std::invalid_argument("--seeds: expected a whole number >= 1 (how many global seeds), found \"" + text + "\"");
  const std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
  if (ec != std::errc() || n - 1 > max - first)
    throw std::invalid_argument("--seeds: expected N with the last seed S+N-1 <= " + std::to_string(max) + " (S = " +
                                std::to_string(first) + "), found N = " + text + ", past the 64-bit seed range");
  if (n > kMaxSeeds)
    throw std::invalid_argument("--seeds: expected at most " + std::to_string(kMaxSeeds) + " seeds, found " + text);
  return n;
}

std::pair<int, int> parse_shard(const std::string& text) {
  const auto bad = [&] {
    return std::invalid_argument("--shard: expected K/N with whole numbers 1 <= K <= N (e.g. 2/8), found \"" + text + "\"");
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size() || text.size() > 13) throw bad();
  for (std::size_t i = 0; i < text.size(); ++i)
    if (i != slash && (text[i] < '0' || text[i] > '9')) throw bad();
  const long k = std::stol(text.substr(0, slash)), n = std::stol(text.substr(slash + 1));
  if (k < 1 || n < 1 || k > n || n > 100000) throw bad();
  return {static_cast<int>(k), static_cast<int>(n)};
}

namespace {

/// This shard's part of the whole batch: `all` × the global seeds, sorted by case, IMU, seed,
/// round-robin over that list, so every shard gets a mix of long and short cases.
std::vector<BatchRun> shard_runs(const std::vector<std::pair<const CaseSpec*, std::string>>& all,
                                 const BatchOptions& o) {
  std::vector<BatchRun> runs;
  std::uint64_t i = 0;
  for (const auto& [c, imu] : all)
    for (std::uint64_t k = 0; k < o.seed_count; ++k, ++i) {
      if (static_cast<int>(i % static_cast<std::uint64_t>(o.shard_count)) != o.shard_index - 1) continue;
      BatchRun r;
      r.cs = c;
      r.imu = imu;
      r.global_seed = o.seed + k;
      r.seed = case_seed(r.global_seed, c->id);
      runs.push_back(std::move(r));
    }
  return runs;
}

/// A case flown with one global seed: the runs that share one turbulence and one ideal reference.
using Flight = std::pair<std::string, std::uint64_t>;
Flight flight_of(const BatchRun& r) { return {r.cs->id, r.global_seed}; }

/// What the threads fly: the batch's runs, plus each case's ideal run as the diff_vs_ideal
/// reference (flown without a file) where the batch does not include it. Holds pointers into the
/// batch's runs and its own references: neither may move once it is built.
struct BatchWork {
  BatchWork(const Scenario& sc, std::vector<BatchRun>& runs);
  BatchWork(const BatchWork&) = delete;
  BatchWork& operator=(const BatchWork&) = delete;

  std::vector<BatchRun> references;
  std::map<Flight, std::vector<BatchRun*>> by_flight;  ///< the batch's runs of each case and seed
  std::map<Flight, BatchRun*> ideal_of;                ///< each one's ideal run
  std::vector<BatchRun*> order;                           ///< everything, longest first
};

BatchWork::BatchWork(const Scenario& sc, std::vector<BatchRun>& runs) {
  for (auto& r : runs) {
    by_flight[flight_of(r)].push_back(&r);
    if (r.imu == "ideal") ideal_of[flight_of(r)] = &r;
  }
  if (sc.imus.count("ideal"))
    for (const auto& [flight, rs] : by_flight)
      if (!ideal_of.count(flight)) {
        BatchRun ref;
        ref.cs = rs.front()->cs;
        ref.imu = "ideal";
        ref.global_seed = rs.front()->global_seed;
        ref.seed = rs.front()->seed;
        ref.reference_only = true;
        references.push_back(std::move(ref));
      }
  for (auto& r : references) ideal_of[flight_of(r)] = &r;
  for (auto& r : runs) order.push_back(&r);
  for (auto& r : references) order.push_back(&r);
  // Longest first (LPT: the last run to start is a short one, so the threads finish together),
  // cost ~ duration × event rate; ties keep the case order, which keeps a case's runs together.
  std::map<std::string, double> rate_of;
  for (const BatchRun* r : order)
    if (!rate_of.count(r->imu)) {
      const models::SensorSuite suite(sc.imus.at(r->imu), sc.clock, 0);
      Tick fastest = static_cast<Tick>(std::llround(sc.computer.period_s / sc.clock.tick_s));
      for (const auto& [period, phase] : suite.event_periods()) fastest = std::min(fastest, std::max<Tick>(period, 1));
      rate_of[r->imu] = 1.0 / (static_cast<double>(std::max<Tick>(fastest, 1)) * sc.clock.tick_s);
    }
  std::stable_sort(order.begin(), order.end(), [&](const BatchRun* a, const BatchRun* b) {
    return a->cs->duration_s * rate_of[a->imu] > b->cs->duration_s * rate_of[b->imu];
  });
}

/// Flies everything on `jobs` threads. The last run of a case and seed to finish computes their
/// metrics (against their ideal run) and frees their traces. `n`: the batch's runs, for the progress.
void fly_all(const Scenario& sc, const BatchOptions& o, BatchWork& w, std::size_t n, int jobs) {
  std::map<Flight, std::size_t> pending;  // runs still to finish per case and seed
  for (const BatchRun* r : w.order) ++pending[flight_of(*r)];
  std::mutex case_mutex;
  auto finish_case = [&](const Flight& id) {
    const auto it = w.ideal_of.find(id);
    const RunTrace* ideal = it != w.ideal_of.end() && it->second->result.status == RunStatus::ok ? &it->second->trace : nullptr;
    for (BatchRun* r : w.by_flight.at(id)) r->metrics = compute_metrics(r->trace, ideal);
    for (BatchRun* r : w.by_flight.at(id)) r->trace = RunTrace{};
    if (it != w.ideal_of.end()) it->second->trace = RunTrace{};
  };
  std::optional<Progress> own;
  Progress* progress = o.progress_to;
  if (!progress && o.progress != ProgressStyle::none) progress = &own.emplace(o.progress, "wtsim run", n, "runs");
  parallel_for(w.order.size(), jobs, [&](std::size_t i) {
    throw_if_interrupted("");  // no new run after a stop signal
    BatchRun& r = *w.order[i];
    const bool reference = r.reference_only;
    execute(sc, o.out_dir, o.write_history && !reference, o.seed_count > 1, r);
    bool last = false;
    {
      std::lock_guard<std::mutex> lock(case_mutex);
      last = --pending[flight_of(r)] == 0;
    }
    if (last) finish_case(flight_of(r));
    if (reference) return;
    if (progress) progress->advance();
  });
}

nlohmann::json run_entry(const BatchRun& r) {
  nlohmann::json j;
  j["case"] = r.cs->id;
  j["imu"] = r.imu;
  j["status"] = to_string(r.result.status);
  if (!r.result.message.empty()) j["message"] = r.result.message;
  j["seed"] = r.seed;
  j["global_seed"] = r.global_seed;
  j["sim_s"] = r.result.sim_s;
  j["wall_s"] = r.wall_s;
  j["rhs_evals"] = r.result.rhs_evals;
  j["integrator_resets"] = r.result.resets;
  j["sensor_samples"] = r.result.sensor_samples;
  // Each chain's clock phase against the control computer as flown (drawn from the run's seed
  // unless configured), so that an analysis of the record can align each chain's samples.
  nlohmann::json phases = nlohmann::json::object();
  for (const auto& [chain, phase] : r.result.clock_phases_s) phases[chain] = phase;
  j["clock_phase_s"] = phases;
  j["files"] = r.files;
  return j;
}

nlohmann::json batch_manifest(const Scenario& sc, const BatchOptions& o, const std::vector<BatchRun>& runs,
                              const std::vector<std::pair<const CaseSpec*, std::string>>& all, int jobs, double wall,
                              const std::map<std::string, std::string>& files) {
  nlohmann::json man;
  man["version"] = kVersion;
  man["config"] = sc.source;
  man["config_sha256"] = sc.config_sha256;
  // As given: every --set, every `overrides:` entry in the order applied (README "Provenance").
  man["sets"] = sc.sets;
  man["overrides"] = nlohmann::json::array();
  for (const auto& ov : sc.overrides)
    man["overrides"].push_back({{"key", ov.key}, {"value", ov.value}, {"place", ov.place}});
  man["seed"] = o.seed;
  man["seeds"] = o.seed_count;  // global seeds seed .. seed+seeds-1
  if (!o.reference.empty()) man["reference"] = o.reference;
  man["jobs"] = jobs;
  // What merge needs to check that the shards make up the whole batch.
  man["shard"] = std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count);
  man["batch_runs"] = all.size() * o.seed_count;
  // The whole batch's cases and IMUs (every shard's), sorted: merge refuses shards of others.
  std::set<std::string> cases, imus;
  for (const auto& [c, imu] : all) cases.insert(c->id), imus.insert(imu);
  man["selection"] = {{"cases", cases}, {"imus", imus}};
  man["wall_s"] = wall;
  man["files"] = files;
  man["runs"] = nlohmann::json::array();
  for (const auto& r : runs) man["runs"].push_back(run_entry(r));
  return man;
}

}  // namespace

std::uint64_t predicted_history_bytes(double duration_s, double log_rate_hz, std::size_t columns) {
  const double rows = std::floor(duration_s * log_rate_hz + 1e-9) + 1;
  const double bytes = rows * static_cast<double>(columns) * static_cast<double>(kHistoryCellBytes);
  constexpr auto kMax = std::numeric_limits<std::uint64_t>::max();
  return bytes >= static_cast<double>(kMax) ? kMax : static_cast<std::uint64_t>(bytes);
}

OutputPrediction predict_output(const Scenario& sc, const BatchOptions& o) {
  OutputPrediction p;
  p.columns = RecordLayout(sc.plant).columns().size();
  if (!o.write_history) return p;
  std::uint64_t largest = 0;
  for (const BatchRun& r : shard_runs(select_runs(sc, o), o)) {
    const std::uint64_t b = predicted_history_bytes(r.cs->duration_s, sc.run.log_rate_hz, p.columns);
    p.bytes = b > std::numeric_limits<std::uint64_t>::max() - p.bytes ? std::numeric_limits<std::uint64_t>::max()
                                                                       : p.bytes + b;
    ++p.files;
    if (b > largest || !p.largest) {
      largest = b;
      p.largest = r.cs;
      p.largest_rows = std::floor(r.cs->duration_s * sc.run.log_rate_hz + 1e-9) + 1;
    }
  }
  return p;
}

namespace {

// "2.0 GiB", "2.4 MiB", "512 bytes".
std::string size_text(std::uint64_t bytes) {
  const double b = static_cast<double>(bytes);
  char buf[64];
  if (b >= 1024.0 * 1024 * 1024) std::snprintf(buf, sizeof buf, "%.1f GiB", b / (1024.0 * 1024 * 1024));
  else if (b >= 1024.0 * 1024) std::snprintf(buf, sizeof buf, "%.1f MiB", b / (1024.0 * 1024));
  else if (b >= 1024.0) std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024.0);
  else std::snprintf(buf, sizeof buf, "%llu bytes", static_cast<unsigned long long>(bytes));
  return buf;
}

/// [byte] free to an unprivileged writer on the filesystem of `dir` or, while it does not exist,
/// of its nearest existing parent; none when even that cannot be asked.
std::optional<std::uint64_t> free_bytes(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p = fs::absolute(dir.empty() ? "." : dir, ec);
  if (ec) return std::nullopt;
  while (!fs::exists(p, ec) && p.has_parent_path() && p.parent_path() != p) p = p.parent_path();
  struct statvfs st {};
  if (statvfs(p.c_str(), &st) != 0) return std::nullopt;
  return static_cast<std::uint64_t>(st.f_bavail) * static_cast<std::uint64_t>(st.f_frsize);
}

}  // namespace

void check_output_size(const Scenario& sc, const BatchOptions& o, std::uint64_t repeat) {
  OutputPrediction p = predict_output(sc, o);
  if (p.files == 0) return;
  // `repeat` copies of the batch (montecarlo's samples), saturating.
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  p.bytes = repeat && p.bytes > kMax / repeat ? kMax : p.bytes * repeat;
  p.files = repeat && p.files > kMax / repeat ? kMax : p.files * repeat;
  const std::string found =
      "found a prediction of " + size_text(p.bytes) + " (" + std::to_string(p.bytes) + " bytes) of time histories: " +
      std::to_string(p.files) + (p.files == 1 ? " file" : " files") + " of up to " +
      io::format_number(p.largest_rows, 15) + " rows (case " + p.largest->id + ": duration_s " +
      io::format_number(p.largest->duration_s, 9) + " x run.log_rate_hz " + io::format_number(sc.run.log_rate_hz, 9) +
      ") x " + std::to_string(p.columns) + " columns x " + std::to_string(kHistoryCellBytes) + " bytes";
  const std::string remedy = "; shorten duration_s, lower run.log_rate_hz, select fewer runs or write --no-history"
                             " (montecarlo: --history none or failed)";
  if (p.bytes > sc.run.max_output_bytes)
    throw std::invalid_argument("run.max_output_bytes: expected a batch output of at most " +
                                size_text(sc.run.max_output_bytes) + " (" + std::to_string(sc.run.max_output_bytes) +
                                " bytes), " + found + remedy + ", or raise run.max_output_bytes");
  if (const auto free = free_bytes(o.out_dir); free && p.bytes > *free)
    throw std::invalid_argument("--out " + io::quote(o.out_dir) + ": expected a batch output that fits the " +
                                size_text(*free) + " (" + std::to_string(*free) + " bytes) free on its filesystem, " +
                                found + remedy);
}

BatchResult run_batch(const Scenario& sc, const BatchOptions& o) {
  BatchResult br;
  const auto all = select_runs(sc, o);
  br.runs = shard_runs(all, o);
  const io::DirectoryLock lock(o.out_dir, "wtsim run");  // a second writer is refused here
  run_dir::begin(o.out_dir);
  std::map<std::string, std::string> files;  // name → SHA-256, for the manifest
  // The configuration as flown, before the runs: what identify and report read back.
  if (!sc.resolved_yaml.empty())
    files[run_dir::kResolvedConfig] = io::write_file_atomic(run_dir::resolved_config_path(o.out_dir), sc.resolved_yaml);

  const auto t0 = std::chrono::steady_clock::now();
  BatchWork work(sc, br.runs);
  const std::size_t n = br.runs.size();
  const int jobs = std::max(1, std::min<int>(o.jobs, static_cast<int>(std::max<std::size_t>(work.order.size(), 1))));
  try {
    fly_all(sc, o, work, n, jobs);
  } catch (const Interrupted& e) {
    std::size_t written = 0;
    for (const auto& r : br.runs) written += o.write_history ? !r.files.empty() : r.wall_s > 0;
    throw Interrupted(e.signal(), std::to_string(written) + " of " + std::to_string(n) + " runs " +
                                      (o.write_history ? "written" : "flown") + ", no manifest: the directory is unfinished");
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const std::string summary = summary_csv(br.runs);
  throw_if_interrupted("every run written, no summary and no manifest: the directory is unfinished");
  files[run_dir::kSummary] = io::write_file_atomic(run_dir::summary_path(o.out_dir), summary);
  // A shard's summary is part of the batch: what is computed from the whole waits for merge.
  if (o.summary_outputs && o.shard_count == 1) files.merge(o.summary_outputs(o.out_dir, summary, o.reference));
  throw_if_interrupted("every run and the summary written, no manifest: the directory is unfinished");
  run_dir::write_manifest(o.out_dir, batch_manifest(sc, o, br.runs, all, jobs, wall, files));

  std::map<std::string, int> counts;
  for (const auto& r : br.runs) ++counts[to_string(r.result.status)];
  std::string tally;
  for (const auto& [k, v] : counts) tally += (tally.empty() ? "" : ", ") + std::to_string(v) + " " + k;
  char buf[128];
  std::snprintf(buf, sizeof buf, " in %.2f s wall", wall);
  br.summary_line = std::to_string(n) + " runs: " + tally + buf + "; results in " + o.out_dir + "/";
  br.exit_code = counts["ok"] == static_cast<int>(n) ? 0 : 1;
  return br;
}

}  // namespace wtsim::sim
