// The batch contains its failures and is deterministic (issue 7): each injected fault ends its
// own run with the right status while every other run writes the same bytes as a fault-free
// batch; the output does not depend on the thread count, the case order in the config, or on
// which other runs share the batch; shards merge back into the unsharded output. And the default
// batch's response cases are flown as the memo flew them: no envelope guard with the control OFF
// (issue 15).
#include "sim/batch.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sim/config/load.hpp"
#include "sim/io/sha256.hpp"
#include "sim/merge.hpp"
#include "sim/run_dir.hpp"
#include "tests/csv_rows.hpp"
#include "tests/sanitized.hpp"

namespace wtsim::sim {
namespace {

namespace fs = std::filesystem;
const std::string kDefault = WTSIM_SOURCE_DIR "/config/table4.yaml";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Every file of a result directory but the manifest (which holds timings), name → bytes.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "manifest.json")
      out[fs::relative(e.path(), dir).string()] = slurp(e.path());
  return out;
}

class Scratch {
 public:
  Scratch() {
    char tmpl[] = "/tmp/wtsim-batch-test-XXXXXX";
    dir_ = mkdtemp(tmpl);
  }
  ~Scratch() { fs::remove_all(dir_); }
  std::string sub(const std::string& name) const { return (fs::path(dir_) / name).string(); }

 private:
  std::string dir_;
};

const Scenario& base() {
  static const Scenario sc = load_scenario(kDefault);
  return sc;
}

BatchOptions opts(const std::string& out, int jobs = 2) {
  BatchOptions o;
  o.out_dir = out;
  o.case_patterns = {"19-03", "19-05", "20-01", "20-07"};
  o.imus = {"ideal", "fog_analog"};
  o.jobs = jobs;
  return o;
}

struct FaultCase {
  FaultKind kind;
  RunStatus expect;
  const char* text;  ///< a word the status message must contain
};

class Faults : public ::testing::TestWithParam<FaultCase> {};

TEST_P(Faults, FailingRunIsContainedAndTheOthersAreUntouched) {
  static Scratch scratch;
  static const BatchResult clean = run_batch(base(), opts(scratch.sub("clean")));
  static const auto clean_tree = tree(scratch.sub("clean"));
  const FaultCase fc = GetParam();

  Scenario sc = base();
  FaultParams f;
  f.case_id = "19-05";
  f.kind = fc.kind;
  f.at_s = 2.0;  // after the input has started, with the SAS off
  sc.faults.push_back(f);
  // [s] wall, for every run of this batch: a clean run takes 0.02-0.5 s (Release to ASan under
  // load), the slowed one about 30 s.
  if (fc.kind == FaultKind::slow_rhs) sc.run.timeout_s = 3.0;
  const std::string out = scratch.sub(std::string("fault-") + to_string(fc.kind));
  const BatchResult br = run_batch(sc, opts(out));

  ASSERT_EQ(br.runs.size(), clean.runs.size());
  EXPECT_EQ(br.exit_code, 1);
  const auto faulty_tree = tree(out);
  for (std::size_t i = 0; i < br.runs.size(); ++i) {
    const BatchRun& r = br.runs[i];
    SCOPED_TRACE(r.cs->id + " " + r.imu);
    if (r.cs->id == "19-05") {
      EXPECT_EQ(r.result.status, fc.expect) << r.result.message;
      EXPECT_NE(r.result.message.find(fc.text), std::string::npos) << r.result.message;
      continue;
    }
    EXPECT_EQ(r.result.status, RunStatus::ok);
    for (const auto& [name, sha] : clean.runs[i].files) {
      ASSERT_TRUE(faulty_tree.count(name)) << name;
      EXPECT_EQ(faulty_tree.at(name), clean_tree.at(name)) << name;
    }
  }
}

