// Derivative identification from flown records (issue 9; sim/identify.cpp). Each test flies its
// cases through the library (run_batch, the same files `wtsim run` writes) and takes its
// expectation from the config's true derivatives or from the structure of the data, never from a
// stored estimate:
//   1. ideal IMU, no turbulence: the records are exact up to the 200 Hz sampling, so both methods
//      must recover every identifiable derivative within the memo's 1 %, and the estimator must not
//      read a truth column (the same estimates with every truth column overwritten);
//   2. tunnel turbulence and table1's noise: the scatter of the estimates over seeds must match the
//      reported (colouring-corrected) standard errors, and the white-residual errors must not;
//   3. fog_analog (8-bit staircase, 7.5 ms of hold and latency) must identify worse than table1;
//   4. with the roll SAS off, rudder inputs leave the aileron at its trim: no data on Cl_da and
//      Cn_da, which must be reported as not identifiable, without a number;
//   5. time alignment puts held and delayed samples back on the record's time base, within the
//      interpolation bound;
//   6. a bad directory, pattern or variant is std::invalid_argument (the CLI's exit code 2).
#include "sim/analysis/identify.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "sim/batch.hpp"
#include "sim/config/load.hpp"
#include "tests/sanitized.hpp"

namespace wtsim::sim {
namespace {

namespace fs = std::filesystem;
const std::string kConfig = WTSIM_SOURCE_DIR "/config/table4.yaml";
const std::vector<std::string> kAllResponse = {"19-0*", "23-0*", "20-0*"};

std::string temp_dir(const std::string& tag) {
  std::string tmpl = (fs::temp_directory_path() / ("wtsim-identify-" + tag + "-XXXXXX")).string();
  const char* d = mkdtemp(tmpl.data());
  if (!d) throw std::runtime_error("mkdtemp failed");
  return d;
}

/// Flies the cases with the variants into a fresh directory, as `wtsim run --out DIR` does.
std::string fly(const Scenario& sc, const std::vector<std::string>& cases, const std::vector<std::string>& imus,
                std::uint64_t seed, const std::string& tag) {
  BatchOptions bo;
  bo.out_dir = temp_dir(tag);
  bo.case_patterns = cases;
  bo.imus = imus;
  bo.seed = seed;
  bo.jobs = 2;
  const BatchResult br = run_batch(sc, bo);
  EXPECT_EQ(br.exit_code, 0) << br.summary_line;
  return bo.out_dir;
}

IdentifyResult identify_dir(const Scenario& sc, const std::string& dir, IdentifyMethod m, bool ranking = false) {
  IdentifyOptions o;
  o.run_dir = dir;
  o.out_dir = dir + "/identify";
  o.method = m;
  o.input_ranking = ranking;
  return identify(sc, o);
}

std::map<std::string, const IdentifiedDerivative*> by_name(const IdentifyResult& r, const std::string& imu,
                                                            const std::string& method) {
  std::map<std::string, const IdentifiedDerivative*> m;
  for (const auto& d : r.rows)
    if (d.imu == imu && d.method == method && d.subset == "all") m[d.derivative] = &d;
  return m;
}

// ---------------------------------------------------------------------------------------------
// 1. Exact records.

TEST(Identify, IdealRecordsWithoutTurbulenceRecoverEveryIdentifiableDerivativeWithinOnePercent) {
  const Scenario sc = load_scenario(kConfig, {"tunnel.turbulence.intensity_pct=0"});
  const std::string dir = fly(sc, kAllResponse, {"ideal"}, 1, "exact");
  const IdentifyResult r = identify_dir(sc, dir, IdentifyMethod::both);
  for (const char* method : {"equation_error", "output_error"}) {
    const auto rows = by_name(r, "ideal", method);
    ASSERT_GE(rows.size(), 20u) << method;
    int identified = 0;
    for (const auto& [name, d] : rows) {
      if (!d->identifiable) continue;
      ++identified;
      EXPECT_LE(std::fabs(d->error_pct), 1.0) << method << " " << name << ": estimate " << d->estimate
                                              << ", true " << d->true_value;
    }
    // The memo's key derivatives must be among them (the moment equations see no noise at all).
    for (const char* key : {"Cm_alpha", "Cm_de", "Cn_beta", "Cn_r", "Cl_p", "Cl_da", "Cn_dr"}) {
      ASSERT_TRUE(rows.count(key)) << key;
      EXPECT_TRUE(rows.at(key)->identifiable) << method << " " << key;
    }
    EXPECT_GE(identified, 18) << method;
    // The true values are the config's.
    EXPECT_EQ(rows.at("Cm_alpha")->true_value, sc.plant.aero.d.Cm_alpha);
    EXPECT_EQ(rows.at("Cn_r")->true_value, sc.plant.aero.d.Cn_r);
  }
  // Equation error can tell Cm_q from Cm_alphadot only as far as the records hold heave that the
  // pitch does not explain: α̇ = q + (heave acceleration)/V. The front cable (2150 N, 1320 N/m in
  // heave) keeps the heave per unit lift small; the elevator's own lift (CL_de = 0.6) puts heave
  // in directly at each input edge, before the pitch follows, and over these records q and α̇
  // correlate at 0.976, inside the estimator's 0.98: both are identified, within 1 % (above).
  // With the elevator's lift at its former 0.30 the heave follows the pitch and they correlate at
  // 0.985: the estimator must say so (not identifiable, correlated with each other) rather than
  // give two numbers.
  const auto ee = by_name(r, "ideal", "equation_error");
  EXPECT_TRUE(ee.at("Cm_q")->identifiable);
  EXPECT_TRUE(ee.at("Cm_alphadot")->identifiable);
  EXPECT_LT(ee.at("Cm_q")->max_correlation, 0.98);
  {
    const Scenario weak = load_scenario(kConfig, {"tunnel.turbulence.intensity_pct=0", "aero.derivatives.CL_de=0.30"});
    const std::string dir_weak = fly(weak, kAllResponse, {"ideal"}, 1, "weak");
    const IdentifyResult rw = identify_dir(weak, dir_weak, IdentifyMethod::equation_error);
    const auto ew = by_name(rw, "ideal", "equation_error");
    EXPECT_FALSE(ew.at("Cm_q")->identifiable);
    EXPECT_GT(ew.at("Cm_q")->max_correlation, 0.98);
    EXPECT_EQ(ew.at("Cm_q")->correlated_with, "Cm_alphadot");
    fs::remove_all(dir_weak);
  }

  // The estimator reads measurements only: overwrite every truth column and identify again.
  const std::set<std::string> truth_columns = {"x_m", "y_m", "z_m", "phi_deg", "theta_deg", "psi_deg", "p_deg_s",
                                               "q_deg_s", "r_deg_s", "alpha_deg", "beta_deg", "airspeed_mps",
                                               "ax_g", "ay_g", "az_g"};
  for (const auto& e : fs::directory_iterator(dir + "/runs")) {
    std::ifstream in(e.path());
    std::string header, line, out;
    std::getline(in, header);
    std::vector<bool> blank;
    std::stringstream hs(header);
    for (std::string c; std::getline(hs, c, ',');) blank.push_back(truth_columns.count(c) > 0);
    out = header + "\n";
    while (std::getline(in, line)) {
      std::stringstream ls(line);
      std::size_t j = 0;
      std::string cell, row;
      for (; std::getline(ls, cell, ','); ++j) row += (j ? "," : "") + (blank[j] ? std::string("12345") : cell);
      out += row + "\n";
    }
    in.close();
    std::ofstream(e.path()) << out;
  }
  const IdentifyResult blind = identify_dir(sc, dir, IdentifyMethod::equation_error);
  const auto after = by_name(blind, "ideal", "equation_error");
  for (const auto& [name, d] : ee) EXPECT_EQ(after.at(name)->estimate, d->estimate) << name;
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// 2. Scatter over seeds against the reported standard errors.

TEST(Identify, ScatterOverSeedsMatchesTheColouringCorrectedStandardErrors) {
  // Default config: 0.3 % turbulence and table1's sensor noise, both reseeded by the global seed.
  const Scenario sc = load_scenario(kConfig);
  const std::vector<std::string> cases = {"19-01", "19-03", "19-05", "20-01", "20-03", "20-07", "23-06"};
  const std::vector<std::string> params = {"CL_alpha", "Cm0", "Cm_alpha", "Cm_q", "Cm_de",
                                           "Cl_beta", "Cl_p", "Cl_da", "Cn_beta", "Cn_dr"};
  // Two seeds in a sanitizer build (tests/sanitized.hpp): their fits are checked, not the spread.
  constexpr int kSeeds = test::kSanitized ? 2 : 10;
  std::map<std::string, std::vector<double>> est, se, se_white;
  for (int s = 1; s <= kSeeds; ++s) {
    const std::string dir = fly(sc, cases, {"table1"}, 100 + s, "seeds");
    const IdentifyResult r = identify_dir(sc, dir, IdentifyMethod::equation_error);
    const auto rows = by_name(r, "table1", "equation_error");
    for (const auto& p : params) {
      ASSERT_TRUE(rows.count(p)) << p;
      EXPECT_TRUE(std::isfinite(rows.at(p)->estimate) && std::isfinite(rows.at(p)->std_error) &&
                  rows.at(p)->std_error > 0) << p;
      est[p].push_back(rows.at(p)->estimate);
      se[p].push_back(rows.at(p)->std_error);
      se_white[p].push_back(rows.at(p)->std_error_ls);
    }
    fs::remove_all(dir);
  }
  if (test::kSanitized) return;
  // Per parameter: the sample standard deviation s of K = 10 estimates against the RMS of the
  // reported σ. For Gaussian estimates s/σ lies in [0.55, 1.45] with 95 % probability
  // (√(χ²(9)/9)); the reported σ is itself an estimate (truncated lag window), so each ratio may
  // lie in [0.45, 2.2]; their geometric mean over the ten parameters, far less scattered, in
  // [0.7, 1.45]. Without the correction (white residuals) the σ are several times too small: the
  // residual is correlated over the gusts' L/V = 14 ms and the 8 Hz smoothing, tens of samples.
  double log_sum = 0, log_sum_white = 0;
  for (const auto& p : params) {
    double mean = 0;
    for (double v : est[p]) mean += v / kSeeds;
    double ss = 0;
    for (double v : est[p]) ss += (v - mean) * (v - mean);
    const double spread = std::sqrt(ss / (kSeeds - 1));
    double m2 = 0, w2 = 0;
    for (int k = 0; k < kSeeds; ++k) { m2 += se[p][k] * se[p][k] / kSeeds; w2 += se_white[p][k] * se_white[p][k] / kSeeds; }
    const double ratio = spread / std::sqrt(m2), ratio_white = spread / std::sqrt(w2);
    EXPECT_GT(ratio, 0.45) << p << ": spread " << spread << ", reported σ " << std::sqrt(m2);
    EXPECT_LT(ratio, 2.2) << p << ": spread " << spread << ", reported σ " << std::sqrt(m2);
    log_sum += std::log(ratio) / params.size();
    log_sum_white += std::log(ratio_white) / params.size();
  }
  EXPECT_GT(std::exp(log_sum), 0.7);
  EXPECT_LT(std::exp(log_sum), 1.45);
  EXPECT_GT(std::exp(log_sum_white), 2.0) << "the colouring correction should matter here";
}

// ---------------------------------------------------------------------------------------------
// 3. The FOG-IMU's analog path against an IMU that meets Table 1.

TEST(Identify, FogAnalogIdentifiesWorseThanTable1) {
  // Without turbulence the difference is the sensors': both variants share the rig's vertical
  // gyro and tracker; fog_analog's gyros step by 0.78 deg/s and lag 7.5 ms, table1's resolve
  // 0.003 deg/s with no hold.
  const Scenario sc = load_scenario(kConfig, {"tunnel.turbulence.intensity_pct=0"});
  const std::string dir = fly(sc, kAllResponse, {"fog_analog", "table1"}, 1, "imus");
  const IdentifyResult r = identify_dir(sc, dir, IdentifyMethod::equation_error);
  const auto fog = by_name(r, "fog_analog", "equation_error"), t1 = by_name(r, "table1", "equation_error");
  double e_fog = 0, e_t1 = 0;
  int n = 0;
  for (const auto& [name, d] : t1) {
    const bool moment = name.rfind("Cm", 0) == 0 || name.rfind("Cl", 0) == 0 || name.rfind("Cn", 0) == 0;
    if (!moment || !d->identifiable || !fog.at(name)->identifiable) continue;
    e_fog += std::fabs(fog.at(name)->error_pct);
    e_t1 += std::fabs(d->error_pct);
    ++n;
  }
  ASSERT_GE(n, 6);
  EXPECT_GT(e_fog / n, e_t1 / n) << n << " moment derivatives identifiable with both";
  // The roll damping, from the gyro itself, shows it most clearly.
  EXPECT_GT(std::fabs(fog.at("Cl_p")->error_pct), std::fabs(t1.at("Cl_p")->error_pct));
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// 4. A derivative the data cannot identify.

TEST(Identify, AileronDerivativesWithoutAileronMotionAreReportedNotIdentifiable) {
  // Roll SAS off: the computer never moves the aileron, and rudder inputs do not either, so δa
  // stays at its trim (0 for this symmetric model) in every sample: its regressor column carries
  // no information about Cl_da or Cn_da.
  const Scenario sc = load_scenario(kConfig, {"tunnel.turbulence.intensity_pct=0", "sas.roll.k_rate_s=0",
                                              "sas.roll.k_attitude=0"});
  const std::string dir = fly(sc, {"20-03", "20-05"}, {"ideal"}, 1, "noail");
  const IdentifyResult r = identify_dir(sc, dir, IdentifyMethod::equation_error);
  const auto rows = by_name(r, "ideal", "equation_error");
  for (const char* name : {"Cl_da", "Cn_da"}) {
    ASSERT_TRUE(rows.count(name)) << name;
    EXPECT_FALSE(rows.at(name)->identifiable) << name;
    EXPECT_EQ(rows.at(name)->max_correlation, 1.0) << name;
  }
  // The rudder derivatives are still there.
  EXPECT_TRUE(rows.at("Cn_dr")->identifiable);
  EXPECT_LE(std::fabs(rows.at("Cn_dr")->error_pct), 1.0);
  // In the file: no estimate, no standard error, no error for them.
  std::ifstream f(dir + "/identify/identify.csv");
  std::string header, line;
  std::getline(f, header);
  int seen = 0;
  while (std::getline(f, line)) {
    if (line.find(",Cl_da,") == std::string::npos && line.find(",Cn_da,") == std::string::npos) continue;
    ++seen;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    ASSERT_GE(cells.size(), 9u);
    EXPECT_EQ(cells[3], "") << line;  // estimate
    EXPECT_EQ(cells[4], "") << line;  // std_error
    EXPECT_EQ(cells[6], "") << line;  // error_pct
    EXPECT_EQ(cells[7], "0") << line;  // identifiable
  }
  EXPECT_EQ(seen, 2);
  fs::remove_all(dir);
}

// all_estimates (`wtsim identify --all-estimates`): three rows written by hand, one identifiable,
// one with information but correlated beyond the limit, one with no information (NaN estimate,
// infinite standard error, as append_rows leaves it). By default only the first has numbers;
// with all_estimates the second has its estimate and standard error too, still identifiable 0 and
// without an error, and the third stays empty.
TEST(Identify, AllEstimatesWritesTheNumbersOfDerivativesThatAreNotIdentifiable) {
  IdentifyResult r;
  auto row = [](const char* name, bool identifiable, double estimate, double se) {
    IdentifiedDerivative d;
    d.imu = "ideal"; d.method = "filter_error"; d.subset = "all"; d.axis = "Cl";
    d.derivative = name; d.identifiable = identifiable; d.estimate = estimate; d.std_error = se;
    d.true_value = -0.5; d.error_pct = identifiable ? 100.0 * (estimate + 0.5) / 0.5 : std::nan("");
    d.reason = identifiable ? "ok" : "not identifiable";
    return d;
  };
  r.rows = {row("Cl_p", true, -0.5, 0.01), row("Cl_r", false, 0.25, 0.125),
            row("Cl_da", false, std::nan(""), std::numeric_limits<double>::infinity())};
  auto cells_of = [](const std::string& csv) {
    std::vector<std::vector<std::string>> rows;
    std::stringstream in(csv);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::vector<std::string> cells;
      std::stringstream ls(line);
      for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
      rows.push_back(cells);
    }
    return rows;
  };
  const auto plain = cells_of(identify_csv(r));
  const auto all = cells_of(identify_csv(r, true));
  ASSERT_EQ(plain.size(), 3u);
  ASSERT_EQ(all.size(), 3u);
  // Columns: 3 estimate, 4 std_error, 6 error_pct, 7 identifiable.
  EXPECT_EQ(plain[0][3], "-0.5");
  EXPECT_EQ(all[0], plain[0]);
  EXPECT_EQ(plain[1][3], "");
  EXPECT_EQ(plain[1][4], "");
  EXPECT_EQ(all[1][3], "0.25");
  EXPECT_EQ(all[1][4], "0.125");
  EXPECT_EQ(all[1][6], "");
  EXPECT_EQ(all[1][7], "0");
  EXPECT_EQ(all[2][3], "");
  EXPECT_EQ(all[2][4], "");
  EXPECT_EQ(all[2], plain[2]);
}

// ---------------------------------------------------------------------------------------------
// 5. Command-line errors.

TEST(Identify, AlignmentPutsHeldAndDelayedSamplesBackOnTheRecordsTimeBase) {
  // A 1 Hz sine recorded every 5 ms through a chain that holds it 20 ms (the rig's tracker) or
  // samples every 10 ms and shows it 18.3 ms later (the RS-232C FOG): the recorded row at t is the
  // sine at S(t) (ChainTiming::sample_time). Aligned, the rows must follow the sine to within the
  // linear-interpolation bound ω²h²/8 of the sample spacing h; unaligned, they lag it by up to
  // a hold plus the latency.
  const double w = 2 * M_PI;
  std::vector<double> t;
  for (int k = 0; k <= 2000; ++k) t.push_back(0.005 * k);
  models::ChainTiming tracker;
  tracker.hold_s = 0.02;
  models::ChainTiming serial;
  serial.hold_s = 0.01;
  serial.after_s = 0.01 + 80.0 / 9600;
  for (const auto& [timing, h] : {std::pair{tracker, 0.02}, std::pair{serial, 0.01}}) {
    std::vector<double> rec(t.size());
    for (std::size_t k = 0; k < t.size(); ++k) rec[k] = std::sin(w * timing.sample_time(t[k]));
    const std::vector<double> al = align_to_sample_times(t, rec, timing);
    double err = 0, raw = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] < 0.05 || t[k] > t.back() - 0.05) continue;  // the ends are held, not interpolated
      err = std::max(err, std::fabs(al[k] - std::sin(w * t[k])));
      raw = std::max(raw, std::fabs(rec[k] - std::sin(w * t[k])));
    }
    EXPECT_LE(err, w * w * h * h / 8 * 1.001) << "hold " << timing.hold_s;
    EXPECT_GT(raw, 20 * err) << "hold " << timing.hold_s;
  }
  // No hold and no delay: the record unchanged.
  const std::vector<double> x = {1, 2, 3, 5, 8};
  EXPECT_EQ(align_to_sample_times({0, 0.005, 0.01, 0.015, 0.02}, x, models::ChainTiming{}), x);
}

