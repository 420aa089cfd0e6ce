#include "sim/schedule.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "models/common/units.hpp"
#include "models/plant.hpp"

namespace wtsim::sim {

Tick to_ticks_or_throw(const TickClock& c, double s, const char* what) {
  Tick t;
  if (!c.to_ticks(s, t))
    throw std::invalid_argument(std::string(what) + " (" + std::to_string(s) +
                                " s) is not a whole number of ticks");
  return t;
}

Schedule make_schedule(const TickClock& clk, const CaseSpec& cs, const EnvelopeParams& envelope, bool sas_enabled) {
  Schedule s;
  s.sas_enabled = sas_enabled;
  s.end = to_ticks_or_throw(clk, cs.duration_s, "duration_s");
  s.envelope = envelope;
  s.wind_begin_mps = cs.wind_mps;
  s.wind_end_mps = cs.wind_end_mps;
  if (cs.signal) s.signal.emplace(cs.signal, to_ticks_or_throw(clk, cs.input_start_s, "input_start_s"));
  s.surface = cs.surface ? static_cast<int>(*cs.surface) : -1;
  std::vector<Tick>& sw = s.switches;
  if (cs.sas_off_s && sas_enabled) sw.push_back(s.sas_off = to_ticks_or_throw(clk, *cs.sas_off_s, "sas_off_s"));
  if (cs.sas_on_s && sas_enabled) sw.push_back(s.sas_on = to_ticks_or_throw(clk, *cs.sas_on_s, "sas_on_s"));
  if (s.signal) {
    for (Tick e : s.signal->edge_ticks()) sw.push_back(e);
    // An input flown with the SAS off: control comes back a set time after the input ends.
    if (cs.sas_off_s && sas_enabled)
      sw.push_back(s.sas_on = s.signal->end_tick() + to_ticks_or_throw(clk, cs.reengage_after_s, "reengage_after_s"));
  }
  if (cs.ramp_duration_s > 0) {
    s.ramp_begin = to_ticks_or_throw(clk, cs.ramp_start_s, "ramp_start_s");
    s.ramp_end = s.ramp_begin + to_ticks_or_throw(clk, cs.ramp_duration_s, "ramp_duration_s");
    // The rate from the durations in seconds, as the ramp is specified.
    s.ramp_rate_mps2 = (cs.wind_end_mps - cs.wind_mps) / cs.ramp_duration_s;
    sw.push_back(s.ramp_begin);
    sw.push_back(s.ramp_end);
  }
  sw.push_back(s.end);
  std::sort(sw.begin(), sw.end());
  sw.erase(std::unique(sw.begin(), sw.end()), sw.end());
  return s;
}

double Schedule::wind_at(Tick k) const {
  if (ramp_begin < 0 || k <= ramp_begin) return wind_begin_mps;
  if (k >= ramp_end) return wind_end_mps;
  return wind_begin_mps + (wind_end_mps - wind_begin_mps) * double(k - ramp_begin) / double(ramp_end - ramp_begin);
}

std::string Schedule::breach(const Eigen::Vector3d& pos, const Eigen::Vector3d& att, double t_s) const {
  static const char* const pn[3] = {"x", "y", "z"};
  static const char* const an[3] = {"phi", "theta", "psi"};
  const EnvelopeParams& env = envelope;
  for (int i = 0; i < 3; ++i) {
    const bool p_out = std::fabs(pos(i)) > env.position_limit_m(i);
    if (!p_out && !(std::fabs(att(i)) > env.attitude_limit(i))) continue;
    std::string m = p_out
        ? std::string("|") + pn[i] + "| = " + std::to_string(std::fabs(pos(i))) + " m beyond " +
              std::to_string(env.position_limit_m(i)) + " m"
        : std::string("|") + an[i] + " - trim| = " + std::to_string(std::fabs(att(i)) * units::kDegPerRad) +
              " deg beyond " + std::to_string(env.attitude_limit(i) * units::kDegPerRad) + " deg";
    return m + " at t=" + std::to_string(t_s) + " s";
  }
  return {};
}

}  // namespace wtsim::sim
