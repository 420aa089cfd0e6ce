// `wtsim montecarlo`: a sample's row does not depend on the batch it is flown in, a zero-width
// dispersion flies the nominal run of the sample's noise seed, and --stability-only gives what
// `wtsim stability` gives at the drawn parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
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
