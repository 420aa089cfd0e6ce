#pragma once
// RAII around every SUNDIALS object the engine uses (STYLE.md: the SUNDIALS C examples leak on
// every early return). Each flag is checked; a failing call throws SolverError naming the call,
// the flag and, where the integrator knows it, the time and step size.
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace wtsim::sim {

class SolverError : public std::runtime_error {
 public:
  SolverError(std::string flag_name, const std::string& what, double t = 0, double h = 0)
      : std::runtime_error(what), flag(std::move(flag_name)), t_s(t), h_s(h) {}
  std::string flag;  ///< e.g. "ARK_TOO_MUCH_WORK"
  double t_s, h_s;   ///< time and last step size when it failed
};

/// SUNDIALS error handler (the *SetErrHandlerFn signature): keeps the solver's message in the
/// std::string `data` points to instead of printing it, so a failing run in a batch says why in
/// its status and nothing else on stderr. Never throws (it is called from C).
void keep_solver_message(int error_code, const char* module, const char* function, char* msg, void* data) noexcept;

class Context {
 public:
  Context();
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  SUNContext get() const { return ctx_; }

 private:
  SUNContext ctx_ = nullptr;
};

class Vector {
 public:
  Vector(long n, const Context& ctx);
  ~Vector();
  Vector(const Vector&) = delete;
  Vector& operator=(const Vector&) = delete;
  N_Vector get() const { return v_; }
  double* data() const { return N_VGetArrayPointer(v_); }
  long size() const { return n_; }

 private:
  N_Vector v_ = nullptr;
  long n_ = 0;
};

struct MatrixDeleter { void operator()(_generic_SUNMatrix* m) const { SUNMatDestroy(m); } };
struct LinSolDeleter { void operator()(_generic_SUNLinearSolver* s) const { SUNLinSolFree(s); } };
using DenseMatrix = std::unique_ptr<_generic_SUNMatrix, MatrixDeleter>;
using LinearSolver = std::unique_ptr<_generic_SUNLinearSolver, LinSolDeleter>;
DenseMatrix make_dense_matrix(long n, const Context& ctx);
LinearSolver make_dense_solver(const Vector& y, const DenseMatrix& A, const Context& ctx);

}  // namespace wtsim::sim
