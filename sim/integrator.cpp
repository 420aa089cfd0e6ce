#include "sim/integrator.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "sim/rk4.hpp"
#include "sim/sundials.hpp"

namespace wtsim::sim {

namespace {

int rhs_callback(realtype t, N_Vector y, N_Vector ydot, void* user) {
  // No C++ exception may cross into SUNDIALS: OdeSystem::rhs is noexcept by contract.
  return static_cast<OdeSystem*>(user)->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
}

/// SUNDIALS' *GetReturnFlagName allocate the string with malloc; copy and free it.
std::string take_name(char* s) {
  std::string out = s ? s : "UNKNOWN_FLAG";
  std::free(s);
  return out;
}

/// What one SUNDIALS stepper is called through: ERKStep and CVODE differ in their names only, so
/// one class drives both (SundialsStepper).
struct ErkCalls {
  static constexpr const char* evolve_name = "ERKStepEvolve";
  static constexpr const char* set_stop_time_name = "ERKStepSetStopTime";
  static constexpr const char* dky_name = "ERKStepGetDky";
  static constexpr const char* too_much_work = "ARK_TOO_MUCH_WORK";
  static int set_stop_time(void* m, double t) { return ERKStepSetStopTime(m, t); }
  static int evolve(void* m, double t_out, N_Vector y, double* t_ret, bool one_step) {
    return ERKStepEvolve(m, t_out, y, t_ret, one_step ? ARK_ONE_STEP : ARK_NORMAL);
  }
  static int dky(void* m, double t, N_Vector out) { return ERKStepGetDky(m, t, 0, out); }
  static int rhs_evals(void* m, long* n) { return ERKStepGetNumRhsEvals(m, n); }
  static int last_step(void* m, double* h) { return ERKStepGetLastStep(m, h); }
  static char* flag_name(int flag) { return ERKStepGetReturnFlagName(flag); }
};
struct CvodeCalls {
  static constexpr const char* evolve_name = "CVode";
  static constexpr const char* set_stop_time_name = "CVodeSetStopTime";
  static constexpr const char* dky_name = "CVodeGetDky";
  static constexpr const char* too_much_work = "CV_TOO_MUCH_WORK";
  static int set_stop_time(void* m, double t) { return CVodeSetStopTime(m, t); }
  static int evolve(void* m, double t_out, N_Vector y, double* t_ret, bool one_step) {
    return CVode(m, t_out, y, t_ret, one_step ? CV_ONE_STEP : CV_NORMAL);
  }
  static int dky(void* m, double t, N_Vector out) { return CVodeGetDky(m, t, 0, out); }
  static int rhs_evals(void* m, long* n) { return CVodeGetNumRhsEvals(m, n); }
  static int last_step(void* m, double* h) { return CVodeGetLastStep(m, h); }
  static char* flag_name(int flag) { return CVodeGetReturnFlagName(flag); }
};

/// The stepping, dense output and flag checks shared by the SUNDIALS integrators; each derived
/// class creates, configures, resets and frees its solver memory `mem_`.
template <class Calls>
class SundialsStepper : public Integrator {
 public:
  void advance(double t_out, double* y, StepObserver* obs) override {
    if (t_out > t_) {
      check(Calls::set_stop_time(mem_, t_out), Calls::set_stop_time_name);
      // With an observer, one step at a time: the interpolant covers only the last step. The
      // solver counts max_steps per call, so one step at a time they are counted here.
      for (long taken = 0; t_ < t_out; ++taken) {
        if (obs && taken >= max_steps_) too_much_work(t_out);
        const double t0 = t_;
        double tret = t_;
        check(Calls::evolve(mem_, t_out, y_.get(), &tret, obs != nullptr), Calls::evolve_name);
        t_ = tret;
        if (obs) obs->step_done(t0, t_, *this);
      }
    }
    std::memcpy(y, y_.data(), sizeof(double) * y_.size());
  }
  void dense(double t, double* y) const override {
    check(Calls::dky(mem_, t, dky_.get()), Calls::dky_name);
    std::memcpy(y, dky_.data(), sizeof(double) * y_.size());
  }
  long rhs_evals() const override {
    long fe = 0;
    Calls::rhs_evals(mem_, &fe);
    return fe;
  }
  double last_step() const override {
    double h = 0;
    Calls::last_step(mem_, &h);
    return h;
  }