// The expected statuses follow from what each fault does (docs/robustness.md "Contained failures").
INSTANTIATE_TEST_SUITE_P(
    Batch, Faults,
    ::testing::Values(FaultCase{FaultKind::rhs_nan, RunStatus::nonfinite, "non-finite at t=2"},
                      FaultCase{FaultKind::rhs_error, RunStatus::solver_failure, "RHSFUNC"},
                      FaultCase{FaultKind::step_limit, RunStatus::solver_failure, "TOO_MUCH_WORK"},
                      FaultCase{FaultKind::impossible_tolerance, RunStatus::solver_failure, "ARK_"},
                      FaultCase{FaultKind::trim_fail, RunStatus::solver_failure, "KIN"},
                      FaultCase{FaultKind::envelope, RunStatus::envelope, "beyond 0.001"},
                      FaultCase{FaultKind::controller_throw, RunStatus::error, "control law threw"},
                      FaultCase{FaultKind::slow_rhs, RunStatus::timeout, "timeout_s"}),
    [](const auto& info) { return std::string(to_string(info.param.kind)); });

TEST(Batch, SolverFailureNamesFlagTimeAndStep) {
  Scenario sc = base();
  sc.faults.push_back({"19-03", FaultKind::step_limit, 0, 11});
  Scratch s;
  BatchOptions o = opts(s.sub("o"), 1);
  o.case_patterns = {"19-03"};
  o.imus = {"ideal"};
  const BatchResult br = run_batch(sc, o);
  const std::string& m = br.runs.at(0).result.message;
  EXPECT_NE(m.find("flag ARK_TOO_MUCH_WORK"), std::string::npos) << m;
  EXPECT_NE(m.find("t="), std::string::npos) << m;
  EXPECT_NE(m.find("h="), std::string::npos) << m;
}

TEST(Batch, SameBytesForAnyJobCountCaseOrderAndCompany) {
  Scratch s;
  const BatchResult a = run_batch(base(), opts(s.sub("j1"), 1));
  run_batch(base(), opts(s.sub("j2"), 2));
  run_batch(base(), opts(s.sub("j4"), 4));
  const auto t1 = tree(s.sub("j1"));
  EXPECT_EQ(t1, tree(s.sub("j2")));
  EXPECT_EQ(t1, tree(s.sub("j4")));
  for (const auto& r : a.runs) EXPECT_EQ(r.result.status, RunStatus::ok) << r.cs->id << " " << r.imu;

  // The cases listed in reverse order in the config: the batch sorts them by id.
  Scenario rev = base();
  std::reverse(rev.cases.begin(), rev.cases.end());
  run_batch(rev, opts(s.sub("rev"), 2));
  EXPECT_EQ(t1, tree(s.sub("rev")));

  // One case alone: its seed is derived from its id, not from its place in the batch, and its
  // metrics' ideal reference is flown when the batch lacks it.
  BatchOptions alone = opts(s.sub("alone"), 1);
  alone.case_patterns = {"20-01"};
  alone.imus = {"fog_analog"};
  run_batch(base(), alone);
  const auto ta = tree(s.sub("alone"));
  const std::string name = "runs/20-01__fog_analog.csv";
  ASSERT_TRUE(ta.count(name));
  EXPECT_EQ(ta.at(name), t1.at(name));
  // Its summary row is the same row as in the full batch.
  const std::string row_alone = slurp(s.sub("alone") + "/summary.csv");
  const std::string row = row_alone.substr(row_alone.find('\n') + 1);
  EXPECT_NE(t1.at("summary.csv").find(row), std::string::npos) << row;
}

