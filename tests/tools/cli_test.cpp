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
