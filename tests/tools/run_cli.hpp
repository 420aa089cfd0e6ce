#pragma once
// The wtsim binary run as a user runs it, from the source tree, stdout and stderr together.
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace wtsim::test {

struct CliResult {
  int rc = -1;  ///< exit code, −1 when killed by a signal
  std::string out;
};

inline CliResult run_cli(const std::string& args) {
  const std::string cmd = std::string("cd ") + WTSIM_SOURCE_DIR + " && " + WTSIM_BINARY + " " + args + " 2>&1";
  CliResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

/// A file's bytes ("" when it cannot be read).
inline std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh scratch directory under the test temp dir.
inline std::string scratch_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + name;
  std::system(("rm -rf '" + d + "'").c_str());
  return d;
}

}  // namespace wtsim::test
