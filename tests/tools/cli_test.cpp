// The command line: exit codes and messages as a user meets them.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <vector>
#include <string>

namespace {

struct Result { int rc; std::string out; };

Result run(const std::string& args) {
  const std::string cmd = std::string("cd ") + WTSIM_SOURCE_DIR + " && " + WTSIM_BINARY + " " + args + " 2>&1";
  Result r{0, ""};
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

TEST(Cli, VersionAndHelp) {
  EXPECT_EQ(run("--version").rc, 0);
  const Result h = run("--help");
  EXPECT_EQ(h.rc, 0);
  EXPECT_NE(h.out.find("run"), std::string::npos);
  EXPECT_NE(h.out.find("trim"), std::string::npos);
  EXPECT_EQ(run("run --help").rc, 0);
}

TEST(Cli, AFullStandardOutputIsAFailureWithAMessage) {
  // /dev/full takes no byte (ENOSPC): trim's YAML, spec's table and the calibration record are
  // lost, so the command must not exit 0, and must say why on stderr (which stays a pipe here).
  for (const char* args : {"trim --wind 35", "spec --imu ideal", "calibrate --simulate fog_analog"}) {
    const std::string cmd = std::string("cd ") + WTSIM_SOURCE_DIR + " && " + WTSIM_BINARY + " " + args +
                            " 2>&1 >/dev/full";
    Result r{0, ""};
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::array<char, 4096> buf;
    while (fgets(buf.data(), buf.size(), p)) r.out += buf.data();
    const int st = pclose(p);
    r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    EXPECT_EQ(r.rc, 1) << args << ": " << r.out;
    EXPECT_NE(r.out.find("cannot write the results to standard output"), std::string::npos)
        << args << ": " << r.out;
  }
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run("--no-such-option").rc, 2);
  EXPECT_EQ(run("run --jobs 0").rc, 2);
  const Result c = run("run --cases 99-99 --out /tmp/wtsim-cli-test");
  EXPECT_EQ(c.rc, 2);
  EXPECT_NE(c.out.find("99-99"), std::string::npos);
  const Result i = run("run --imu nosuch --out /tmp/wtsim-cli-test");
  EXPECT_EQ(i.rc, 2);
  EXPECT_NE(i.out.find("nosuch"), std::string::npos);
}

TEST(Cli, ConfigErrorExitsTwoNamingTheKey) {
  const Result r = run("trim --wind 35 --set airframe.mass_kg=-3");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.out.find("airframe.mass_kg"), std::string::npos);
  EXPECT_NE(r.out.find("-3"), std::string::npos);
}

TEST(Cli, TrimPrintsYaml) {
  const Result r = run("trim --wind 35");
  EXPECT_EQ(r.rc, 0);
  for (const char* k : {"wind_mps:", "alpha_deg:", "theta_deg:", "de_deg:", "da_deg:", "dr_deg:", "x_m:", "y_m:",
                        "z_m:", "T_front_N:", "T_rear_N:", "residual_max:"})
    EXPECT_NE(r.out.find(k), std::string::npos) << k;
}

}  // namespace

