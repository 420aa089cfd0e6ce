#pragma once
// The control law of the control computer, as the engine and the analyses see it (DESIGN.md
// "The control computer"). A law is const once built from its config; what changes during a run
// is its LawState. It answers three questions:
//
//   step            one sampled update: measurements → surface commands [rad], advancing the state;
//   linear_gains    the law about trim as matrices, for the stability analyses (limits inactive);
//   trim_conditions the three steady-state conditions the engaged law imposes, which close the
//                   trim's nine equations (six force and moment balances + these three).
//
// Laws are incremental about the trim, scheduled on the tunnel speed (TrimSchedule).
// Config: the `sas:` mapping; its optional `type:` (default `sas`) names the law, the other keys
// are the law's own. A new law is one file (the class and its reader) plus one line in
// control_law.cpp's list.
#include <Eigen/Dense>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "controllers/param_reader.hpp"
#include "models/sensors/measurement.hpp"

namespace wtsim::controllers {

/// One point of the trim schedule: the equilibrium at a tunnel speed.
struct TrimPoint {
  double wind_mps = 0;                                     ///< [m/s]
  Eigen::Vector3d surface_trim = Eigen::Vector3d::Zero();  ///< [rad] δe, δa, δr
  double theta_trim = 0;                                   ///< [rad]
};

/// The trim a law is incremental about, scheduled on the tunnel speed (which the rig sets and
/// the control computer knows), so that the α-sweep follows the quasi-static trim and the
/// position loops only correct what the schedule misses.
struct TrimSchedule {
  std::vector<TrimPoint> points;  ///< ascending wind; at least one point

  /// Linear interpolation in wind speed, held constant beyond the ends.
  TrimPoint at(double wind_mps) const;
};

/// A law's run-time state (integrators, filter states), sized by the law.
using LawState = Eigen::VectorXd;

/// The law about trim with its limits inactive:
///   δcmd − δtrim = Ky y + Ki (∫z, ∫y)
/// with y the linear model's outputs (p, q, r, φ, θ, ψ, x, y, z; sim/linearize.hpp) and the
/// integrals over the position errors including the current sample's (as step integrates).
struct LinearGains {
  Eigen::MatrixXd Ky;                ///< 3 × 9
  Eigen::MatrixXd Ki;                ///< 3 × 2: columns ∫z, ∫y
  std::array<bool, 2> integrates{};  ///< ∫z, ∫y in use (false: left out, not a neutral mode)
};

class ControlLaw {
 public:
  virtual ~ControlLaw() = default;
  /// The state at engagement (the trim: integrators empty).
  virtual LawState initial_state() const = 0;
  /// One control-law sample: the surface commands [rad]; advances `s` by dt_s [s].
  virtual Eigen::Vector3d step(const TrimSchedule& trim, LawState& s, const models::Measurements& m,
                               double wind_mps, double dt_s) const = 0;
  virtual LinearGains linear_gains() const = 0;
  /// Residuals of the steady-state conditions the engaged law enforces, at CM position p_T [m]
  /// and attitude euler (φ, θ, ψ) [rad]: zero at trim.
  virtual Eigen::Vector3d trim_conditions(const Eigen::Vector3d& p_T, const Eigen::Vector3d& euler) const = 0;
};

/// A law type of the config's `type:` list: its name and the reader that builds it from the
/// law's keys (the reader's caller rejects unread keys).
struct LawType {
  const char* name;
  std::unique_ptr<const ControlLaw> (*read)(ParamReader& keys);
};

/// Every law type, the default (`sas`) first.
const std::vector<LawType>& law_types();

}  // namespace wtsim::controllers
