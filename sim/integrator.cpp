#include "sim/integrator.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>

#include <cmath>
#include <cstdlib>
#include <cstring>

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

class ArkodeErk final : public Integrator {
 public:
  ArkodeErk(const IntegratorParams& p, OdeSystem& sys, long n, double t0, const double* y0)
      : y_(n, ctx_) {
    std::memcpy(y_.data(), y0, sizeof(double) * n);
    mem_ = ERKStepCreate(rhs_callback, t0, y_.get(), ctx_.get());
    if (!mem_) throw SolverError("ERKStepCreate", "ERKStepCreate failed");
    check(ERKStepSStolerances(mem_, p.rtol, p.atol), "ERKStepSStolerances");
    check(ERKStepSetUserData(mem_, &sys), "ERKStepSetUserData");
    check(ERKStepSetErrHandlerFn(mem_, keep_solver_message, &message_), "ERKStepSetErrHandlerFn");
    check(ERKStepSetMaxNumSteps(mem_, p.max_steps), "ERKStepSetMaxNumSteps");
    if (p.kind == IntegratorKind::arkode_rk4) {
      // Classical RK4 (Butcher 1964 tableau; Hairer, Nørsett & Wanner, Table 1.2): ERKStep copies it.
      const double c[4] = {0, 0.5, 0.5, 1};
      const double A[16] = {0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 1, 0};
      const double b[4] = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};
      struct Table {
        ARKodeButcherTable t;
        ~Table() { ARKodeButcherTable_Free(t); }
      } table{ARKodeButcherTable_Create(4, 4, 0, const_cast<double*>(c), const_cast<double*>(A),
                                        const_cast<double*>(b), nullptr)};
      if (!table.t) throw SolverError("ARKodeButcherTable_Create", "ARKodeButcherTable_Create failed");
      check(ERKStepSetTable(mem_, table.t), "ERKStepSetTable");
      fixed_max_ = p.max_step_s;
    }
    t_ = t0;
  }
  ~ArkodeErk() override { ERKStepFree(&mem_); }

  void reset(double t, const double* y) override {
    std::memcpy(y_.data(), y, sizeof(double) * y_.size());
    // Start from the step the controller last accepted instead of ARKODE's initial-step
    // estimate: a reset at every event would otherwise pay the estimate's extra right-hand sides
    // each time, and the dynamics do not change scale across an input switch.
    double h = 0;
    if (fixed_max_ == 0 && t_ > 0 && ERKStepGetCurrentStep(mem_, &h) == ARK_SUCCESS && h > 0)
      check(ERKStepSetInitStep(mem_, h), "ERKStepSetInitStep");
    check(ERKStepReset(mem_, t, y_.get()), "ERKStepReset");
    t_ = t;
  }
  void advance(double t_out, double* y) override {
    if (t_out > t_) {
      if (fixed_max_ > 0) {
        // Equal steps that end on the event: n = ceil(interval / max_step).
        const double span = t_out - t_;
        const double n = std::ceil(span / fixed_max_ * (1 - 1e-12));
        check(ERKStepSetFixedStep(mem_, span / n), "ERKStepSetFixedStep");
      }
      check(ERKStepSetStopTime(mem_, t_out), "ERKStepSetStopTime");
      double tret = t_;
      check(ERKStepEvolve(mem_, t_out, y_.get(), &tret, ARK_NORMAL), "ERKStepEvolve");
      t_ = tret;
    }
    std::memcpy(y, y_.data(), sizeof(double) * y_.size());
  }
  long rhs_evals() const override {
    long fe = 0;
    ERKStepGetNumRhsEvals(mem_, &fe);
    return fe;
  }
  double last_step() const override {
    double h = 0;
    ERKStepGetLastStep(mem_, &h);
    return h;
  }

 private:
  void check(int flag, const char* call) const {
    if (flag >= 0) return;
    const std::string name = take_name(ERKStepGetReturnFlagName(flag));
    throw SolverError(name, std::string(call) + " returned " + name + (message_.empty() ? "" : " (" + message_ + ")"),
                      t_, last_step());
  }
  Context ctx_;
  Vector y_;
  void* mem_ = nullptr;
  double t_ = 0;
  double fixed_max_ = 0;  // [s] > 0: fixed steps of at most this (arkode_rk4)
  std::string message_;  // the solver's last error text
};

