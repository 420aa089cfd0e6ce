#pragma once
// The case schedule on the tick clock (DESIGN.md "The control computer and the test schedule"):
// trimmed with control ON → control OFF at sas_off_s → the test input on one surface → control
// back ON at sas_on_s, or reengage_after_s after the input ends, or at once when the envelope
// guard trips; the α-sweep's wind ramp; the envelope's hard limits, which end the run.
// A const description built once per run (make_schedule) and the little state it switches
// (SasEngagement). Every time is an integer tick; only the wind ramp's value is in seconds.
#include <Eigen/Dense>
#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "controllers/inputs.hpp"
#include "models/common/ticks.hpp"
#include "sim/scenario.hpp"

namespace wtsim::sim {

struct Schedule {
  Tick end = 0;                 ///< [tick] the record's last tick
  Tick sas_off = -1;            ///< [tick] control OFF (−1: stays ON)
  Tick sas_on = -1;             ///< [tick] control back ON by time (−1: only by the guard)
  Tick ramp_begin = -1;         ///< [tick] wind ramp start (−1: constant wind)
  Tick ramp_end = -1;           ///< [tick] wind ramp end
  double wind_begin_mps = 0;    ///< [m/s] the case's wind, the ramp's start
  double wind_end_mps = 0;      ///< [m/s] the ramp's end
  double ramp_rate_mps2 = 0;    ///< [m/s²] dV/dt along the ramp
  std::optional<controllers::ScheduledInput> signal;  ///< the test input (none in hold and sweep cases)
  int surface = -1;             ///< the surface index the input is added to, a recorded command's first (−1: none)
  std::vector<Tick> switches;   ///< [tick] where an input steps or a mode switches: ascending, unique, ends at `end`
  EnvelopeParams envelope;      ///< the hard limits and the guard's fraction of them
  /// sas.enabled: false: the SAS never engages (no OFF/ON switches, no guard)
  bool sas_enabled = true;

  /// [m/s] the tunnel speed at tick k: constant, then linear along the ramp.
  double wind_at(Tick k) const;
  /// The wind ramp starts or ends at k: its rate changes there.
  bool ramp_switch(Tick k) const { return k == ramp_begin || k == ramp_end; }
  /// [m/s²] dV/dt from a ramp switch at k until the next one.
  double wind_rate_from(Tick k) const { return k == ramp_begin && ramp_end > ramp_begin ? ramp_rate_mps2 : 0.0; }
  /// [rad] the test input at tick k (0 without one).
  double input_at(Tick k) const { return signal ? signal->value(k) : 0.0; }
  /// [rad] δe, δa, δr increments of the test input at tick k: input_at(k) on `surface`, or each
  /// surface a recorded command drives.
  Eigen::Vector3d increments_at(Tick k) const {
    return signal ? signal->increments(k, surface) : Eigen::Vector3d::Zero().eval();
  }
  /// [tick] the first switch after k (`end` when none is left). Inline: asked at every event.
  Tick next_switch(Tick k) const {
    const auto it = std::upper_bound(switches.begin(), switches.end(), k);
    return it == switches.end() ? end : std::min(end, *it);
  }
  /// Some |p_T| [m] or |att| [rad] component is beyond `fraction` × its hard limit. Inline, and
  /// no string: asked at every event, true almost never.
  /// Never with envelope.enabled false.
  bool beyond(const Eigen::Vector3d& p_T, const Eigen::Vector3d& att, double fraction) const {
    return envelope.enabled && ((p_T.cwiseAbs().array() > fraction * envelope.position_limit_m.array()).any() ||
           (att.cwiseAbs().array() > fraction * envelope.attitude_limit.array()).any());
  }
  /// Which hard limit the CM position p_T [m] or the attitude's deviation from trim att [rad]
  /// is beyond, by how much, at t_s (empty when none: ask `beyond(p_T, att, 1)` first).
  std::string breach(const Eigen::Vector3d& p_T, const Eigen::Vector3d& att, double t_s) const;
  /// Some |p_T| or |att| component is beyond guard_fraction × its limit.
  bool guard_trips(const Eigen::Vector3d& p_T, const Eigen::Vector3d& att) const {
    return beyond(p_T, att, envelope.guard_fraction);
  }
};

/// The schedule of a case on the clock. Throws std::invalid_argument naming a time that is not a
/// whole number of ticks, or a test input the signal rejects. With sas_enabled false the case's
/// SAS times are left out: the SAS stays disengaged from the first tick to the last.
Schedule make_schedule(const TickClock& clock, const CaseSpec& cs, const EnvelopeParams& envelope,
                       bool sas_enabled = true);

/// Whether the SAS is engaged, and how it came back.
struct SasEngagement {
  bool engaged = true;           ///< trimmed with control ON
  bool guard_reengaged = false;  ///< the envelope guard brought it back early
  double reengage_s = -1;        ///< [s] when it came back ON (−1: never switched)
};

/// The schedule's switches at tick k (time t_s): OFF at sas_off, ON at sas_on, and while OFF
/// (after the OFF tick) ON when the guard trips, looked at only at the control computer's samples
/// (`computer_sample`), as the rig's computer would: so when it trips does not depend on which
/// sensor events a variant adds between samples. Inline: called at every event.
inline void switch_sas(const Schedule& s, Tick k, double t_s, const Eigen::Vector3d& p_T,
                       const Eigen::Vector3d& att, bool computer_sample, SasEngagement& e) {
  if (!s.sas_enabled) return;  // engaged is false from the start (RunState)
  if (k == s.sas_off) e.engaged = false;
  if (k == s.sas_on && !e.engaged) { e.engaged = true; e.reengage_s = t_s; }
  if (!e.engaged && computer_sample && k > s.sas_off && s.guard_trips(p_T, att)) {
    e.engaged = true;
    e.guard_reengaged = true;
    e.reengage_s = t_s;
  }
}

/// [tick] a duration on the clock; std::invalid_argument naming `what` when it is not whole.
Tick to_ticks_or_throw(const TickClock& c, double s, const char* what);

}  // namespace wtsim::sim