// summary.csv's attitude error (issue 21) recomputed from the run file's columns: at each row the
// largest of |φ, θ, ψ measured − true| (ψ's difference wrapped into ±180°), its RMS and its peak
// over the record. The file holds 9 significant digits, so the two agree to 1e-6 relative. And an
// AHRS variant's bytes do not depend on the thread count.
TEST(Batch, AttitudeErrorIsTheLargestMeasuredMinusTrueOfTheRecord) {
  Scratch s;
  BatchOptions o = opts(s.sub("j1"), 1);
  o.case_patterns = {"19-03", "21-4"};
  o.imus = {"fog_ahrs", "fog_analog"};
  run_batch(base(), o);
  o.out_dir = s.sub("j2");
  o.jobs = 2;
  run_batch(base(), o);
  EXPECT_EQ(tree(s.sub("j1")), tree(s.sub("j2")));
  const auto summary = test::csv_rows(slurp(s.sub("j1") + "/summary.csv"));
  ASSERT_EQ(summary.size(), 4u);
  for (const auto& row : summary) {
    const auto rows = test::csv_rows(slurp(s.sub("j1") + "/runs/" + row.at("case") + "__" + row.at("imu") + ".csv"));
    ASSERT_GT(rows.size(), 100u);
    double sum = 0, peak = 0;
    for (const auto& r : rows) {
      auto d = [&](const char* a) { return std::stod(r.at(std::string(a) + "_meas_deg")) - std::stod(r.at(std::string(a) + "_deg")); };
      const double dpsi = std::remainder(d("psi"), 360.0);
      const double e = std::max({std::fabs(d("phi")), std::fabs(d("theta")), std::fabs(dpsi)});
      sum += e * e;
      peak = std::max(peak, e);
    }
    const double rms = std::sqrt(sum / static_cast<double>(rows.size()));
    const std::string what = row.at("case") + " " + row.at("imu");
    EXPECT_GT(rms, 0.01) << what << ": a real sensor's attitude is not exact";
    EXPECT_NEAR(std::stod(row.at("attitude_error_rms_deg")), rms, 1e-6 * rms) << what;
    EXPECT_NEAR(std::stod(row.at("attitude_error_peak_deg")), peak, 1e-6 * peak) << what;
  }
}

TEST(Batch, ShardsPartitionTheBatchAndMergeBack) {
  Scratch s;
  run_batch(base(), opts(s.sub("all")));
  const auto all = tree(s.sub("all"));
  std::vector<std::string> dirs;
  std::size_t total = 0;
  for (int k = 1; k <= 3; ++k) {
    BatchOptions o = opts(s.sub("s" + std::to_string(k)));
    o.shard_index = k;
    o.shard_count = 3;
    total += run_batch(base(), o).runs.size();
    dirs.push_back(o.out_dir);
  }
  EXPECT_EQ(total, 8u);  // 4 cases × 2 IMUs, each run in exactly one shard (merge checks it too)
  const MergeResult m = merge_shards(dirs, s.sub("merged"));
  EXPECT_EQ(m.runs, 8u);
  EXPECT_EQ(tree(s.sub("merged")), all);
  // Two of three shards are not a batch.
  EXPECT_THROW(merge_shards({dirs[0], dirs[1]}, s.sub("m2")), MergeError);
  EXPECT_THROW(merge_shards({dirs[0], dirs[0], dirs[1]}, s.sub("m3")), MergeError);
}