namespace {

std::string read_text(const std::string& path) {
  std::string s;
  if (FILE* f = std::fopen(path.c_str(), "rb")) {
    char buf[65536];
    while (std::size_t n = std::fread(buf, 1, sizeof buf, f)) s.append(buf, n);
    std::fclose(f);
  }
  return s;
}

/// The verdict line of report.md's "Finding n:" section ("" when there is none).
std::string verdict_of(const std::string& md, int n) {
  const std::size_t a = md.find("Finding " + std::to_string(n) + ":");
  if (a == std::string::npos) return "";
  const std::size_t next = md.find("Finding " + std::to_string(n + 1) + ":", a);
  const std::size_t v = md.find("Verdict: ", a);
  if (v == std::string::npos || v > next) return "";
  return md.substr(v + 9, md.find('\n', v) - v - 9);
}

/// True when PATH starts with the PNG signature.
bool is_png(const std::string& path) {
  const std::string s = read_text(path);
  return s.size() > 8 && s.compare(0, 4, "\x89PNG") == 0;
}

TEST(Cli, ReportFromASmallRun) {
  // The report generator on a one-seed run: report.md with a section per finding and at least
  // three PNGs. One seed gives no paired interval, so every finding that compares IMUs over seeds
  // is not evaluated and says so. Each response and OFF->ON case has the memo pair's figure and,
  // ideal being flown too, a figure of the other variants, both listed in report.md.
  const std::string dir = ::testing::TempDir() + "wtsim_report_test";
  std::filesystem::remove_all(dir);  // no figure left from an earlier run
  ASSERT_EQ(run("run --cases 20-03,21-2,21-4 --imu fog_analog,conventional,ideal --out " + dir).rc, 0);
  const Result r = run("report " + dir);
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string md = read_text(dir + "/report.md");
  ASSERT_FALSE(md.empty());
  for (int n = 1; n <= 5; ++n) EXPECT_NE(md.find("Finding " + std::to_string(n) + ":"), std::string::npos) << n;
  EXPECT_EQ(verdict_of(md, 1), "not evaluated (fewer than 2 seeds (run with --seeds N, N >= 2))");
  EXPECT_EQ(verdict_of(md, 3).rfind("not evaluated", 0), 0u) << verdict_of(md, 3);
  for (const char* name : {"response_20-03.png", "response_20-03_variants.png", "off_on_21-2.png",
                           "off_on_21-2_variants.png", "alpha_sweep.png"}) {
    EXPECT_TRUE(is_png(dir + "/figures/" + name)) << name;
    EXPECT_NE(md.find(std::string("](figures/") + name + ")"), std::string::npos) << name;
  }
  EXPECT_EQ(md.find("was not flown here"), std::string::npos);
}

TEST(Cli, ReportWithoutTheMemoPairDrawsWhatWasFlown) {
  // Only the ideal IMU: no pair figure, the variants figure of each case, a note that the pair was
  // not flown, exit 0; and the same run gives the same bytes (no time or version in the PNG).
  const std::string dir = ::testing::TempDir() + "wtsim_report_ideal_test";
  std::filesystem::remove_all(dir);  // no figure left from an earlier run
  ASSERT_EQ(run("run --cases 20-03,21-2 --imu ideal --out " + dir).rc, 0);
  ASSERT_EQ(run("report " + dir).rc, 0);
  EXPECT_FALSE(is_png(dir + "/figures/response_20-03.png"));
  EXPECT_FALSE(is_png(dir + "/figures/off_on_21-2.png"));
  EXPECT_TRUE(is_png(dir + "/figures/off_on_21-2_variants.png"));
  const std::string png = read_text(dir + "/figures/response_20-03_variants.png");
  ASSERT_TRUE(is_png(dir + "/figures/response_20-03_variants.png"));
  EXPECT_EQ(png.find("Software"), std::string::npos);
  EXPECT_NE(read_text(dir + "/report.md").find("was not flown here"), std::string::npos);
  ASSERT_EQ(run("report " + dir).rc, 0);
  EXPECT_EQ(read_text(dir + "/figures/response_20-03_variants.png"), png);
}

TEST(Findings, VerdictsOnTheDefaultConfig) {
  // The memo's five findings as report.md decides them (tools/plots/findings.py states each
  // rule) on the fewest runs that evaluate all five: 19-03 (findings 3, 4), the rudder 3211 20-03
  // (2), the three static OFF->ON cases (1), with the FOG, its remedy and the reference, over
  // seeds 1-3 as the acceptance directory flies them. A change that loses a finding fails here.
  const std::string dir = ::testing::TempDir() + "wtsim_verdicts_test";
  ASSERT_EQ(run("run --cases 19-03,20-03,21-1,21-2,21-3 --imu conventional,fog_analog,fog_14bit_1ms --seeds 3 "
                "--jobs 2 --no-history --out " + dir).rc, 0);
  const Result r = run("report " + dir);
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string md = read_text(dir + "/report.md");
  for (int n : {1, 2, 3, 4, 5}) EXPECT_EQ(verdict_of(md, n), "reproduced") << "finding " << n;
}

TEST(Cli, ReportHasAnAhrsSectionFromTheDirectory) {
  // The AHRS section (tools/plots/ahrs.py) on two cases and two seeds of the AHRS variants and
  // their VG twin: a verdict per pair, the error split, and the drift's share b τ from the run's
  // own configuration: fog_ahrs's Gauss-Markov σ 0.00278 deg/s (10 deg/h) times its τ of 5 s is
  // 0.0139 deg (config/sensors.yaml).
  const std::string dir = ::testing::TempDir() + "wtsim_report_ahrs_test";
  std::filesystem::remove_all(dir);
  ASSERT_EQ(run("run --cases 19-03,21-4 --imu fog_analog,fog_ahrs,fog_ahrs_14bit_1ms,ahrs_ideal_imu,ahrs_ideal_imu_at_cm "
                "--seeds 2 --jobs 2 --no-history --out " + dir).rc, 0);
  const Result r = run("report " + dir);
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string md = read_text(dir + "/report.md");
  const std::size_t at = md.find("## AHRS");
  ASSERT_NE(at, std::string::npos);
  const std::string sec = md.substr(at, md.find("\n## ", at + 1) - at);
  const std::size_t pair = sec.find("- `fog_ahrs` against `fog_analog`");
  ASSERT_NE(pair, std::string::npos) << sec;
  EXPECT_TRUE(sec.compare(sec.find("**", pair), 11, "**as well**") == 0 ||
              sec.compare(sec.find("**", pair), 15, "**not as well**") == 0) << sec;
  EXPECT_NE(sec.find("its VG twin `fog_14bit_1ms` was not flown here"), std::string::npos) << sec;
  EXPECT_NE(sec.find("the OFG-3's drift (Table 2's ±10 deg/h): 0.0139 deg"), std::string::npos) << sec;
  EXPECT_NE(sec.find("Dominant: "), std::string::npos) << sec;
}

TEST(Cli, SweepWritesCsvAndHeatMap) {
  const std::string dir = ::testing::TempDir() + "wtsim_sweep_test";
  const Result r = run("sweep --case 20-07 --base fog_analog --bits 8,14 --update-ms 5 --seeds 2 --out " + dir);
  ASSERT_EQ(r.rc, 0) << r.out;
  FILE* f = std::fopen((dir + "/sweep.csv").c_str(), "r");
  ASSERT_NE(f, nullptr);
  int lines = 0;
  char buf[1024];
  while (std::fgets(buf, sizeof buf, f)) ++lines;
  std::fclose(f);
  EXPECT_EQ(lines, 3) << "header and one row per combination";
  EXPECT_EQ(run("sweep --bits 1 --out " + dir).rc, 2) << "bad --bits is a usage error";
}

}  // namespace