class Cvode final : public Integrator {
 public:
  Cvode(const IntegratorParams& p, OdeSystem& sys, long n, double t0, const double* y0)
      : y_(n, ctx_), A_(make_dense_matrix(n, ctx_)), ls_(make_dense_solver(y_, A_, ctx_)) {
    std::memcpy(y_.data(), y0, sizeof(double) * n);
    mem_ = CVodeCreate(p.kind == IntegratorKind::cvode_bdf ? CV_BDF : CV_ADAMS, ctx_.get());
    if (!mem_) throw SolverError("CVodeCreate", "CVodeCreate failed");
    check(CVodeInit(mem_, rhs_callback, t0, y_.get()), "CVodeInit");
    check(CVodeSStolerances(mem_, p.rtol, p.atol), "CVodeSStolerances");
    check(CVodeSetUserData(mem_, &sys), "CVodeSetUserData");
    check(CVodeSetErrHandlerFn(mem_, keep_solver_message, &message_), "CVodeSetErrHandlerFn");
    check(CVodeSetMaxNumSteps(mem_, p.max_steps), "CVodeSetMaxNumSteps");
    check(CVodeSetLinearSolver(mem_, ls_.get(), A_.get()), "CVodeSetLinearSolver");
    t_ = t0;
  }
  ~Cvode() override { CVodeFree(&mem_); }

  void reset(double t, const double* y) override {
    std::memcpy(y_.data(), y, sizeof(double) * y_.size());
    check(CVodeReInit(mem_, t, y_.get()), "CVodeReInit");
    t_ = t;
  }
  void advance(double t_out, double* y) override {
    if (t_out > t_) {
      check(CVodeSetStopTime(mem_, t_out), "CVodeSetStopTime");
      double tret = t_;
      check(CVode(mem_, t_out, y_.get(), &tret, CV_NORMAL), "CVode");
      t_ = tret;
    }
    std::memcpy(y, y_.data(), sizeof(double) * y_.size());
  }
  long rhs_evals() const override {
    long fe = 0;
    CVodeGetNumRhsEvals(mem_, &fe);
    return fe;
  }
  double last_step() const override {
    double h = 0;
    CVodeGetLastStep(mem_, &h);
    return h;
  }

 private:
  void check(int flag, const char* call) const {
    if (flag >= 0) return;
    const std::string name = take_name(CVodeGetReturnFlagName(flag));
    throw SolverError(name, std::string(call) + " returned " + name + (message_.empty() ? "" : " (" + message_ + ")"),
                      t_, last_step());
  }
  Context ctx_;
  Vector y_;
  DenseMatrix A_;
  LinearSolver ls_;
  void* mem_ = nullptr;
  double t_ = 0;
  std::string message_;  // the solver's last error text
};

}  // namespace

std::unique_ptr<Integrator> make_integrator(const IntegratorParams& p, OdeSystem& sys, long n,
                                            double t0, const double* y0) {
  if (p.kind == IntegratorKind::arkode_erk || p.kind == IntegratorKind::arkode_rk4)
    return std::make_unique<ArkodeErk>(p, sys, n, t0, y0);
  return std::make_unique<Cvode>(p, sys, n, t0, y0);
}

const char* to_string(IntegratorKind k) {
  switch (k) {
    case IntegratorKind::arkode_rk4: return "arkode_rk4";
    case IntegratorKind::arkode_erk: return "arkode_erk";
    case IntegratorKind::cvode_bdf: return "cvode_bdf";
    case IntegratorKind::cvode_adams: return "cvode_adams";
  }
  return "?";
}

}  // namespace wtsim::sim
