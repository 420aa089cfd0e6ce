// A recorded surface command (`input: file`): a CSV file of t_s (the run's time) and one or more
// of de_deg, da_deg, dr_deg, increments added to the trim deflections like any test input, held
// or linearly interpolated between rows, flown from the case's input_start_s to the last row.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

#include "controllers/inputs.hpp"
#include "models/common/units.hpp"

namespace wtsim::controllers {

namespace {

// A record of a few minutes at 1 kHz is a few MB; the bound keeps a wrong file (a log, a device)
// from being read whole.
constexpr std::size_t kMaxFileBytes = 16u << 20;

constexpr std::array<const char*, 3> kSurfaceColumns = {"de_deg", "da_deg", "dr_deg"};
constexpr std::array<const char*, 3> kSurfaceNames = {"elevator", "aileron", "rudder"};

// Shortest text that reads back as the same double (messages only).
std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

RecordedCommand::RecordedCommand(std::vector<Tick> ticks, std::vector<Eigen::Vector3d> increments_rad,
                                 std::array<bool, 3> driven, Interpolation how)
    : ticks_(std::move(ticks)), d_(std::move(increments_rad)), own_(-1), how_(how) {
  if (ticks_.size() < 2 || ticks_.size() != d_.size())
    throw std::invalid_argument("a recorded command needs at least two rows, one increment vector each");
  for (std::size_t k = 1; k < ticks_.size(); ++k)
    if (ticks_[k] <= ticks_[k - 1]) throw std::invalid_argument("a recorded command's times must increase");
  if (ticks_.front() < 0) throw std::invalid_argument("a recorded command's times must be >= 0");
  for (int i = 2; i >= 0; --i)
    if (driven[static_cast<std::size_t>(i)]) own_ = i;
  if (own_ < 0) throw std::invalid_argument("a recorded command must drive at least one surface");
}

Eigen::Vector3d RecordedCommand::increments(Tick t, int) const {
  if (t < ticks_.front() || t >= ticks_.back()) return Eigen::Vector3d::Zero();
  // The row at or before t (t < the last row's time, so there is one after it too).
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(ticks_.begin(), ticks_.end(), t) - ticks_.begin()) - 1;
  if (how_ == Interpolation::hold) return d_[i];
  // Exact in ticks: the fraction is a ratio of integers.
  const double f = static_cast<double>(t - ticks_[i]) / static_cast<double>(ticks_[i + 1] - ticks_[i]);
  return d_[i] + f * (d_[i + 1] - d_[i]);
}

double RecordedCommand::amplitude_rad() const {
  double a = 0;
  for (const auto& d : d_)
    if (std::fabs(d(own_)) > std::fabs(a)) a = d(own_);
  return a;
}

std::shared_ptr<const InputSignal> read_recorded(ParamReader& keys) {
  // interpolation first: the config's list of case keys is found by running this reader, which
  // stops at the file.
  const std::string how = keys.choice("interpolation", {"hold", "linear"});
  const NumericTable tab = keys.csv_table("file", kMaxFileBytes);
  auto fail = [&](long line, long column, const std::string& what) { keys.fail_at(tab.file, line, column, what); };

  // The header: t_s and at least one surface column, nothing else, each once.
  long t_col = -1;
  std::array<long, 3> surf_col = {-1, -1, -1};
  const std::string known = "one of t_s, de_deg, da_deg, dr_deg";
  for (std::size_t j = 0; j < tab.names.size(); ++j) {
    const std::string& n = tab.names[j];
    long* slot = n == "t_s" ? &t_col : nullptr;
    for (std::size_t i = 0; i < 3; ++i)
      if (n == kSurfaceColumns[i]) slot = &surf_col[i];
    if (!slot) fail(tab.header_line, tab.name_columns[j], "column \"" + n + "\": expected " + known + ", found an unknown column");
    if (*slot >= 0) fail(tab.header_line, tab.name_columns[j], "column " + n + ": expected each column once, found it twice");
    *slot = static_cast<long>(j);
  }
  if (t_col < 0) fail(tab.header_line, 1, "expected a column t_s (the record's time), found none");
  if (std::all_of(surf_col.begin(), surf_col.end(), [](long c) { return c < 0; }))
    fail(tab.header_line, 1, "expected at least one of de_deg, da_deg, dr_deg, found none");
  if (tab.rows.size() < 2) {
    const long line = tab.rows.empty() ? tab.header_line + 1 : tab.rows.back().line;
    fail(line, 1, "expected at least two data rows (a command between two times), found " + std::to_string(tab.rows.size()));
  }

  const TickClock& clk = keys.clock();
  std::vector<Tick> ticks;
  std::vector<Eigen::Vector3d> d;
  double prev_s = 0;
  for (std::size_t k = 0; k < tab.rows.size(); ++k) {
    const NumericTable::Row& row = tab.rows[k];
    const std::size_t tj = static_cast<std::size_t>(t_col);
    const double t = row.values[tj];
    const long tc = row.columns[tj];
    if (!std::isfinite(t)) fail(row.line, tc, "column t_s: expected a finite time in s, found " + num(t));
    if (t < 0) fail(row.line, tc, "column t_s: expected a time >= 0 s, found " + num(t));
    Tick tick = 0;
    if (!clk.to_ticks(t, tick))
      fail(row.line, tc, "column t_s: expected a whole number of clock ticks (tick_s = " + num(clk.tick_s) + " s), found " + num(t));
    if (k > 0 && tick <= ticks.back())
      fail(row.line, tc, "column t_s: expected a time after the previous row's " + num(prev_s) + " s, found " + num(t));
    prev_s = t;
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < 3; ++i) {
      if (surf_col[i] < 0) continue;
      const std::size_t j = static_cast<std::size_t>(surf_col[i]);
      const double deg = row.values[j];
      const std::string col = std::string("column ") + kSurfaceColumns[i] + ": ";
      if (!std::isfinite(deg)) fail(row.line, row.columns[j], col + "expected a finite increment in deg, found " + num(deg));
      // The trim is not known at load (it depends on the case's wind): the increment alone must
      // be within the actuator's limit; the servo model clips trim + increment as it does for
      // every command.
      const double limit_deg = keys.surface_limit_rad(static_cast<int>(i)) * units::kDegPerRad;
      if (std::fabs(deg) > limit_deg)
        fail(row.line, row.columns[j], col + "expected an increment within the " + kSurfaceNames[i] + "'s limit of ±" +
                                           num(limit_deg) + " deg, found " + num(deg));
      v(static_cast<Eigen::Index>(i)) = deg * units::kRadPerDeg;
    }
    ticks.push_back(tick);
    d.push_back(v);
  }
  const std::array<bool, 3> driven = {surf_col[0] >= 0, surf_col[1] >= 0, surf_col[2] >= 0};
  return std::make_shared<RecordedCommand>(std::move(ticks), std::move(d), driven,
                                           how == "linear" ? RecordedCommand::Interpolation::linear
                                                           : RecordedCommand::Interpolation::hold);
}

}  // namespace wtsim::controllers