namespace {

std::vector<std::vector<std::string>> csv_lines(const std::string& text) {
  std::vector<std::vector<std::string>> out;
  std::string line;
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t end = text.find('\n', at);
    line = text.substr(at, end - at);
    at = end == std::string::npos ? text.size() : end + 1;
    std::vector<std::string> f;
    for (std::size_t a = 0;;) {  // no quoted commas in these rows (every message is empty)
      const std::size_t c = line.find(',', a);
      f.push_back(line.substr(a, c - a));
      if (c == std::string::npos) break;
      a = c + 1;
    }
    out.push_back(f);
  }
  return out;
}

TEST(Cli, SeedsFlyEachRunPerSeedAndCompareInPairs) {
  const std::string dir = ::testing::TempDir() + "wtsim_seeds_test";
  const std::string args = "run --cases 19-03,20-07 --imu conventional,fog_analog --seed 7 ";
  ASSERT_EQ(run(args + "--out " + dir + "/one").rc, 0);
  const Result r3 = run(args + "--seeds 3 --jobs 2 --out " + dir + "/j2");
  ASSERT_EQ(r3.rc, 0) << r3.out;
  ASSERT_EQ(run(args + "--seeds 3 --jobs 1 --out " + dir + "/j1").rc, 0);

  const auto one = csv_lines(read_text(dir + "/one/summary.csv"));
  const auto three = csv_lines(read_text(dir + "/j2/summary.csv"));
  ASSERT_EQ(one.size(), 1u + 4);
  ASSERT_EQ(three.size(), 1u + 3 * 4);
  EXPECT_EQ(three[0][2], "seed");
  for (std::size_t i = 1; i < three.size(); ++i) {
    EXPECT_EQ(three[i][0], one[1 + (i - 1) / 3][0]);  // case, IMU, then the global seeds 7, 8, 9
    EXPECT_EQ(three[i][1], one[1 + (i - 1) / 3][1]);
    EXPECT_EQ(three[i][2], std::to_string(7 + (i - 1) % 3));
  }
  EXPECT_FALSE(read_text(dir + "/j2/runs/20-07__fog_analog__s9.csv").empty());
  EXPECT_TRUE(read_text(dir + "/j2/runs/20-07__fog_analog.csv").empty());
  EXPECT_FALSE(read_text(dir + "/one/runs/20-07__fog_analog.csv").empty());

  const auto cmp = csv_lines(read_text(dir + "/j2/comparison.csv"));
  ASSERT_GT(cmp.size(), 1u);
  ASSERT_EQ(cmp[0].size(), 11u);
  bool found = false;
  for (const auto& row : cmp)
    if (row[0] == "19-03" && row[1] == "peak_q_deg_s") {
      found = true;
      EXPECT_EQ(row[2], "fog_analog");
      EXPECT_EQ(row[3], "conventional");
      EXPECT_EQ(row[4], "3");
      const double diff = std::stod(row[7]), lo = std::stod(row[8]), hi = std::stod(row[9]), p = std::stod(row[10]);
      EXPECT_LT(lo, diff);
      EXPECT_GT(hi, diff);
      EXPECT_GE(p, 0.0);
      EXPECT_LE(p, 1.0);
    }
  EXPECT_TRUE(found);

  // Same seeds, same bytes, whatever --jobs.
  for (const char* f : {"summary.csv", "comparison.csv", "runs/19-03__conventional__s8.csv"})
    EXPECT_TRUE(read_text(dir + "/j1/" + f) == read_text(dir + "/j2/" + f)) << f;
}