TEST(Batch, SeedsMultiplyTheRunsPairAcrossImusAndMergeBack) {
  Scratch s;
  BatchOptions one = opts(s.sub("one"));
  one.case_patterns = {"19-03", "20-07"};
  const BatchResult b1 = run_batch(base(), one);
  BatchOptions three = one;
  three.out_dir = s.sub("three");
  three.seed = 4;
  three.seed_count = 3;
  const BatchResult b3 = run_batch(base(), three);
  ASSERT_EQ(b3.runs.size(), 3 * b1.runs.size());
  // Sorted by case, IMU, seed; the per-run seed is derived from the global one and the case only,
  // so a case's IMUs meet the same turbulence at each global seed.
  for (std::size_t i = 0; i < b3.runs.size(); ++i) {
    const BatchRun& r = b3.runs[i];
    EXPECT_EQ(r.global_seed, 4 + i % 3);
    EXPECT_EQ(r.seed, case_seed(r.global_seed, r.cs->id));
    EXPECT_EQ(r.imu, b1.runs[i / 3].imu);
  }
  const auto t3 = tree(s.sub("three"));
  EXPECT_TRUE(t3.count("runs/19-03__fog_analog__s5.csv"));
  EXPECT_FALSE(t3.count("runs/19-03__fog_analog.csv"));
  // Seed 4 of the three-seed batch is the one-seed batch flown with --seed 4.
  BatchOptions four = one;
  four.out_dir = s.sub("four");
  four.seed = 4;
  run_batch(base(), four);
  EXPECT_EQ(tree(s.sub("four")).at("runs/20-07__ideal.csv"), t3.at("runs/20-07__ideal__s4.csv"));

  std::vector<std::string> dirs;
  for (int k = 1; k <= 4; ++k) {
    BatchOptions o = three;
    o.out_dir = s.sub("shard" + std::to_string(k));
    o.shard_index = k;
    o.shard_count = 4;
    run_batch(base(), o);
    dirs.push_back(o.out_dir);
  }
  merge_shards(dirs, s.sub("merged"));
  EXPECT_EQ(tree(s.sub("merged")), t3);
  // A shard of another --seeds is not part of this batch.
  BatchOptions other = three;
  other.out_dir = s.sub("other");
  other.seed_count = 2;
  other.shard_index = 4;
  other.shard_count = 4;
  run_batch(base(), other);
  try {
    merge_shards({dirs[0], dirs[1], dirs[2], other.out_dir}, s.sub("bad"));
    ADD_FAILURE() << "merged shards of different --seeds";
  } catch (const MergeError& e) {
    EXPECT_NE(std::string(e.what()).find("seeds: expected 3"), std::string::npos) << e.what();
  }
}

TEST(Batch, SeedCountIsChecked) {
  EXPECT_EQ(parse_seed_count("3", 1), 3u);
  EXPECT_EQ(parse_seed_count("1", 18446744073709551615ull), 1u);  // the last seed itself
  for (const char* bad : {"0", "-1", "abc", "", "1.5", " 2", "+2", "100001"})
    EXPECT_THROW(parse_seed_count(bad, 1), std::invalid_argument) << bad;
  EXPECT_THROW(parse_seed_count("2", 18446744073709551615ull), std::invalid_argument);  // S+1 wraps
  EXPECT_THROW(parse_seed_count("18446744073709551616", 0), std::invalid_argument);
}

TEST(Batch, ShardTextIsChecked) {
  EXPECT_EQ(parse_shard("2/8"), std::make_pair(2, 8));
  for (const char* bad : {"0/2", "3/2", "x", "1/", "/2", "1/2/3", "-1/2", "1/0", "1 /2"})
    EXPECT_THROW(parse_shard(bad), std::invalid_argument) << bad;
}

TEST(Batch, CaseGlobsHaveOnlyStarAndQuestionMark) {
  EXPECT_TRUE(glob_match("19-*", "19-03"));
  EXPECT_TRUE(glob_match("*", ""));
  EXPECT_TRUE(glob_match("1?-0?", "19-03"));
  EXPECT_TRUE(glob_match("*-*3", "19-03"));
  EXPECT_FALSE(glob_match("19-0", "19-03"));
  EXPECT_FALSE(glob_match("?", ""));
  EXPECT_TRUE(glob_match("*", ".hidden"));       // no FNM_PERIOD
  EXPECT_TRUE(glob_match("a*c", "a/b/c"));        // no FNM_PATHNAME
  EXPECT_TRUE(glob_match("[1]9", "[1]9"));        // brackets are literal, as before
  EXPECT_FALSE(glob_match("[1]9", "19"));
  EXPECT_TRUE(glob_match("a\\*", "a\\bc"));      // so is a backslash
  EXPECT_FALSE(glob_match("a\\*", "a*"));
}

