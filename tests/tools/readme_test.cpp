// The README's tables of figures against what the current code prints (tools/readme_tables.py):
// a change that moves a figure the README quotes fails here until the tables are regenerated.
// Labelled `docs` (tests/CMakeLists.txt): the sanitizer stage leaves it to the release build,
// since it checks figures, not memory.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>

namespace {

TEST(Readme, TablesAreWhatTheCodePrints) {
  const std::string cmd = std::string("cd ") + WTSIM_SOURCE_DIR + " && python3 tools/readme_tables.py " +
                          WTSIM_BINARY + " README.md --check 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = pclose(p);
  ASSERT_TRUE(WIFEXITED(st)) << out;
  EXPECT_EQ(WEXITSTATUS(st), 0) << out;
}

}  // namespace
