#include "sim/batch.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "models/common/random.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/files.hpp"
#include "wtsim/version.hpp"

namespace wtsim::sim {

namespace {

constexpr double kDeg = 180.0 / M_PI;

class CsvSink final : public RowSink {
 public:
  explicit CsvSink(io::AtomicFile& f) : csv_(f) {}
  void begin(const std::vector<std::string>& columns) override { csv_.header(columns); }
  void row(const double* v, std::size_t n) override { csv_.row(v, n); }

 private:
  io::CsvWriter csv_;
};

std::string run_file_name(const BatchRun& r) { return "runs/" + r.cs->id + "__" + r.imu + ".csv"; }

void execute(const Scenario& sc, const std::string& dir, BatchRun& r) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string name = run_file_name(r);
  try {
    io::AtomicFile file(dir + "/" + name);
    CsvSink sink(file);
    r.result = simulate(sc, *r.cs, sc.imus.at(r.imu), r.seed, &sink);
    // The record up to the failure is still worth keeping: it shows what went wrong.
    r.files[name] = file.commit();
  } catch (const std::exception& e) {  // I/O failure: the run's status says so
    r.result.status = RunStatus::error;
    r.result.message = e.what();
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string summary_csv(const std::vector<BatchRun>& runs) {
  std::string out;
  io::CsvWriter csv(out);
  csv.header({"case", "imu", "surface", "input", "amplitude_deg", "pulse_width_s", "wind_mps",
              "wind_end_mps", "status", "peak_p_deg_s", "peak_q_deg_s", "peak_r_deg_s",
              "max_offset_m", "max_attitude_deg", "slack_samples", "guard_reengaged",
              "reengage_s", "sim_s", "message"});
  for (const auto& r : runs) {
    const CaseSpec& c = *r.cs;
    const RunSummary& s = r.result.summary;
    csv.cell(c.id).cell(r.imu).cell(to_string(c.surface)).cell(to_string(c.input))
        .cell(c.amplitude_rad * kDeg).cell(c.pulse_width_s).cell(c.wind_mps).cell(c.wind_end_mps)
        .cell(to_string(r.result.status))
        .cell(s.peak_p * kDeg).cell(s.peak_q * kDeg).cell(s.peak_r * kDeg)
        .cell(s.max_offset_m).cell(s.max_attitude * kDeg)
        .cell(static_cast<long>(s.slack_samples)).cell(s.guard_reengaged ? 1L : 0L)
        .cell(s.reengage_s).cell(r.result.sim_s).cell(r.result.message);
    csv.end_row();
  }
  return out;
}

}  // namespace

bool glob_match(const std::string& p, const std::string& s) {
  // Iterative wildcard match with backtracking to the last '*'.
  std::size_t i = 0, j = 0, star = std::string::npos, mark = 0;
  while (j < s.size()) {
    if (i < p.size() && (p[i] == '?' || p[i] == s[j])) { ++i; ++j; }
    else if (i < p.size() && p[i] == '*') { star = i++; mark = j; }
    else if (star != std::string::npos) { i = star + 1; j = ++mark; }
    else return false;
  }
  while (i < p.size() && p[i] == '*') ++i;
  return i == p.size();
}

std::uint64_t case_seed(std::uint64_t global, const std::string& id) { return derive_seed(global, "case/" + id); }

std::vector<std::pair<const CaseSpec*, std::string>> select_runs(const Scenario& sc, const BatchOptions& o) {
  const std::vector<std::string>& imus = o.imus.empty() ? sc.run.imus : o.imus;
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
    if (!any) throw std::invalid_argument("--cases: \"" + p + "\" matches no case in the config");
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

BatchResult run_batch(const Scenario& sc, const BatchOptions& o) {
  BatchResult br;
  for (const auto& [c, imu] : select_runs(sc, o)) {
    BatchRun r;
    r.cs = c;
    r.imu = imu;
    r.seed = case_seed(o.seed, c->id);
    br.runs.push_back(std::move(r));
  }
  io::ensure_directory(o.out_dir + "/runs");

  const auto t0 = std::chrono::steady_clock::now();
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex progress_mutex;
  const std::size_t n = br.runs.size();
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) {
      execute(sc, o.out_dir, br.runs[i]);
      const std::size_t d = ++done;
      if (o.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        std::fprintf(stderr, "\r%zu/%zu runs", d, n);
        std::fflush(stderr);
      }
    }
  };
  const int jobs = std::max(1, std::min<int>(o.jobs, static_cast<int>(std::max<std::size_t>(n, 1))));
  std::vector<std::thread> pool;
  for (int j = 1; j < jobs; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (o.progress) std::fprintf(stderr, "\n");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const std::string summary_sha = io::write_file_atomic(o.out_dir + "/summary.csv", summary_csv(br.runs));

  nlohmann::json man;
  man["version"] = kVersion;
  man["config"] = sc.source;
  man["config_sha256"] = sc.config_sha256;
  man["seed"] = o.seed;
  man["jobs"] = jobs;
  man["wall_s"] = wall;
  man["files"] = {{"summary.csv", summary_sha}};
  std::map<std::string, int> counts;
  man["runs"] = nlohmann::json::array();
  for (const auto& r : br.runs) {
    ++counts[to_string(r.result.status)];
    nlohmann::json j;
    j["case"] = r.cs->id;
    j["imu"] = r.imu;
    j["status"] = to_string(r.result.status);
    if (!r.result.message.empty()) j["message"] = r.result.message;
    j["seed"] = r.seed;
    j["sim_s"] = r.result.sim_s;
    j["wall_s"] = r.wall_s;
    j["rhs_evals"] = r.result.rhs_evals;
    j["integrator_resets"] = r.result.resets;
    j["files"] = r.files;
    man["runs"].push_back(j);
  }
  io::write_file_atomic(o.out_dir + "/manifest.json", man.dump(2) + "\n");

  std::string tally;
  for (const auto& [k, v] : counts) tally += (tally.empty() ? "" : ", ") + std::to_string(v) + " " + k;
  char buf[128];
  std::snprintf(buf, sizeof buf, " in %.2f s wall", wall);
  br.summary_line = std::to_string(n) + " runs: " + tally + buf + "; results in " + o.out_dir + "/";
  br.exit_code = counts["ok"] == static_cast<int>(n) ? 0 : 1;
  return br;
}

}  // namespace wtsim::sim