// ---------------------------------------------------------------------------------------------
// Issue 15: the memo flew every control-surface response test with the control OFF from the
// switch-off until after the input (sec. 3.2), so with the default rig and airframe no Table 4
// response case may reach the envelope guard, and not by a hair: over seeds 1-5 and the default
// IMUs, every guarded quantity's excursion while the SAS is off stays within 80 % of its guard
// threshold (guard_fraction × limit), so another noise draw or IMU cannot flip a case.

/// The largest SAS-off excursion of any guarded quantity, as a fraction of its guard threshold:
/// |x|, |y|, |z| of the CM against guard_fraction × position_limit_m, and |φ−φ0|, |θ−θ0|,
/// |ψ−ψ0| (the first row is the trim) against guard_fraction × attitude_limit. The rows are in
/// the file's units (m, deg).
struct GuardRows final : RowSink {
  explicit GuardRows(const EnvelopeParams& e) {
    for (int i = 0; i < 3; ++i) {
      threshold[i] = e.guard_fraction * e.position_limit_m(i);
      threshold[3 + i] = e.guard_fraction * e.attitude_limit(i) * 180.0 / M_PI;
    }
  }
  double threshold[6] = {};
  std::size_t col[6] = {}, sas = 0;
  double trim[6] = {};
  bool first = true;
  double worst = 0;
  std::string worst_what;
  void begin(const std::vector<std::string>& c) override {
    const char* names[6] = {"x_m", "y_m", "z_m", "phi_deg", "theta_deg", "psi_deg"};
    auto find = [&](const std::string& n) {
      const auto it = std::find(c.begin(), c.end(), n);
      if (it == c.end()) throw std::runtime_error("no column " + n);
      return static_cast<std::size_t>(it - c.begin());
    };
    for (int i = 0; i < 6; ++i) col[i] = find(names[i]);
    sas = find("sas_on");
  }
  void row(const double* v, std::size_t) override {
    if (first) {
      for (int i = 3; i < 6; ++i) trim[i] = v[col[i]];  // positions are guarded about the origin
      first = false;
    }
    if (v[sas] != 0) return;
    const char* names[6] = {"x", "y", "z", "phi", "theta", "psi"};
    for (int i = 0; i < 6; ++i) {
      const double f = std::fabs(v[col[i]] - trim[i]) / threshold[i];
      if (f > worst) { worst = f; worst_what = names[i]; }
    }
  }
};

TEST(Batch, ResponseCasesKeepTheControlOffWithoutTheGuard) {
  const Scenario& sc = base();
  BatchOptions o;
  o.case_patterns = {"19-*", "20-*", "23-*"};  // Table 4's response tests: 10 elevator, 9 rudder, 2 aileron
  const auto runs = select_runs(sc, o);
  ASSERT_EQ(runs.size(), 21 * sc.run.imus.size());
  double worst = 0;
  // Five seeds of turbulence and sensor noise; one in a sanitizer build (tests/sanitized.hpp).
  const std::uint64_t seeds = test::kSanitized ? 1 : 5;
  for (std::uint64_t seed = 1; seed <= seeds; ++seed)
    for (const auto& [cs, imu] : runs) {
      GuardRows rows(sc.envelope);
      const RunResult r = simulate(sc, *cs, sc.imus.at(imu), case_seed(seed, cs->id), &rows);
      const std::string what = cs->id + " " + imu + " seed " + std::to_string(seed);
      ASSERT_EQ(r.status, RunStatus::ok) << what << ": " << r.message;
      EXPECT_FALSE(r.summary.guard_reengaged) << what << ": the guard re-engaged the SAS at "
                                              << r.summary.reengage_s << " s";
      EXPECT_LE(rows.worst, 0.8) << what << ": SAS-off " << rows.worst_what << " reaches " << rows.worst
                                 << " of the guard threshold";
      worst = std::max(worst, rows.worst);
    }
  RecordProperty("worst_fraction_of_guard", std::to_string(worst));
}

