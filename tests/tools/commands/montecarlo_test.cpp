// `wtsim montecarlo`: a sample's row does not depend on the batch it is flown in, a zero-width
// dispersion flies the nominal run of the sample's noise seed, and --stability-only gives what
// `wtsim stability` gives at the drawn parameters.
#include <signal.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/tools/run_cli.hpp"

namespace wtsim::test {
namespace {

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::string c;
  for (std::istringstream l(line); std::getline(l, c, ',');) f.push_back(c);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}

std::string write_dispersions(const std::string& name, const std::string& body) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << body;
  return path;
}

const char* const kDisp =
    "dispersions:\n"
    "  - {key: aero.derivatives.Cm_q, normal: {sigma_pct: 20}}\n"
    "  - {key: aero.derivatives.Cm_alpha, uniform: {pct: 10}}\n"
    "  - {key: cables.front.pretension_N, normal: {sigma_pct: 5}}\n";

TEST(MontecarloCommand, AShardsSamplesAreTheFullRunsRowsByteForByte) {
  const std::string disp = write_dispersions("wtsim_mc_disp.yaml", kDisp);
  const std::string full = scratch_dir("wtsim_mc_full"), part = scratch_dir("wtsim_mc_part");
  const std::string args = "montecarlo --quiet --dispersions " + disp + " --samples 8 --cases 19-03 --imu fog_analog ";
  ASSERT_EQ(run_cli(args + "--jobs 2 --out " + full).rc, 0);
  ASSERT_EQ(run_cli(args + "--shard 2/4 --out " + part).rc, 0);
  const auto a = lines(file_bytes(full + "/samples.csv")), b = lines(file_bytes(part + "/samples.csv"));
  ASSERT_EQ(a.size(), 9u);  // header and 8 samples
  ASSERT_EQ(b.size(), 3u);  // header and samples 1, 5
  EXPECT_EQ(b[0], a[0]);
  EXPECT_EQ(b[1], a[2]);
  EXPECT_EQ(b[2], a[6]);
  // Different samples drew different values (else the dispersion did nothing).
  EXPECT_NE(split(a[1])[1], split(a[2])[1]);
  // The figures and the report, from the files (python3-matplotlib from tools/setup).
  EXPECT_EQ(file_bytes(full + "/mc_hist_q_settled_rms_deg_s.png").substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(file_bytes(full + "/mc_tornado_q_settled_rms_deg_s.png").substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_NE(file_bytes(full + "/report.md").find("## q_settled_rms_deg_s"), std::string::npos);
}

TEST(MontecarloCommand, AZeroWidthDispersionFliesTheNominalRunOfTheSamplesSeed) {
  // Cm_q's nominal, -1.15 per rad (config/aero.yaml), as the only dispersion, of zero width.
  const std::string disp = write_dispersions(
      "wtsim_mc_zero.yaml", "dispersions:\n  - {key: aero.derivatives.Cm_q, uniform: {low: -1.15, high: -1.15}}\n");
  const std::string mc = scratch_dir("wtsim_mc_zero"), run = scratch_dir("wtsim_mc_zero_run");
  ASSERT_EQ(run_cli("montecarlo --quiet --dispersions " + disp + " --samples 2 --cases 19-03 --imu fog_analog --reference ideal --out " + mc).rc, 0);
  const auto rows = lines(file_bytes(mc + "/samples.csv"));
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t k = 1; k <= 2; ++k) {
    const auto f = split(rows[k]);
    const auto head = split(rows[0]);
    std::size_t seed_col = 0;
    for (std::size_t i = 0; i < head.size(); ++i)
      if (head[i] == "seed") seed_col = i;
    const std::string seed = f[seed_col];
    const std::string dir = run + "_" + std::to_string(k);
    ASSERT_EQ(run_cli("run --quiet --cases 19-03 --imu fog_analog --no-history --seed " + seed + " --out " + dir).rc, 0);
    const auto summary = lines(file_bytes(dir + "/summary.csv"));
    ASSERT_EQ(summary.size(), 2u);
    // The sample's row after `sample` and the drawn value is the summary row itself (with
    // --reference ideal, as `run` flies its ideal reference, diff_vs_ideal_deg_s included).
    const std::string tail = rows[k].substr(rows[k].find(',', rows[k].find(',') + 1) + 1);
    EXPECT_EQ(tail, summary[1]) << "sample " << k - 1;
  }
}

TEST(MontecarloCommand, StabilityOnlyIsWtsimStabilityAtTheDrawnParameters) {
  const std::string disp = write_dispersions("wtsim_mc_stab.yaml", kDisp);
  const std::string mc = scratch_dir("wtsim_mc_stab");
  ASSERT_EQ(run_cli("montecarlo --quiet --dispersions " + disp +
                    " --samples 2 --stability-only --wind 35 --imu fog_analog --out " + mc).rc, 0);
  const auto rows = lines(file_bytes(mc + "/samples.csv"));
  const auto head = split(rows.at(0));
  std::map<std::string, std::size_t> at;
  for (std::size_t i = 0; i < head.size(); ++i) at[head[i]] = i;
  int checked = 0;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const auto f = split(rows[r]);
    if (f[at["sample"]] != "1" || f[at["sas"]] != "on" || f[at["model"]] != "continuous") continue;
    // The same parameters through --set (samples.csv prints 9 digits: the damping agrees to ~1e-7).
    const CliResult s = run_cli("stability --quiet --wind 35 --imu fog_analog --format csv --set aero.derivatives.Cm_q=" +
                                f[at["aero.derivatives.Cm_q"]] + " --set aero.derivatives.Cm_alpha=" +
                                f[at["aero.derivatives.Cm_alpha"]] + " --set cables.front.pretension_N=" +
                                f[at["cables.front.pretension_N"]]);
    ASSERT_EQ(s.rc, 0) << s.out;
    double least = 1e9;
    for (const auto& l : lines(s.out)) {
      const auto g = split(l);
      if (g.size() < 8 || g[0] != "on" || g[1] != "continuous") continue;
      if (g[7].find("surge") != std::string::npos || g[7].find("cable") != std::string::npos) continue;
      least = std::min(least, std::stod(g[6]));
    }
    EXPECT_NEAR(std::stod(f[at["min_damping"]]), least, 1e-5);
    ++checked;
  }
  EXPECT_EQ(checked, 1);
  EXPECT_NE(file_bytes(mc + "/mc_summary.csv").find("p_stable"), std::string::npos);
}

}  // namespace
}  // namespace wtsim::test