 protected:
  SundialsStepper(long n, double t0, const double* y0, long max_steps)
      : y_(n, ctx_), dky_(n, ctx_), max_steps_(max_steps), t_(t0) {
    std::memcpy(y_.data(), y0, sizeof(double) * n);
  }
  void check(int flag, const char* call) const {
    if (flag >= 0) return;
    const std::string name = take_name(Calls::flag_name(flag));
    throw SolverError(name, std::string(call) + " returned " + name + (message_.empty() ? "" : " (" + message_ + ")"),
                      t_, last_step());
  }
  [[noreturn]] void too_much_work(double t_out) const {
    throw SolverError(Calls::too_much_work, std::string(Calls::evolve_name) + " took max_steps = " +
                                                std::to_string(max_steps_) + " steps without reaching t=" +
                                                std::to_string(t_out) + " s",
                      t_, last_step());
  }
  Context ctx_;
  Vector y_;
  Vector dky_;  // the interpolant's value (dense())
  long max_steps_ = 0;
  void* mem_ = nullptr;
  double t_ = 0;
  std::string message_;  // the solver's last error text
};

class ArkodeErk final : public SundialsStepper<ErkCalls> {
 public:
  ArkodeErk(const IntegratorParams& p, OdeSystem& sys, long n, double t0, const double* y0)
      : SundialsStepper(n, t0, y0, p.max_steps) {
    mem_ = ERKStepCreate(rhs_callback, t0, y_.get(), ctx_.get());
    if (!mem_) throw SolverError("ERKStepCreate", "ERKStepCreate failed");
    check(ERKStepSStolerances(mem_, p.rtol, p.atol), "ERKStepSStolerances");
    check(ERKStepSetUserData(mem_, &sys), "ERKStepSetUserData");
    check(ERKStepSetErrHandlerFn(mem_, keep_solver_message, &message_), "ERKStepSetErrHandlerFn");
    check(ERKStepSetMaxNumSteps(mem_, p.max_steps), "ERKStepSetMaxNumSteps");
    check(ERKStepSetMaxStep(mem_, p.max_step_s), "ERKStepSetMaxStep");
  }
  ~ArkodeErk() override { ERKStepFree(&mem_); }

  void reset(double t, const double* y) override {
    std::memcpy(y_.data(), y, sizeof(double) * y_.size());
    // Start from the step the controller last accepted instead of ARKODE's initial-step
    // estimate: a reset at every event would otherwise pay the estimate's extra right-hand sides
    // each time, and the dynamics do not change scale across an input switch.
    double h = 0;
    if (t_ > 0 && ERKStepGetCurrentStep(mem_, &h) == ARK_SUCCESS && h > 0)
      check(ERKStepSetInitStep(mem_, h), "ERKStepSetInitStep");
    check(ERKStepReset(mem_, t, y_.get()), "ERKStepReset");
    t_ = t;
  }
};

/// Classical RK4 at fixed steps (Kutta 1901; Hairer, Nørsett & Wanner, Table 1.2), written out
/// because the plant has 16 states and ARKODE's per-step bookkeeping on serial N_Vectors cost
/// 1.75x the right-hand side itself (docs/performance.md: callgrind on 19-03), and because
/// ARKODE 6.4's ERKStep takes any tableau with c_s = 1 for first-same-as-last and reuses its last
/// stage as the next step's first (llnl/sundials#311): classical RK4 through ERKStepSetTable
/// silently loses its fourth order. A single-step method keeps no history, so a restart after a
/// discontinuity is only a new (t, y).
class FixedRk4 final : public Integrator {
 public:
  FixedRk4(const IntegratorParams& p, OdeSystem& sys, long n, double t0, const double* y0)
      : sys_(sys), n_(static_cast<std::size_t>(n)), max_step_(p.max_step_s), max_steps_(p.max_steps),
        work_(7 * n_), t_(t0) {
    if (!(max_step_ > 0)) throw SolverError("RK4_ILL_INPUT", "rk4: max_step_s must be > 0");
    std::memcpy(y(), y0, sizeof(double) * n_);
  }
  void reset(double t, const double* y0) override {
    std::memcpy(y(), y0, sizeof(double) * n_);
    t_ = t;
  }
  void advance(double t_out, double* y_out, StepObserver* obs) override {
    if (t_out > t_) {
      // Equal steps that end on the event: n = ceil(interval / max_step).
      const double t0 = t_, span = t_out - t0;
      const double steps = std::ceil(span / max_step_ * (1 - 1e-12));
      if (steps > static_cast<double>(max_steps_))
        throw SolverError("RK4_TOO_MUCH_WORK", "rk4: " + std::to_string(steps) + " steps to reach t=" +
                          std::to_string(t_out) + " s exceed max_steps", t_, h_);
      const long m = static_cast<long>(steps);
      h_ = span / steps;
      for (long i = 0; i < m; ++i) {
        const double ts = t0 + static_cast<double>(i) * h_;
        if (obs) std::memcpy(y_start(), y(), sizeof(double) * n_);
        step(ts, h_);
        step_t0_ = ts;
        t_ = i + 1 == m ? t_out : t0 + static_cast<double>(i + 1) * h_;
        if (obs) obs->step_done(ts, t_, *this);
      }
    }
    std::memcpy(y_out, y(), sizeof(double) * n_);
  }
  long rhs_evals() const override { return evals_; }
  double last_step() const override { return h_; }
  void dense(double t, double* out) const override {
    // y(t0 + θh) = y0 + h Σ b_i(θ) k_i with b1 = θ − 3θ²/2 + 2θ³/3, b2 = b3 = θ² − 2θ³/3,
    // b4 = −θ²/2 + 2θ³/3: the third-order continuous extension of classical RK4 (HNW I, II.6);
    // at θ = 1 it is the step itself (1/6, 1/3, 1/3, 1/6).
    const double th = h_ > 0 ? std::clamp((t - step_t0_) / h_, 0.0, 1.0) : 0.0;
    const double th2 = th * th, th3 = th2 * th;
    const double b1 = th - 1.5 * th2 + th3 * (2.0 / 3), b23 = th2 - th3 * (2.0 / 3), b4 = -0.5 * th2 + th3 * (2.0 / 3);
    const double *y0 = work_.data() + 6 * n_, *k1 = work_.data() + n_, *k2 = k1 + n_, *k3 = k2 + n_, *k4 = k3 + n_;
    for (std::size_t i = 0; i < n_; ++i) out[i] = y0[i] + h_ * (b1 * k1[i] + b23 * (k2[i] + k3[i]) + b4 * k4[i]);
  }

