#pragma once
// The time history of one run (DESIGN.md "Outputs"): one table of {column, name, unit, SI
// accessor}, defined once in recorder.cpp. The CSV sink receives every column in its user unit
// (the name's suffix: `q_deg_s`, `ax_g`); the metrics receive the same columns in SI; the
// identification finds a recorded file's columns and their SI scale through the same entries.
//
//   RecordLayout layout(plant);          // the table, one tension column per cable
#include <Eigen/Dense>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "models/plant.hpp"
#include "models/sensors/measurement.hpp"

namespace wtsim::sim {

/// A column's unit in the file. Inside, every value is SI (rad, rad/s, m/s²).
enum class Unit { s, m, m_s, deg, deg_s, g, N, Nm, flag };
/// "s", "m", "m/s", "deg", "deg/s", "g", "N", "N m", "-".
const char* to_string(Unit u);
/// The file's value of an SI value: rad → deg, rad/s → deg/s, m/s² → g; the others unchanged.
double to_user(Unit u, double si);
/// The SI value of a file's value (the inverse of to_user, up to rounding).
double to_si(Unit u, double user);

/// The recorded quantities, in column order. `tension` stands for one column per cable. The
/// verifier's columns (CM velocity, aerodynamic and cable loads, gust) come after `slack`, so the
/// columns before them keep their places.
enum class Col {
  t, x, y, z, phi, theta, psi, p, q, r, alpha, beta, airspeed, wind, de, da, dr,
  de_cmd, da_cmd, dr_cmd, input, sas_on,
  p_meas, q_meas, r_meas, ax_meas, ay_meas, az_meas, phi_meas, theta_meas, psi_meas,
  x_meas, y_meas, z_meas, ax, ay, az, tension, slack,
  vx, vy, vz, Fx_aero, Fy_aero, Fz_aero, L_aero, M_aero, N_aero, ug, vg, wg,
  Fx_cable, Fy_cable, Fz_cable, L_cable, M_cable, N_cable,
};
inline constexpr std::size_t kColCount = static_cast<std::size_t>(Col::N_cable) + 1;

/// The run at one log tick, as the accessors read it (SI throughout).
struct Instant {
  double t_s;                            ///< [s]
  const models::PlantState& x;           ///< the plant state
  const models::PlantOutputs& plant;     ///< air data, loads and gust of the evaluation at t_s
  const models::SensorTruth& truth;      ///< attitude, specific force at the CM
  const models::Measurements& meas;      ///< what the control computer reads
  const Eigen::Vector3d& surface_cmd;    ///< [rad] the commands applied to the servos
  double input_rad;                      ///< [rad] the test input added to its surface
  bool sas_on;
  double wind_mps;                       ///< [m/s] the tunnel speed
};

using Accessor = double (*)(const Instant&, std::size_t cable);

/// One entry of the table. For `tension` the name holds '*' where the cable's name goes.
struct ColumnDef {
  Col id;
  const char* name;
  Unit unit;
  Accessor si;
};

/// The table, indexed by Col.
const std::array<ColumnDef, kColCount>& column_table();
inline const ColumnDef& column(Col c) { return column_table()[static_cast<std::size_t>(c)]; }

/// One column of a run's record: a table entry, for `tension` bound to one cable.
struct Column {
  Col id;
  std::size_t cable;  ///< the cable's index (0 for every other column)
  std::string name;
  Unit unit;
  Accessor si;
};

/// The columns of a plant's record, in file order: the table with `tension` once per cable.
class RecordLayout {
 public:
  explicit RecordLayout(const std::vector<std::string>& cable_names);
  explicit RecordLayout(const models::PlantParams& plant);

  const std::vector<Column>& columns() const { return columns_; }
  std::size_t size() const { return columns_.size(); }
  std::vector<std::string> names() const;
  /// Position of a column; throws std::logic_error when the layout has no such column.
  std::size_t index(Col id, std::size_t cable = 0) const;

 private:
  std::vector<Column> columns_;
};

/// Receives the time history in the file's units, one row per log tick, columns as named by
/// begin() (the CSV writer, tests).
class RowSink {
 public:
  virtual ~RowSink() = default;
  virtual void begin(const std::vector<std::string>& columns) = 0;
  virtual void row(const double* values, std::size_t n) = 0;
};

/// Receives the same rows in SI units, with the layout that says which value is which (the
/// metrics). The values are the recorded ones converted back (to_si of the file's value), so a
/// metric computed from the CSV file equals the run's.
class SiRowSink {
 public:
  virtual ~SiRowSink() = default;
  /// Returns the positions of the columns it reads: without a user sink only those are
  /// evaluated (a run without a time history does not pay for the rest of the 58).
  virtual std::vector<std::size_t> begin(const RecordLayout& layout) = 0;
  virtual void row(const double* si, std::size_t n) = 0;
};

/// The recorder of one run: evaluates the layout at each log tick and hands the row to both sinks
/// (either may be null).
class Recorder {
 public:
  /// `also_read`: columns the caller reads from record()'s result besides the sinks.
  Recorder(const RecordLayout& layout, RowSink* user, SiRowSink* si, std::vector<std::size_t> also_read = {});
  /// Announces the columns to the sinks.
  void begin();
  /// One row; the recorded values in SI stay readable until the next call. With a user sink
  /// every column is evaluated; without one, only those the SI sink and the caller read (the
  /// others stay 0).
  const std::vector<double>& record(const Instant& at);
  const RecordLayout& layout() const { return layout_; }

 private:
  /// A column as the row loop needs it: 16 bytes, the unit reduced to its conversion.
  struct Slot {
    Accessor si;
    std::uint32_t cable;
    std::uint32_t index;  ///< the column's position in the row
    enum class Conv : std::uint8_t { none, angle, g } conv;
  };
  const RecordLayout& layout_;
  RowSink* user_;
  SiRowSink* si_;
  std::vector<std::size_t> also_read_;
  std::vector<Slot> slots_;  ///< the columns evaluated at each row (set by begin())
  std::vector<double> si_row_, user_row_;
};

}  // namespace wtsim::sim
