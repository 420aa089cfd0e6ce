// The command line: exit codes and messages as a user meets them.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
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

TEST(Cli, ReportFromASmallRun) {
  // The report generator on a two-case run: report.md with the findings and at least three PNGs.
  const std::string dir = ::testing::TempDir() + "wtsim_report_test";
  ASSERT_EQ(run("run --cases 20-03,21-2,21-4 --imu fog_analog,conventional --out " + dir).rc, 0);
  const Result r = run("report " + dir);
  ASSERT_EQ(r.rc, 0) << r.out;
  FILE* f = std::fopen((dir + "/report.md").c_str(), "r");
  ASSERT_NE(f, nullptr);
  std::string md;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, f)) md.append(buf, n);
  std::fclose(f);
  EXPECT_NE(md.find("Control ON stabilises"), std::string::npos);
  EXPECT_NE(md.find("staircase"), std::string::npos);
  int pngs = 0;
  for (const char* name : {"response_20-03.png", "off_on_21-2.png", "alpha_sweep.png"}) {
    FILE* p = std::fopen((dir + "/figures/" + name).c_str(), "rb");
    if (p) {
      unsigned char sig[8] = {0};
      if (std::fread(sig, 1, 8, p) == 8 && sig[0] == 0x89 && sig[1] == 'P') ++pngs;
      std::fclose(p);
    }
  }
  EXPECT_EQ(pngs, 3);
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
