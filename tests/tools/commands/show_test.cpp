// `wtsim show DIR`: summary.csv as a table a person reads: every run on a line, units in the head.
#include <gtest/gtest.h>

#include <string>

#include "tests/tools/run_cli.hpp"

namespace wtsim::test {
namespace {

TEST(ShowCommand, EveryRunOnALineAndAnUnknownColumnRefused) {
  const std::string d = scratch_dir("wtsim_show");
  ASSERT_EQ(run_cli("run --cases 19-03,20-07 --imu ideal,fog_analog --out " + d).rc, 0);
  CliResult r = run_cli("show " + d);
  ASSERT_EQ(r.rc, 0) << r.out;
  for (const char* s : {"19-03", "20-07", "fog_analog", "ideal"}) EXPECT_NE(r.out.find(s), std::string::npos) << s;
  // Identity columns named again are not repeated: the header holds "imu" once.
  r = run_cli("show " + d + " --columns case,imu,seed,osc_index_deg_s");
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string head = r.out.substr(0, r.out.find('\n'));
  EXPECT_EQ(head.find("imu"), head.rfind("imu")) << head;
  EXPECT_NE(head.find("osc_index"), std::string::npos) << head;
  r = run_cli("show " + d + " --columns no_such_column");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("no_such_column"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace wtsim::test
