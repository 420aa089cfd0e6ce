// The README's loop-gain block ("Loop-gain sensitivity") against what the build's `wtsim gains`
// prints on the default config: tools/readme_gains writes that block from the study's CSVs, and
// with --check fails when the README quotes a figure the current code no longer produces.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace {

TEST(Readme, GainsBlockIsWhatTheBuildPrints) {
  const std::string cmd = std::string("/usr/bin/python3 ") + WTSIM_SOURCE_DIR + "/tools/readme_gains --check --wtsim " +
                          WTSIM_BINARY + " 2>&1";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = pclose(p);
  EXPECT_EQ(WIFEXITED(st) ? WEXITSTATUS(st) : -1, 0) << out;
}

}  // namespace