TEST(Cli, ReferenceNotFlownWritesNoComparisonAndShardsOfOtherSeedsDoNotMerge) {
  const std::string dir = ::testing::TempDir() + "wtsim_reference_test";
  const Result r = run("run --cases 20-07 --imu ideal,fog_analog --out " + dir + "/noref");
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("\"conventional\" was not flown"), std::string::npos) << r.out;
  EXPECT_TRUE(read_text(dir + "/noref/comparison.csv").empty());
  // With --reference ideal it is flown.
  ASSERT_EQ(run("run --cases 20-07 --imu ideal,fog_analog --reference ideal --out " + dir + "/ref").rc, 0);
  EXPECT_FALSE(read_text(dir + "/ref/comparison.csv").empty());

  const std::string a = "run --cases 20-07 --imu ideal,fog_analog --reference ideal ";
  ASSERT_EQ(run(a + "--seeds 2 --shard 1/2 --out " + dir + "/s1").rc, 0);
  ASSERT_EQ(run(a + "--seeds 3 --shard 2/2 --out " + dir + "/s2").rc, 0);
  const Result m = run("merge " + dir + "/s1 " + dir + "/s2 --out " + dir + "/m");
  EXPECT_EQ(m.rc, 2);
  EXPECT_NE(m.out.find("seeds: expected 2"), std::string::npos) << m.out;
  // Shards of one batch merge, and merge writes the comparison the unsharded run writes.
  ASSERT_EQ(run(a + "--seeds 2 --shard 2/2 --out " + dir + "/s2b").rc, 0);
  ASSERT_EQ(run(a + "--seeds 2 --out " + dir + "/whole").rc, 0);
  ASSERT_EQ(run("merge " + dir + "/s1 " + dir + "/s2b --out " + dir + "/m2").rc, 0);
  EXPECT_TRUE(read_text(dir + "/s1/comparison.csv").empty()) << "a shard writes no comparison";
  const std::string whole = read_text(dir + "/whole/comparison.csv");
  EXPECT_FALSE(whole.empty());
  EXPECT_TRUE(read_text(dir + "/m2/comparison.csv") == whole);
}


TEST(Cli, GainsWritesItsTablesAndFigureAndSkipsOnlyTheFigureWithoutMatplotlib) {
  const std::string dir = ::testing::TempDir() + "wtsim_gains_test";
  const Result r = run("gains --scales 3,1 --imu fog_analog --out " + dir + "/a");
  ASSERT_EQ(r.rc, 0) << r.out;
  // One row per scale x imu x clock x loop: 2 scales x (ideal: given; fog_analog: mean, worst) x 3 loops.
  const auto rows = csv_lines(read_text(dir + "/a/gains.csv"));
  ASSERT_EQ(rows.size(), 1u + 2 * 3 * 3);
  for (const char* col : {"gain_scale", "imu", "clock", "loop", "gain_margin_db", "phase_margin_deg", "delay_margin_ms",
                          "crossover_hz", "min_governed_damping", "min_governed_mode", "min_governed_freq_hz"})
    EXPECT_NE(std::find(rows[0].begin(), rows[0].end(), col), rows[0].end()) << col;
  EXPECT_EQ(rows[1][1], "1") << "scales sorted ascending";
  const auto summary = csv_lines(read_text(dir + "/a/gains_summary.csv"));
  ASSERT_EQ(summary.size(), 2u) << "header and fog_analog";
  EXPECT_NE(read_text(dir + "/a/gains_summary.csv").find("not reached up to s=3"), std::string::npos);
  EXPECT_NE(r.out.find("not reached up to s=3"), std::string::npos) << r.out;
  EXPECT_TRUE(is_png(dir + "/a/gains.png"));

  // A matplotlib that cannot be imported: the tables are written, the figure skipped with a note,
  // and no figure of an earlier study is left beside them.
  const std::string fake = dir + "/no_matplotlib/matplotlib";
  ASSERT_EQ(std::system(("mkdir -p " + fake + " && echo 'raise ImportError(\"test\")' > " + fake + "/__init__.py").c_str()), 0);
  const std::string cmd = std::string("cd ") + WTSIM_SOURCE_DIR + " && PYTHONPATH=" + dir + "/no_matplotlib " + WTSIM_BINARY +
                          " gains --scales 1 --imu fog_analog --out " + dir + "/a 2>&1";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = pclose(p);
  EXPECT_EQ(WIFEXITED(st) ? WEXITSTATUS(st) : -1, 0) << out;
  EXPECT_NE(out.find("figure skipped"), std::string::npos) << out;
  EXPECT_EQ(csv_lines(read_text(dir + "/a/gains.csv")).size(), 1u + 3 * 3);
  EXPECT_TRUE(read_text(dir + "/a/gains.png").empty()) << "a stale figure stayed";
}

}  // namespace
