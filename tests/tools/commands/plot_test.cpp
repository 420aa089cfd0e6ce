// `wtsim plot RUN.csv`: a PNG of the named columns; a column the file lacks is a usage error
// before anything is drawn.
#include <gtest/gtest.h>

#include <string>

#include "tests/tools/run_cli.hpp"

namespace wtsim::test {
namespace {

TEST(PlotCommand, DrawsThePngOrNamesTheMissingColumn) {
  const std::string d = scratch_dir("wtsim_plot");
  ASSERT_EQ(run_cli("run --cases 19-03 --imu ideal --out " + d).rc, 0);
  const std::string csv = d + "/runs/19-03__ideal.csv";
  CliResult r = run_cli("plot " + csv + " q_deg_s q_meas_deg_s --out " + d + "/q.png");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_EQ(file_bytes(d + "/q.png").substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  r = run_cli("plot " + csv + " no_such_deg --out " + d + "/bad.png");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("no_such_deg"), std::string::npos) << r.out;
  EXPECT_EQ(file_bytes(d + "/bad.png"), "");
}

}  // namespace
}  // namespace wtsim::test
