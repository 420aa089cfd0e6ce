#pragma once
// One step of the classical fourth-order Runge-Kutta method (Kutta 1901; Hairer, Nørsett & Wanner,
// "Solving ODEs I", Table 1.2), for the engine's fixed-step integrator, identification's
// output-error model and the bare-physics benchmark:
//   k1 = f(t, y),  k2 = f(t + h/2, y + h/2 k1),  k3 = f(t + h/2, y + h/2 k2),  k4 = f(t + h, y + h k3)
//   y <- y + h/6 (k1 + 2 (k2 + k3) + k4)
#include <cstddef>

namespace wtsim::sim {

/// Advances the n states in `y` by one step h. `f(c, x, k)` writes the derivative at stage
/// argument x into k, where c (0, 1/2 or 1) is the stage's fraction of the step, so the caller
/// forms the stage time in its own units (t + c h, or a sample index + c). Stage 1 is called with
/// x == y. `work` holds 5 n doubles (k1..k4 and the stage argument); nothing is allocated.
template <class F>
void rk4_step(std::size_t n, double h, double* y, double* work, F&& f) {
  double *k1 = work, *k2 = k1 + n, *k3 = k2 + n, *k4 = k3 + n, *x = k4 + n;
  f(0.0, static_cast<const double*>(y), k1);
  for (std::size_t i = 0; i < n; ++i) x[i] = y[i] + 0.5 * h * k1[i];
  f(0.5, static_cast<const double*>(x), k2);
  for (std::size_t i = 0; i < n; ++i) x[i] = y[i] + 0.5 * h * k2[i];
  f(0.5, static_cast<const double*>(x), k3);
  for (std::size_t i = 0; i < n; ++i) x[i] = y[i] + h * k3[i];
  f(1.0, static_cast<const double*>(x), k4);
  for (std::size_t i = 0; i < n; ++i) y[i] += h / 6 * (k1[i] + 2 * (k2[i] + k3[i]) + k4[i]);
}

}  // namespace wtsim::sim
