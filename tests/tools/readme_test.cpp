// The documentation's tables of figures against what the current code prints
// (tools/readme_tables.py, run on README.md and on every docs/*.md file that holds a table marker):
// a change that moves a figure the documentation quotes fails here until the tables are
// regenerated. Labelled `docs` (tests/CMakeLists.txt): the sanitizer stage leaves it to the
// release build, since it checks figures, not memory.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// docs/*.md, relative to the source tree, sorted.
std::vector<std::string> docs_files() {
  std::vector<std::string> out;
  const fs::path dir = fs::path(WTSIM_SOURCE_DIR) / "docs";
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".md") out.push_back("docs/" + e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Readme, TablesAreWhatTheCodePrints) {
  std::string files = "README.md";
  for (const auto& f : docs_files())
    if (read(fs::path(WTSIM_SOURCE_DIR) / f).find("<!-- table:") != std::string::npos) files += " " + f;
  const std::string cmd = std::string("cd ") + WTSIM_SOURCE_DIR + " && python3 tools/readme_tables.py " +
                          WTSIM_BINARY + " " + files + " --check 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = pclose(p);
  ASSERT_TRUE(WIFEXITED(st)) << out;
  EXPECT_EQ(WEXITSTATUS(st), 0) << files << "\n" << out;
}

// The README is the guide; everything else is under docs/, and the README's "Documentation"
// index links each file there, so none is unreachable.
TEST(Readme, LinksEveryDocsFile) {
  const std::string readme = read(fs::path(WTSIM_SOURCE_DIR) / "README.md");
  ASSERT_FALSE(readme.empty());
  const auto files = docs_files();
  EXPECT_FALSE(files.empty());
  for (const auto& f : files) EXPECT_NE(readme.find("](" + f), std::string::npos) << f << " is not linked from README.md";
}

}  // namespace