namespace wtsim::test {
namespace {

TEST(MontecarloCommand, FourShardsThroughGnuParallelMergeIntoTheSingleMachinesFiles) {
  // As docs/analysis.md "Monte Carlo" runs a study on a cluster: N shards in any order and place,
  // then `wtsim merge`. GNU parallel is installed by tools/setup.
  const std::string disp = write_dispersions("wtsim_mc_par.yaml", kDisp);
  const std::string full = scratch_dir("wtsim_mc_par_full"), merged = scratch_dir("wtsim_mc_par_merged");
  const std::string shards = scratch_dir("wtsim_mc_par_shards");
  const std::string args = "--quiet --dispersions " + disp + " --samples 12 --cases 19-03 --imu fog_analog";
  ASSERT_EQ(run_cli("montecarlo " + args + " --jobs 2 --out " + full).rc, 0);
  const std::string cmd = std::string("parallel -j 2 ") + WTSIM_BINARY + " montecarlo " + args + " --shard {}/4 --out " +
                          shards + "/s{} ::: 1 2 3 4 > /dev/null 2>&1 && echo ran";
  FILE* p = popen(("cd " + std::string(WTSIM_SOURCE_DIR) + " && " + cmd).c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[64] = {};
  const bool ran = std::fgets(buf, sizeof buf, p) != nullptr && std::string(buf).rfind("ran", 0) == 0;
  pclose(p);
  ASSERT_TRUE(ran) << "GNU parallel did not run the shards (tools/setup installs it): " << cmd;
  const CliResult m = run_cli("merge " + shards + "/s1 " + shards + "/s2 " + shards + "/s3 " + shards + "/s4 --out " + merged);
  ASSERT_EQ(m.rc, 0) << m.out;
  for (const char* f : {"samples.csv", "mc_summary.csv", "sensitivity.csv", "montecarlo.json"}) {
    const std::string a = file_bytes(full + "/" + f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == file_bytes(merged + "/" + f)) << f << " differs from the single machine's";
  }
  // A shard missing is refused, nothing written.
  const std::string bad = scratch_dir("wtsim_mc_par_bad");
  const CliResult r = run_cli("merge " + shards + "/s1 " + shards + "/s2 " + shards + "/s4 --out " + bad);
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("shard 3/4 missing"), std::string::npos) << r.out;
  EXPECT_EQ(file_bytes(bad + "/samples.csv"), "");
}

/// The pids of the processes running tools/plots/montecarlo.py on directory `dir` (from /proc).
std::vector<int> plot_scripts_on(const std::string& dir) {
  std::vector<int> pids;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = file_bytes(e.path().string() + "/cmdline");
    for (char& c : cmd)
      if (c == '\0') c = ' ';
    if (cmd.find("tools/plots/montecarlo.py") != std::string::npos && cmd.find(dir) != std::string::npos)
      pids.push_back(std::stoi(name));
  }
  return pids;
}

TEST(MontecarloCommand, TheFiguresStartedInAdvanceAreTheScriptsOwn) {
  // The command starts its figures' script with the study (PlotInAdvance) and lets it draw at
  // the end: the same PNG and report.md (but for the directory it names) as the script run by
  // hand on the same files afterwards.
  const std::string disp = write_dispersions("wtsim_mc_fig.yaml", kDisp);
  const std::string mc = scratch_dir("wtsim_mc_fig"), again = scratch_dir("wtsim_mc_fig_again");
  const CliResult r = run_cli("montecarlo --quiet --dispersions " + disp + " --samples 20 --stability-only --wind 35 --imu fog_analog --out " + mc);
  ASSERT_EQ(r.rc, 0) << r.out;
  std::filesystem::create_directories(again);
  for (const char* f : {"samples.csv", "mc_summary.csv", "montecarlo.json"})
    std::filesystem::copy_file(mc + "/" + f, again + "/" + f);
  const std::string cmd = "/usr/bin/python3 " + std::string(WTSIM_SOURCE_DIR) + "/tools/plots/montecarlo.py " + again +
                          " q_settled_rms_deg_s > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string png = file_bytes(mc + "/mc_hist_min_damping.png");
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_TRUE(png == file_bytes(again + "/mc_hist_min_damping.png"));
  EXPECT_FALSE(file_bytes(mc + "/report.md").empty());
  std::string report = file_bytes(again + "/report.md");  // which names its directory
  for (std::size_t at = report.find(again); at != std::string::npos; at = report.find(again, at))
    report.replace(at, again.size(), mc);
  EXPECT_EQ(file_bytes(mc + "/report.md"), report);
}

TEST(MontecarloCommand, AFailedStudyLeavesNeitherFigureNorScript) {
  // A dispersion of an unknown key fails inside the study, after the script has started: exit 2,
  // no figure, and the script ended and reaped before the command exits.
  const std::string disp = write_dispersions("wtsim_mc_figbad.yaml", "- {key: aero.derivatives.no_such, normal: {sigma: 1}}\n");
  const std::string mc = scratch_dir("wtsim_mc_figbad");
  const CliResult r = run_cli("montecarlo --quiet --dispersions " + disp + " --samples 20 --stability-only --wind 35 --imu fog_analog --out " + mc);
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_EQ(file_bytes(mc + "/mc_hist_min_damping.png"), "");
  EXPECT_TRUE(plot_scripts_on(mc).empty());
}

TEST(MontecarloCommand, AScriptEndedBeforeItsDataIsRunAgain) {
  // The script started in advance killed while the study runs: the command draws the figures
  // with a new one at the end, exit 0.
  const std::string disp = write_dispersions("wtsim_mc_figkill.yaml", kDisp);
  const std::string mc = scratch_dir("wtsim_mc_figkill");
  auto run = std::async(std::launch::async, [&] {
    return run_cli("montecarlo --quiet --dispersions " + disp + " --samples 400 --stability-only --wind 35 --imu fog_analog --jobs 1 --out " + mc);
  });
  bool killed = false;
  while (!killed && run.wait_for(std::chrono::milliseconds(2)) != std::future_status::ready)
    for (int pid : plot_scripts_on(mc)) killed = ::kill(pid, SIGKILL) == 0 || killed;
  const CliResult r = run.get();
  ASSERT_TRUE(killed) << "the study ended before its script was seen";
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_EQ(file_bytes(mc + "/mc_hist_min_damping.png").substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_FALSE(file_bytes(mc + "/report.md").empty());
}

}  // namespace
}  // namespace wtsim::test