TEST(Identify, BadDirectoriesPatternsAndVariantsAreInvalidArguments) {
  IdentifyOptions o;
  o.run_dir = "/nonexistent/wtsim-run";
  EXPECT_THROW(identify(o), std::invalid_argument);
  const std::string empty = temp_dir("empty");
  o.run_dir = empty;
  EXPECT_THROW(identify(o), std::invalid_argument);  // no manifest.json
  fs::remove_all(empty);

  const Scenario sc = load_scenario(kConfig, {"tunnel.turbulence.intensity_pct=0"});
  const std::string dir = fly(sc, {"21-1", "19-03"}, {"ideal"}, 1, "errs");
  o.run_dir = dir;
  o.out_dir = dir + "/identify";
  o.input_ranking = false;
  o.method = IdentifyMethod::equation_error;
  o.case_patterns = {"99-*"};
  EXPECT_THROW(identify(o), std::invalid_argument);
  o.case_patterns = {"21-1"};  // a static case: no test input to identify from
  EXPECT_THROW(identify(o), std::invalid_argument);
  o.case_patterns = {};
  o.imus = {"conventional"};  // not flown
  EXPECT_THROW(identify(o), std::invalid_argument);
  o.imus = {};
  const IdentifyResult r = identify(o);  // the manifest names the config
  EXPECT_FALSE(r.rows.empty());
  EXPECT_TRUE(fs::is_regular_file(dir + "/identify/identify.csv"));
  fs::remove_all(dir);
}

