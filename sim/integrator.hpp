#pragma once
// Event-to-event integration of the plant with SUNDIALS. The engine stops the integrator where the
// plant's inputs change (tstop, so it never steps past one) and calls reset() after each
// discontinuity, which discards the method's step history; what only samples the state reads the
// steps' dense output (StepObserver).
//
// Kinds (config `integrator.type`):
//   rk4          classical 4th-order Runge-Kutta at a fixed step, each event interval in equal
//                steps of at most max_step_s (the default; docs/physics.md "Integrator" gives its accuracy
//                against a tight adaptive reference on every Table 4 case)
//   arkode_erk   ARKODE ERKStep, adaptive explicit Runge-Kutta with error control
//   cvode_bdf    CVODE, variable-order BDF with a dense Newton solver (for stiff rigs)
//   cvode_adams  CVODE, Adams-Moulton with a dense Newton solver
#include <memory>
#include <string>

namespace wtsim::sim {

/// The right-hand side. Returns 0 on success, > 0 for a recoverable failure (the solver retries
/// with a smaller step), < 0 for an unrecoverable one. Must not throw.
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual int rhs(double t, const double* y, double* ydot) noexcept = 0;
};

enum class IntegratorKind { rk4, arkode_erk, cvode_bdf, cvode_adams };

struct IntegratorParams {
  IntegratorKind kind = IntegratorKind::rk4;
  double rtol = 1e-6;              ///< relative tolerance
  double atol = 1e-8;              ///< absolute tolerance (states in SI units)
  long max_steps = 100000;         ///< per advance() call
  double max_step_s = 0.005;       ///< [s] rk4: the step's upper bound; adaptive kinds: their largest step
};

class Integrator;

/// Told of each step an advance() takes, so that something that only samples the state (the
/// sensors) can read it inside the step instead of cutting the integration at its instants.
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  /// A step from t0 to t1 [s] is done; integ.dense(t, y) is valid for t in [t0, t1] until the
  /// next step. May throw: it is called from advance(), outside the solver's callbacks.
  virtual void step_done(double t0, double t1, const Integrator& integ) = 0;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  /// Restarts at (t, y) after a discontinuity.
  virtual void reset(double t, const double* y) = 0;
  /// Integrates to exactly t_out and leaves the state in y. Throws SolverError. With an
  /// observer, reports every internal step as it is taken.
  virtual void advance(double t_out, double* y, StepObserver* observer = nullptr) = 0;
  /// The state at t inside the last step reported (or the last step taken): the method's
  /// continuous extension. rk4: the classical third-order one built from its four stages
  /// (Hairer, Nørsett & Wanner, "Solving ODEs I", II.6); CVODE and ARKODE: their own
  /// interpolants (CVodeGetDky, ERKStepGetDky), of the method's order.
  virtual void dense(double t, double* y) const = 0;
  virtual long rhs_evals() const = 0;
  virtual double last_step() const = 0;
};

std::unique_ptr<Integrator> make_integrator(const IntegratorParams& p, OdeSystem& sys, long n,
                                            double t0, const double* y0);

const char* to_string(IntegratorKind k);

}  // namespace wtsim::sim
