// wtsim plot: a quick look at one run's time history.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "command.hpp"
#include "common.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/files.hpp"
#include "sim/io/text.hpp"

namespace wtsim::cli {
namespace {

namespace fs = std::filesystem;

struct Options {
  std::string csv, out;
  std::vector<std::string> columns;
};

void add_options(CLI::App& cmd, Options& o) {
  cmd.description(
      "Draw one run's time history (a runs/<case>__<imu>.csv of `wtsim run`) as a PNG: the columns given,\n"
      "one panel per unit (q_deg_s and q_meas_deg_s share one), against t_s; without columns, the true and\n"
      "measured rates p q r and the surfaces de da dr. Where sas_on is 0 (control OFF) the background is\n"
      "shaded. Uses python3-matplotlib (tools/setup installs it).\n"
      "Exit code: 0 done, 1 plotting failed, 2 a file or column that is not there.");
  cmd.add_option("csv", o.csv, "the run's CSV file")->required();
  cmd.add_option("columns", o.columns, "columns to draw (default: p q r true and measured, de da dr)");
  cmd.add_option("--out", o.out, "the PNG to write (default: <the CSV's name>.png in the working directory)");
}

int run(const Options& o) {
  std::error_code ec;
  if (!fs::is_regular_file(o.csv, ec))
    throw std::invalid_argument(io::quote(o.csv) + ": expected a run's CSV file, found " +
                                (fs::exists(o.csv, ec) ? "something that is not a regular file" : "nothing there"));
  // The header only: every column named must be there (the script reads the rest).
  // (at most 1 MiB of it: a header of 4,096 columns of 64 bytes is 256 KiB).
  std::string head(std::size_t{1} << 20, '\0');
  {
    std::ifstream in(o.csv, std::ios::binary);
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    head = head.substr(0, head.find('\n'));
  }
  std::vector<std::string> have;
  try {
    const auto recs = io::csv_records(head);
    if (!recs.empty()) have = recs.front().fields;
  } catch (const io::CsvError& e) {
    throw std::invalid_argument(o.csv + ":" + e.what());
  }
  if (std::find(have.begin(), have.end(), "t_s") == have.end())
    throw std::invalid_argument(o.csv + ":1:1: expected a run CSV (a t_s column), found the header " +
                                io::quote(head));
  for (const auto& c : o.columns)
    if (std::find(have.begin(), have.end(), c) == have.end())
      throw std::invalid_argument(o.csv + ": expected a column " + io::quote(c) +
                                  ", found none of that name (the file has " + std::to_string(have.size()) +
                                  " columns: " + [&] {
                                    std::string s;
                                    for (std::size_t i = 0; i < have.size() && i < 6; ++i) s += (i ? ", " : "") + have[i];
                                    return s + (have.size() > 6 ? ", ...; see its first line)" : ")");
                                  }());
  const std::string out = o.out.empty() ? fs::path(o.csv).stem().string() + ".png" : o.out;
  const fs::path parent = fs::path(out).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw std::invalid_argument("--out: expected a PNG path in an existing directory, found " + io::quote(out));
  std::vector<std::string> args = {"quick", out, fs::path(o.csv).filename().string(), o.csv};
  args.insert(args.end(), o.columns.begin(), o.columns.end());
  if (run_plot("history.py", args) != 0) return plotting_failed("plot");
  std::cout << out << "\n";
  return 0;
}

}  // namespace

Command plot_command() { return make_command<Options, std::invalid_argument>("plot", add_options, run); }

}  // namespace wtsim::cli