TEST(OutputBound, HistoryBytesAreRowsTimesColumnsTimesCellBytes) {
  // 20 s at 200 Hz: rows at 0, 5 ms, ..., 20 s, i.e. 20 x 200 + 1 = 4001; 40 columns of 16 bytes.
  EXPECT_EQ(predicted_history_bytes(20.0, 200.0, 40), 4001u * 40u * 16u);
  // 0.3 s at 10 Hz: the 0.1 s periods fit 3 times (floating-point 0.3 x 10 = 2.9999... counts 3).
  EXPECT_EQ(predicted_history_bytes(0.3, 10.0, 1), 4u * 16u);
  // Beyond 2^64 bytes: saturates instead of wrapping to a small number.
  EXPECT_EQ(predicted_history_bytes(1e300, 1e6, 40), std::numeric_limits<std::uint64_t>::max());
}

TEST(OutputBound, BatchPredictionSumsItsRunsAndNamesTheLargest) {
  const Scenario sc = load_scenario(kDefault);
  BatchOptions o;
  o.case_patterns = {"19-03", "21-4"};
  o.imus = {"ideal", "fog_analog"};
  const OutputPrediction p = predict_output(sc, o);
  // The record's columns: the 57 of the column table, the tension entry once per cable (front,
  // rear): 56 + 2 = 58.
  EXPECT_EQ(p.columns, 58u);
  EXPECT_EQ(p.files, 4u);
  // 19-03 flies 20 s (case_defaults), 21-4 30 s: (4001 + 6001) rows x 58 x 16 bytes, twice.
  EXPECT_EQ(p.bytes, 2u * (4001u + 6001u) * 58u * 16u);
  ASSERT_NE(p.largest, nullptr);
  EXPECT_EQ(p.largest->id, "21-4");
  EXPECT_EQ(p.largest_rows, 6001.0);

  o.write_history = false;
  EXPECT_EQ(predict_output(sc, o).bytes, 0u);
}

