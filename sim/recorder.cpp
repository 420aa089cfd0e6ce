#include "sim/recorder.hpp"

#include <stdexcept>
#include <utility>

#include "models/common/units.hpp"

namespace wtsim::sim {

namespace {

namespace sx = models::sx;
using I = const Instant&;
using C = std::size_t;

// The one definition of the record: each column's name (with its unit's suffix), unit and SI value.
constexpr std::array<ColumnDef, kColCount> kTable{{
    {Col::t, "t_s", Unit::s, [](I i, C) { return i.t_s; }},
    {Col::x, "x_m", Unit::m, [](I i, C) { return i.x(sx::p + 0); }},
    {Col::y, "y_m", Unit::m, [](I i, C) { return i.x(sx::p + 1); }},
    {Col::z, "z_m", Unit::m, [](I i, C) { return i.x(sx::p + 2); }},
    {Col::phi, "phi_deg", Unit::deg, [](I i, C) { return i.truth.euler(0); }},
    {Col::theta, "theta_deg", Unit::deg, [](I i, C) { return i.truth.euler(1); }},
    {Col::psi, "psi_deg", Unit::deg, [](I i, C) { return i.truth.euler(2); }},
    {Col::p, "p_deg_s", Unit::deg_s, [](I i, C) { return i.x(sx::w + 0); }},
    {Col::q, "q_deg_s", Unit::deg_s, [](I i, C) { return i.x(sx::w + 1); }},
    {Col::r, "r_deg_s", Unit::deg_s, [](I i, C) { return i.x(sx::w + 2); }},
    {Col::alpha, "alpha_deg", Unit::deg, [](I i, C) { return i.plant.air.alpha; }},
    {Col::beta, "beta_deg", Unit::deg, [](I i, C) { return i.plant.air.beta; }},
    {Col::airspeed, "airspeed_mps", Unit::m_s, [](I i, C) { return i.plant.air.airspeed; }},
    {Col::wind, "wind_mps", Unit::m_s, [](I i, C) { return i.wind_mps; }},
    {Col::de, "de_deg", Unit::deg, [](I i, C) { return i.x(sx::d + 0); }},
    {Col::da, "da_deg", Unit::deg, [](I i, C) { return i.x(sx::d + 1); }},
    {Col::dr, "dr_deg", Unit::deg, [](I i, C) { return i.x(sx::d + 2); }},
    {Col::de_cmd, "de_cmd_deg", Unit::deg, [](I i, C) { return i.surface_cmd(0); }},
    {Col::da_cmd, "da_cmd_deg", Unit::deg, [](I i, C) { return i.surface_cmd(1); }},
    {Col::dr_cmd, "dr_cmd_deg", Unit::deg, [](I i, C) { return i.surface_cmd(2); }},
    {Col::input, "input_deg", Unit::deg, [](I i, C) { return i.input_rad; }},
    {Col::sas_on, "sas_on", Unit::flag, [](I i, C) { return i.sas_on ? 1.0 : 0.0; }},
    {Col::p_meas, "p_meas_deg_s", Unit::deg_s, [](I i, C) { return i.meas.rate_B(0); }},
    {Col::q_meas, "q_meas_deg_s", Unit::deg_s, [](I i, C) { return i.meas.rate_B(1); }},
    {Col::r_meas, "r_meas_deg_s", Unit::deg_s, [](I i, C) { return i.meas.rate_B(2); }},
    {Col::ax_meas, "ax_meas_g", Unit::g, [](I i, C) { return i.meas.accel_B(0); }},
    {Col::ay_meas, "ay_meas_g", Unit::g, [](I i, C) { return i.meas.accel_B(1); }},
    {Col::az_meas, "az_meas_g", Unit::g, [](I i, C) { return i.meas.accel_B(2); }},
    {Col::phi_meas, "phi_meas_deg", Unit::deg, [](I i, C) { return i.meas.phi; }},
    {Col::theta_meas, "theta_meas_deg", Unit::deg, [](I i, C) { return i.meas.theta; }},
    {Col::psi_meas, "psi_meas_deg", Unit::deg, [](I i, C) { return i.meas.psi; }},
    {Col::x_meas, "x_meas_m", Unit::m, [](I i, C) { return i.meas.p_T(0); }},
    {Col::y_meas, "y_meas_m", Unit::m, [](I i, C) { return i.meas.p_T(1); }},
    {Col::z_meas, "z_meas_m", Unit::m, [](I i, C) { return i.meas.p_T(2); }},
    {Col::ax, "ax_g", Unit::g, [](I i, C) { return i.truth.f_cm_B(0); }},
    {Col::ay, "ay_g", Unit::g, [](I i, C) { return i.truth.f_cm_B(1); }},
    {Col::az, "az_g", Unit::g, [](I i, C) { return i.truth.f_cm_B(2); }},
    {Col::tension, "T_*_N", Unit::N, [](I i, C cable) { return i.plant.cables[cable].tension_N; }},
    {Col::slack, "slack", Unit::flag, [](I i, C) {
       for (const auto& c : i.plant.cables)
         if (c.slack) return 1.0;
       return 0.0;
     }},
    // For a verifier: the state's CM velocity in T, and the loads and gust of the right-hand-side
    // evaluation at this instant (the one the sensors' truth comes from, not a second one).
    {Col::vx, "vx_mps", Unit::m_s, [](I i, C) { return i.x(sx::v + 0); }},
    {Col::vy, "vy_mps", Unit::m_s, [](I i, C) { return i.x(sx::v + 1); }},
    {Col::vz, "vz_mps", Unit::m_s, [](I i, C) { return i.x(sx::v + 2); }},
    {Col::Fx_aero, "Fx_aero_N", Unit::N, [](I i, C) { return i.plant.F_aero_B(0); }},
    {Col::Fy_aero, "Fy_aero_N", Unit::N, [](I i, C) { return i.plant.F_aero_B(1); }},
    {Col::Fz_aero, "Fz_aero_N", Unit::N, [](I i, C) { return i.plant.F_aero_B(2); }},
    {Col::L_aero, "L_aero_Nm", Unit::Nm, [](I i, C) { return i.plant.M_aero_B(0); }},
    {Col::M_aero, "M_aero_Nm", Unit::Nm, [](I i, C) { return i.plant.M_aero_B(1); }},
    {Col::N_aero, "N_aero_Nm", Unit::Nm, [](I i, C) { return i.plant.M_aero_B(2); }},
    {Col::ug, "ug_mps", Unit::m_s, [](I i, C) { return i.plant.gust_T(0); }},
    {Col::vg, "vg_mps", Unit::m_s, [](I i, C) { return i.plant.gust_T(1); }},
    {Col::wg, "wg_mps", Unit::m_s, [](I i, C) { return i.plant.gust_T(2); }},
    {Col::Fx_cable, "Fx_cable_N", Unit::N, [](I i, C) { return i.plant.F_cable_B(0); }},
    {Col::Fy_cable, "Fy_cable_N", Unit::N, [](I i, C) { return i.plant.F_cable_B(1); }},
    {Col::Fz_cable, "Fz_cable_N", Unit::N, [](I i, C) { return i.plant.F_cable_B(2); }},
    {Col::L_cable, "L_cable_Nm", Unit::Nm, [](I i, C) { return i.plant.M_cable_B(0); }},
    {Col::M_cable, "M_cable_Nm", Unit::Nm, [](I i, C) { return i.plant.M_cable_B(1); }},
    {Col::N_cable, "N_cable_Nm", Unit::Nm, [](I i, C) { return i.plant.M_cable_B(2); }},
}};

constexpr bool in_order() {
  for (std::size_t j = 0; j < kTable.size(); ++j)
    if (static_cast<std::size_t>(kTable[j].id) != j) return false;
  return true;
}
static_assert(in_order(), "the record table is indexed by Col");

}  // namespace

const char* to_string(Unit u) {
  switch (u) {
    case Unit::s: return "s";
    case Unit::m: return "m";
    case Unit::m_s: return "m/s";
    case Unit::deg: return "deg";
    case Unit::deg_s: return "deg/s";
    case Unit::g: return "g";
    case Unit::N: return "N";
    case Unit::Nm: return "N m";
    case Unit::flag: return "-";
  }
  return "?";
}

double to_user(Unit u, double si) {
  switch (u) {
    case Unit::deg:
    case Unit::deg_s: return si * units::kDegPerRad;
    case Unit::g: return si / units::kStandardGravity;
    default: return si;
  }
}

double to_si(Unit u, double user) {
  switch (u) {
    case Unit::deg:
    case Unit::deg_s: return user * units::kRadPerDeg;
    case Unit::g: return user * units::kStandardGravity;
    default: return user;
  }
}

namespace {

// The whole row in layout order (the table, `tension` once per cable), with each accessor and
// unit known at compile time: the accessors inline and the unit switches fold. A run that writes
// its history evaluates every column at each log row; through the function pointers this cost
// 25 instructions a column, against 5 for the old hand-written row.
template <std::size_t J>
inline void put_column(const Instant& at, std::size_t n_cables, double* user, double* si, std::size_t& j) {
  constexpr ColumnDef d = kTable[J];
  const std::size_t n = d.id == Col::tension ? n_cables : 1;
  for (std::size_t c = 0; c < n; ++c, ++j) {
    user[j] = to_user(d.unit, d.si(at, c));
    si[j] = to_si(d.unit, user[j]);
  }
}

template <std::size_t... J>
inline void put_all(const Instant& at, std::size_t n_cables, double* user, double* si, std::index_sequence<J...>) {
  std::size_t j = 0;
  (put_column<J>(at, n_cables, user, si, j), ...);
}

}  // namespace

const std::array<ColumnDef, kColCount>& column_table() { return kTable; }

RecordLayout::RecordLayout(const std::vector<std::string>& cable_names) {
  for (const ColumnDef& d : kTable) {
    if (d.id != Col::tension) {
      columns_.push_back({d.id, 0, d.name, d.unit, d.si});
      continue;
    }
    const std::string pattern = d.name;
    const std::size_t star = pattern.find('*');
    for (std::size_t i = 0; i < cable_names.size(); ++i)
      columns_.push_back({d.id, i, pattern.substr(0, star) + cable_names[i] + pattern.substr(star + 1), d.unit, d.si});
  }
}

RecordLayout::RecordLayout(const models::PlantParams& plant)
    : RecordLayout([&] {
        std::vector<std::string> names;
        for (const auto& c : plant.cables) names.push_back(c.name);
        return names;
      }()) {}

std::vector<std::string> RecordLayout::names() const {
  std::vector<std::string> out;
  for (const Column& c : columns_) out.push_back(c.name);
  return out;
}

std::size_t RecordLayout::index(Col id, std::size_t cable) const {
  for (std::size_t j = 0; j < columns_.size(); ++j)
    if (columns_[j].id == id && columns_[j].cable == cable) return j;
  throw std::logic_error(std::string("the record has no column ") + column(id).name +
                         (id == Col::tension ? " for cable " + std::to_string(cable) : std::string()));
}

Recorder::Recorder(const RecordLayout& layout, RowSink* user, SiRowSink* si, std::vector<std::size_t> also_read)
    : layout_(layout), user_(user), si_(si), also_read_(std::move(also_read)), si_row_(layout.size()),
      user_row_(layout.size()) {}

void Recorder::begin() {
  std::vector<bool> read(layout_.size(), user_ != nullptr);
  if (user_) user_->begin(layout_.names());
  if (si_)
    for (std::size_t j : si_->begin(layout_)) read.at(j) = true;
  for (std::size_t j : also_read_) read.at(j) = true;
  slots_.clear();
  const std::vector<Column>& cols = layout_.columns();
  for (std::size_t j = 0; j < cols.size(); ++j) {
    if (!read[j]) continue;
    const Column& c = cols[j];
    const Slot::Conv conv = c.unit == Unit::deg || c.unit == Unit::deg_s ? Slot::Conv::angle
                            : c.unit == Unit::g                            ? Slot::Conv::g
                                                                           : Slot::Conv::none;
    slots_.push_back({c.si, static_cast<std::uint32_t>(c.cable), static_cast<std::uint32_t>(j), conv});
  }
}

const std::vector<double>& Recorder::record(const Instant& at) {
  if (user_) {
    if (at.plant.cables.size() + kColCount - 1 != user_row_.size())
      throw std::logic_error("the record's layout and the plant's cables disagree");
    put_all(at, at.plant.cables.size(), user_row_.data(), si_row_.data(), std::make_index_sequence<kColCount>{});
    user_->row(user_row_.data(), user_row_.size());
    if (si_) si_->row(si_row_.data(), si_row_.size());
    return si_row_;
  }
  // Without a history only the columns read are evaluated. Either way the SI sink gets the
  // recorded values back in SI (to_si of to_user, the same operations), so that metrics computed
  // from the file agree with the run's to the last bit.
  for (const Slot& c : slots_) {
    const std::size_t j = c.index;
    const double si = c.si(at, c.cable);
    double user = si, back = si;
    switch (c.conv) {
      case Slot::Conv::angle: user = to_user(Unit::deg, si); back = to_si(Unit::deg, user); break;
      case Slot::Conv::g: user = to_user(Unit::g, si); back = to_si(Unit::g, user); break;
      case Slot::Conv::none: break;
    }
    user_row_[j] = user;
    si_row_[j] = back;
  }
  if (si_) si_->row(si_row_.data(), si_row_.size());
  return si_row_;
}

}  // namespace wtsim::sim