// The run's own configuration (README "Studies"): identify reads DIR/config.resolved.yaml, so its
// true values are those the run flew, here an overlay's Cm_q scaled by 0.7, even once the overlay
// file is gone.
TEST(Identify, TrueValuesAreThoseOfTheRunDirectorysResolvedConfig) {
  const std::string work = temp_dir("overlay");
  const std::string study = work + "/study.yaml";
  std::ofstream(study) << "include: [" << kConfig << "]\n"
                       << "overrides:\n  aero.derivatives.Cm_q: {scale: 0.7}\n  tunnel.turbulence.intensity_pct: 0\n";
  const Scenario sc = load_scenario(study);
  const double want = 0.7 * load_scenario(kConfig).plant.aero.d.Cm_q;
  ASSERT_DOUBLE_EQ(sc.plant.aero.d.Cm_q, want);
  const std::string dir = fly(sc, {"19-03"}, {"ideal"}, 1, "overlay-run");
  fs::remove_all(work);
  IdentifyOptions o;
  o.run_dir = dir;
  o.out_dir = dir + "/identify";
  o.input_ranking = false;
  o.method = IdentifyMethod::equation_error;
  const IdentifyResult r = identify(o);
  for (const std::string& w : r.warnings) EXPECT_EQ(w.find("config"), std::string::npos) << w;
  const auto rows = by_name(r, "ideal", "equation_error");
  ASSERT_TRUE(rows.count("Cm_q"));
  EXPECT_DOUBLE_EQ(rows.at("Cm_q")->true_value, want);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace wtsim::sim

namespace wtsim::sim {
namespace {

// A batch flown with several global seeds (runs/<case>__<imu>__s<seed>.csv): each seed is a record
// of its own, so the fit of two seeds has the samples of both, twice the one seed's (the records of
// a case are equally long whatever the seed), and the seed is not taken for part of the variant.
TEST(Identify, MultiSeedDirectoriesGiveEachSeedARecord) {
  const Scenario sc = load_scenario(kConfig);
  BatchOptions bo;
  bo.out_dir = temp_dir("seeds");
  bo.case_patterns = {"19-03"};
  bo.imus = {"ideal"};
  bo.seed_count = 2;
  bo.jobs = 2;
  ASSERT_EQ(run_batch(sc, bo).exit_code, 0);
  ASSERT_TRUE(fs::exists(bo.out_dir + "/runs/19-03__ideal__s2.csv"));
  const std::string one = fly(sc, {"19-03"}, {"ideal"}, 1, "seed1");
  const IdentifyResult r2 = identify_dir(sc, bo.out_dir, IdentifyMethod::equation_error);
  const IdentifyResult r1 = identify_dir(sc, one, IdentifyMethod::equation_error);
  const auto a = by_name(r2, "ideal", "equation_error"), b = by_name(r1, "ideal", "equation_error");
  ASSERT_TRUE(a.count("Cm_alpha") && b.count("Cm_alpha"));
  EXPECT_EQ(a.at("Cm_alpha")->n_samples, 2 * b.at("Cm_alpha")->n_samples);
  for (const auto& d : r2.rows) EXPECT_EQ(d.imu, "ideal");
  fs::remove_all(bo.out_dir);
  fs::remove_all(one);
}

// Without turbulence the filter-error method has no process noise (σ = intensity V = 0), its
// steady-state gain vanishes (P = 0) and it is output error: the same estimates, started from
// output error's. The second computation is output_error itself. The property holds for any
// records; a sanitizer build (tests/sanitized.hpp) flies one case of each surface, from which
// output error identifies 19 derivatives (release build, 2026-12-25), in 38 s of that stage instead
// of 268 s for the 21 cases.
TEST(Identify, FilterErrorIsOutputErrorInStillAir) {
  const Scenario sc = load_scenario(kConfig, {"tunnel.turbulence.intensity_pct=0"});
  const std::vector<std::string> cases = test::kSanitized ? std::vector<std::string>{"19-03", "20-03", "23-01"} : kAllResponse;
  const std::string dir = fly(sc, cases, {"ideal"}, 1, "fe-still");
  const IdentifyResult r = identify_dir(sc, dir, IdentifyMethod::all);
  const auto oe = by_name(r, "ideal", "output_error"), fe = by_name(r, "ideal", "filter_error");
  ASSERT_EQ(fe.size(), oe.size());
  int compared = 0;
  for (const auto& [name, d] : oe) {
    if (!d->identifiable) continue;
    ASSERT_TRUE(fe.at(name)->identifiable) << name;
    // Within output error's own convergence: its iteration ends when a step gains less than 1e-6
    // per residual in log-likelihood, which leaves the weakly determined ones (CL_alphadot) up to
    // about 0.2 % of their value short of the optimum the filter-error iteration then goes on to.
    EXPECT_NEAR(fe.at(name)->estimate, d->estimate, 3e-3 * std::fabs(d->true_value)) << name;
    EXPECT_LE(std::fabs(fe.at(name)->error_pct), 1.0) << name;
    ++compared;
  }
  EXPECT_GE(compared, test::kSanitized ? 17 : 20);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace wtsim::sim
