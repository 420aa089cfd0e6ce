#include "sim/sundials.hpp"

#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace wtsim::sim {

Context::Context() {
  if (SUNContext_Create(nullptr, &ctx_) != 0 || !ctx_)
    throw SolverError("SUNContext_Create", "SUNContext_Create failed");
}
Context::~Context() { SUNContext_Free(&ctx_); }

Vector::Vector(long n, const Context& ctx) : v_(N_VNew_Serial(n, ctx.get())), n_(n) {
  if (!v_) throw SolverError("N_VNew_Serial", "N_VNew_Serial failed (out of memory)");
}
Vector::~Vector() { N_VDestroy(v_); }

DenseMatrix make_dense_matrix(long n, const Context& ctx) {
  DenseMatrix m(SUNDenseMatrix(n, n, ctx.get()));
  if (!m) throw SolverError("SUNDenseMatrix", "SUNDenseMatrix failed (out of memory)");
  return m;
}

LinearSolver make_dense_solver(const Vector& y, const DenseMatrix& A, const Context& ctx) {
  LinearSolver s(SUNLinSol_Dense(y.get(), A.get(), ctx.get()));
  if (!s) throw SolverError("SUNLinSol_Dense", "SUNLinSol_Dense failed");
  return s;
}

void keep_solver_message(int, const char* module, const char* function, char* msg, void* data) noexcept {
  try {
    auto& out = *static_cast<std::string*>(data);
    out = std::string(module ? module : "") + " " + (function ? function : "") + ": " + (msg ? msg : "");
  } catch (...) {  // out of memory while failing: the flag name alone will have to do
  }
}

}  // namespace wtsim::sim