TEST(OutputBound, RefusedAboveTheConfiguredBoundBeforeAnythingIsWritten) {
  const fs::path out = fs::temp_directory_path() / ("wtsim_bound_" + std::to_string(::getpid()));
  fs::remove_all(out);
  BatchOptions o;
  o.out_dir = out.string();
  o.case_patterns = {"19-03"};
  o.imus = {"ideal"};
  const Scenario small = load_scenario(kDefault, {"run.max_output_bytes=3712928"});
  EXPECT_NO_THROW(check_output_size(small, o));  // exactly the prediction: allowed
  const Scenario smaller = load_scenario(kDefault, {"run.max_output_bytes=3712927"});
  try {
    check_output_size(smaller, o);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("run.max_output_bytes: expected a batch output of at most 3.5 MiB (3712927 bytes), found a "
                     "prediction of 3.5 MiB (3712928 bytes)"), std::string::npos) << m;
    EXPECT_NE(m.find("4001 rows (case 19-03: duration_s 20 x run.log_rate_hz 200) x 58 columns x 16 bytes"),
              std::string::npos) << m;
  }
  // Far beyond any disk, with the configured bound out of the way: the free space refuses it.
  const Scenario huge = load_scenario(kDefault, {"run.max_output_bytes=9000000000000000000", "cases[3].duration_s=1e12"});
  try {
    check_output_size(huge, o);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("free on its filesystem"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(WallClockLimit, DefaultIsProportionalToTheSimulatedTime) {
  RunDefaults run;
  CaseSpec c;
  c.duration_s = 20;
  EXPECT_EQ(wall_clock_limit_s(run, c), 200.0);  // 10 x 20 s
  c.duration_s = 3;
  EXPECT_EQ(wall_clock_limit_s(run, c), 60.0);   // the 60 s floor
  run.timeout_s = 5.0;
  EXPECT_EQ(wall_clock_limit_s(run, c), 5.0);    // as configured
}

// Provenance (README "Studies"): the manifest records the root config, its overrides and the
// --set texts in order, and lists DIR/config.resolved.yaml with its SHA-256; that file, loaded
// again without any --set, is the configuration as flown: the override's result is in it and it
// flies the same bytes. A shard's copy survives the merge.
TEST(Batch, RecordsTheConfigurationAsFlown) {
  Scratch s;
  const std::string study = s.sub("study.yaml");
  std::ofstream(study) << "include: [" << kDefault << "]\n"
                       << "imus:\n  fog_2ms: {extends: fog_analog, set: {gyro.update_s: 0.002}}\n"
                       << "overrides:\n  aero.derivatives.Cm_q: {scale: 0.7}\n";
  const Scenario sc = load_scenario(study, {"sas.pitch.k_rate_s=0.5", "run.seed={add: 1}"});
  BatchOptions o = opts(s.sub("a"));
  o.case_patterns = {"19-03"};
  o.imus = {"fog_2ms", "fog_analog"};
  ASSERT_EQ(run_batch(sc, o).exit_code, 0);

  const nlohmann::json m = nlohmann::json::parse(slurp(s.sub("a/manifest.json")));
  EXPECT_EQ(m.at("config"), study);
  EXPECT_EQ(m.at("sets"), nlohmann::json::array({"sas.pitch.k_rate_s=0.5", "run.seed={add: 1}"}));
  ASSERT_EQ(m.at("overrides").size(), 1u);
  EXPECT_EQ(m.at("overrides")[0].at("key"), "aero.derivatives.Cm_q");
  EXPECT_EQ(m.at("overrides")[0].at("value"), "{scale: 0.7}");
  EXPECT_EQ(m.at("overrides")[0].at("place"), study + ":5:3");
  const std::string resolved_path = s.sub("a/") + run_dir::kResolvedConfig;
  const std::string resolved = slurp(resolved_path);
  EXPECT_EQ(m.at("files").at(run_dir::kResolvedConfig), io::sha256_hex(resolved));
  EXPECT_NO_THROW(run_dir::read_manifest(s.sub("a/manifest.json")));

  const Scenario again = load_scenario(resolved_path);
  EXPECT_EQ(again.plant.aero.d.Cm_q, sc.plant.aero.d.Cm_q);
  EXPECT_DOUBLE_EQ(again.plant.aero.d.Cm_q, 0.7 * base().plant.aero.d.Cm_q);
  EXPECT_EQ(again.run.seed, base().run.seed + 1);
  EXPECT_EQ(again.imus.at("fog_2ms").description, "fog_analog with gyro.update_s = 0.002");
  o.out_dir = s.sub("b");
  run_batch(again, o);
  const auto ta = tree(s.sub("a")), tb = tree(s.sub("b"));
  for (const char* f : {"runs/19-03__fog_2ms.csv", "runs/19-03__fog_analog.csv", "summary.csv"}) {
    ASSERT_TRUE(ta.count(f)) << f;
    EXPECT_EQ(ta.at(f), tb.at(f)) << f;
  }
  // The derived variant is not its base.
  EXPECT_NE(ta.at("runs/19-03__fog_2ms.csv"), ta.at("runs/19-03__fog_analog.csv"));

  std::vector<std::string> dirs;
  for (int k = 1; k <= 2; ++k) {
    BatchOptions sh = o;
    sh.out_dir = s.sub("s" + std::to_string(k));
    sh.shard_index = k;
    sh.shard_count = 2;
    run_batch(sc, sh);
    dirs.push_back(sh.out_dir);
  }
  merge_shards(dirs, s.sub("merged"));
  EXPECT_EQ(slurp(s.sub("merged/") + run_dir::kResolvedConfig), resolved);
  const nlohmann::json mm = nlohmann::json::parse(slurp(s.sub("merged/manifest.json")));
  EXPECT_EQ(mm.at("overrides"), m.at("overrides"));
  EXPECT_EQ(mm.at("sets"), m.at("sets"));
}

}  // namespace
}  // namespace wtsim::sim