 private:
  double* y() { return work_.data(); }
  double* y_start() { return work_.data() + 6 * n_; }
  void eval(double t, const double* x, double* f) {
    ++evals_;
    const int flag = sys_.rhs(t, x, f);
    if (flag == 0) return;
    // A fixed-step method has no smaller step to retry with: a recoverable failure ends it too.
    throw SolverError(flag < 0 ? "RK4_UNREC_RHSFUNC_ERR" : "RK4_RHSFUNC_FAIL",
                      std::string("rk4: the right-hand side failed ") + (flag < 0 ? "unrecoverably" : "recoverably") +
                          " at t=" + std::to_string(t) + " s",
                      t, h_);
  }
  void step(double t, double h) {
    rk4_step(n_, h, y(), y() + n_, [&](double c, const double* x, double* k) { eval(t + c * h, x, k); });
  }
  OdeSystem& sys_;
  std::size_t n_;
  double max_step_;
  long max_steps_;
  std::vector<double> work_;  // y, then rk4_step's k1..k4 and stage argument, then the step's start, n each
  double t_;
  double step_t0_ = 0;        // [s] where the last step started
  double h_ = 0;
  long evals_ = 0;
};

class Cvode final : public SundialsStepper<CvodeCalls> {
 public:
  Cvode(const IntegratorParams& p, OdeSystem& sys, long n, double t0, const double* y0)
      : SundialsStepper(n, t0, y0, p.max_steps), A_(make_dense_matrix(n, ctx_)), ls_(make_dense_solver(y_, A_, ctx_)) {
    mem_ = CVodeCreate(p.kind == IntegratorKind::cvode_bdf ? CV_BDF : CV_ADAMS, ctx_.get());
    if (!mem_) throw SolverError("CVodeCreate", "CVodeCreate failed");
    check(CVodeInit(mem_, rhs_callback, t0, y_.get()), "CVodeInit");
    check(CVodeSStolerances(mem_, p.rtol, p.atol), "CVodeSStolerances");
    check(CVodeSetUserData(mem_, &sys), "CVodeSetUserData");
    check(CVodeSetErrHandlerFn(mem_, keep_solver_message, &message_), "CVodeSetErrHandlerFn");
    check(CVodeSetMaxNumSteps(mem_, p.max_steps), "CVodeSetMaxNumSteps");
    check(CVodeSetLinearSolver(mem_, ls_.get(), A_.get()), "CVodeSetLinearSolver");
    check(CVodeSetMaxStep(mem_, p.max_step_s), "CVodeSetMaxStep");
  }
  ~Cvode() override { CVodeFree(&mem_); }

  void reset(double t, const double* y) override {
    std::memcpy(y_.data(), y, sizeof(double) * y_.size());
    check(CVodeReInit(mem_, t, y_.get()), "CVodeReInit");
    t_ = t;
  }

 private:
  DenseMatrix A_;
  LinearSolver ls_;
};

}  // namespace

std::unique_ptr<Integrator> make_integrator(const IntegratorParams& p, OdeSystem& sys, long n,
                                            double t0, const double* y0) {
  if (p.kind == IntegratorKind::rk4) return std::make_unique<FixedRk4>(p, sys, n, t0, y0);
  if (p.kind == IntegratorKind::arkode_erk)
    return std::make_unique<ArkodeErk>(p, sys, n, t0, y0);
  return std::make_unique<Cvode>(p, sys, n, t0, y0);
}

const char* to_string(IntegratorKind k) {
  switch (k) {
    case IntegratorKind::rk4: return "rk4";
    case IntegratorKind::arkode_erk: return "arkode_erk";
    case IntegratorKind::cvode_bdf: return "cvode_bdf";
    case IntegratorKind::cvode_adams: return "cvode_adams";
  }
  return "?";
}

}  // namespace wtsim::sim
