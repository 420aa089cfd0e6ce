// `wtsim stability`: the verdict lines agree with the rows the CSV prints: a block is stable exactly
// when no row is unstable, and its least-damped governed mode is the smallest damping among them.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/tools/run_cli.hpp"

namespace wtsim::test {
namespace {

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> f;
  std::string c;
  for (std::istringstream l(line); std::getline(l, c, ',');) f.push_back(c);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}

TEST(StabilityCommand, VerdictLinesFollowTheRows) {
  const CliResult csv = run_cli("stability --quiet --wind 35 --imu fog_analog --format csv");
  ASSERT_EQ(csv.rc, 0) << csv.out;
  std::istringstream in(csv.out);
  std::string line;
  std::getline(in, line);
  const auto head = fields(line);
  std::map<std::string, std::size_t> at;
  for (std::size_t i = 0; i < head.size(); ++i) at[head[i]] = i;
  ASSERT_TRUE(at.count("unstable")) << line;
  struct Block { bool unstable = false; double zeta = 1e9; };
  std::map<std::string, Block> blocks;  // by sas|model|imu|clock
  std::map<std::string, std::string> previous;
  while (std::getline(in, line)) {
    const auto f = fields(line);
    const std::string key = f[at["sas"]] + "|" + f[at["model"]] + "|" + f[at["imu"]] + "|" + f[at["clock"]];
    Block& b = blocks[key];
    b.unstable |= f[at["unstable"]] == "1";
    EXPECT_EQ(f[at["unstable"]] == "1", std::stod(f[at["real_1_s"]]) > 0) << line;
    const std::string& mode = f[at["mode"]];
    // Rows sorted by mode within a block.
    if (previous.count(key)) {
      EXPECT_LE(previous[key], mode) << line;
    }
    previous[key] = mode;
    if (mode.find("surge") == std::string::npos && mode.find("cable") == std::string::npos)
      b.zeta = std::min(b.zeta, std::stod(f[at["damping"]]));
  }
  ASSERT_GE(blocks.size(), 3u);
  const CliResult table = run_cli("stability --quiet --wind 35 --imu fog_analog");
  ASSERT_EQ(table.rc, 0) << table.out;
  int verdicts = 0;
  for (const auto& [key, b] : blocks) {
    // key: sas|model|imu|clock → the verdict's "sas <s>, <model>[ <imu> (<clock> clock phase)]".
    const auto p1 = key.find('|'), p2 = key.find('|', p1 + 1), p3 = key.find('|', p2 + 1);
    const std::string sas = key.substr(0, p1), model = key.substr(p1 + 1, p2 - p1 - 1),
                      imu = key.substr(p2 + 1, p3 - p2 - 1), clock = key.substr(p3 + 1);
    std::string what = "sas " + sas + ", " + model;
    if (model == "sampled") what += " " + imu + " (" + clock + " clock phase)";
    const auto v = table.out.find("verdict: " + what + ": ");
    ASSERT_NE(v, std::string::npos) << what << "\n" << table.out;
    const std::string verdict = table.out.substr(v, table.out.find('\n', v) - v);
    EXPECT_EQ(verdict.find(": stable;") != std::string::npos, !b.unstable) << verdict;
    char z[32];
    std::snprintf(z, sizeof z, "zeta %.3g ", b.zeta);
    EXPECT_NE(verdict.find(z), std::string::npos) << verdict << " (expected " << z << ")";
    ++verdicts;
  }
  EXPECT_EQ(verdicts, static_cast<int>(blocks.size()));
}

}  // namespace
}  // namespace wtsim::test
