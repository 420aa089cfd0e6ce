#pragma once
// Event-to-event integration of the plant with SUNDIALS. The engine stops the integrator at every
// event tick (tstop, so it never steps past an input change) and calls reset() after each
// discontinuity, which discards the method's step history.
//
// Kinds (config `integrator.type`):
//   rk4          classical 4th-order Runge-Kutta at a fixed step, each event interval in equal
//                steps of at most max_step_s (the default; README "Integrator" gives its accuracy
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

class Integrator {
 public:
  virtual ~Integrator() = default;
  /// Restarts at (t, y) after a discontinuity.
  virtual void reset(double t, const double* y) = 0;
  /// Integrates to exactly t_out and leaves the state in y. Throws SolverError.
  virtual void advance(double t_out, double* y) = 0;
  virtual long rhs_evals() const = 0;
  virtual double last_step() const = 0;
};

std::unique_ptr<Integrator> make_integrator(const IntegratorParams& p, OdeSystem& sys, long n,
                                            double t0, const double* y0);

const char* to_string(IntegratorKind k);

}  // namespace wtsim::sim
