#include "models/sensors/stages/error_model.hpp"

#include <cmath>
#include <stdexcept>

namespace wtsim::models::sensors {

namespace {

class ErrorModel final : public Stage {
 public:
  ErrorModel(const ErrorModelParams& p, const TickClock& c, std::uint64_t seed) : p_(p), rng_(seed) {
    period_ = period_ticks(p.period_s, c, "error_model");
    const long q = p.M.rows();
    rw_ = Vec::Zero(q);
    gm_ = Vec::Zero(q);
    noise_ = Vec::Zero(q);
    T_ = p.period_s;
    gm_phi_ = Vec::Zero(q);
    gm_w_ = Vec::Zero(q);
    rw_step_ = Vec::Zero(q);
    white_ = Vec::Zero(q);
    if (T_ > 0) {
      for (long i = 0; i < q; ++i) {
        // Exact discretisation of the Gauss-Markov bias: independent of the sample period.
        const double tau = p.gm_tau_s.size() ? p.gm_tau_s(i) : 0.0;
        gm_phi_(i) = tau > 0 ? std::exp(-T_ / tau) : 0.0;
        gm_w_(i) = tau > 0 && p.gm_sigma.size() ? p.gm_sigma(i) * std::sqrt(1 - gm_phi_(i) * gm_phi_(i)) : 0.0;
        // Random walk: σ √T per sample; white noise of density N: σ = N / √T.
        rw_step_(i) = p.random_walk.size() ? p.random_walk(i) * std::sqrt(T_) : 0.0;
        white_(i) = p.noise_density.size() ? p.noise_density(i) / std::sqrt(T_) : 0.0;
      }
    } else if ((p.noise_density.size() && p.noise_density.maxCoeff() > 0) ||
               (p.random_walk.size() && p.random_walk.maxCoeff() > 0) ||
               (p.gm_sigma.size() && p.gm_sigma.maxCoeff() > 0)) {
      throw std::invalid_argument("error_model: noise and drift need a sample period (period_s > 0)");
    }
  }
  void initialise(const Vec& in, const StageContext& ctx) override {
    // The run starts with the drift at zero and the Gauss-Markov bias drawn from its stationary law.
    rw_.setZero();
    for (long i = 0; i < gm_.size(); ++i)
      gm_(i) = p_.gm_sigma.size() ? p_.gm_sigma(i) * rng_.normal() : 0.0;
    noise_ = rw_ + gm_;
    deterministic(in, ctx, out_);
    out_ += noise_;
  }
  void step(Tick k, const Vec& in, const StageContext& ctx) override {
    // The deterministic errors act continuously (no hold, no delay); the random ones are drawn at
    // the sample period and held in between.
    if (T_ > 0 && due(k)) {
      // A draw only for a process that is there: a zero density adds nothing.
      for (long i = 0; i < noise_.size(); ++i) {
        if (rw_step_(i) != 0) rw_(i) += rw_step_(i) * rng_.normal();
        if (gm_w_(i) != 0) gm_(i) = gm_phi_(i) * gm_(i) + gm_w_(i) * rng_.normal();
        else gm_(i) *= gm_phi_(i);
        noise_(i) = rw_(i) + gm_(i) + (white_(i) != 0 ? white_(i) * rng_.normal() : 0.0);
      }
    }
    deterministic(in, ctx, out_);
    out_ += noise_;
  }
  // The random errors change only when due; the deterministic ones are a map of the input and,
  // with a g-sensitivity, of the specific force, which moves whatever the input does.
  bool memoryless() const override { return true; }
  bool settled() const override { return p_.g_sensitivity.size() == 0; }

 private:
  /// y = M x + b + NL(M x) + G f. Coefficient-wise products (lazyProduct): the matrices are a
  /// few channels wide, where the blocked matrix-vector kernel costs more than it saves.
  void deterministic(const Vec& x, const StageContext& ctx, Vec& y) const {
    y.noalias() = p_.M.lazyProduct(x);
    if (p_.nonlinearity != 0) {
      // Cubic error L·FS·u³, u = x/FS: zero slope at the origin, so the small-signal scale factor
      // (what a ±10 deg/s rate-table calibration measures, Table 3) is M's, and the deviation from
      // that straight line grows to L·FS at full scale (the data sheet's ±L %FS linearity).
      const double k = p_.nonlinearity * p_.full_scale;
      for (long i = 0; i < y.size(); ++i) {
        const double u = y(i) / p_.full_scale;
        y(i) += k * u * u * u;
      }
    }
    if (p_.bias.size()) y += p_.bias;
    if (p_.g_sensitivity.size()) y.noalias() += p_.g_sensitivity.lazyProduct(ctx.specific_force_B);
  }
  ErrorModelParams p_;
  Rng rng_;
  double T_ = 0;
  Vec rw_, gm_, gm_phi_, gm_w_, rw_step_, white_, noise_;
};

}  // namespace

std::unique_ptr<Stage> make_runtime(const ErrorModelParams& p, const TickClock& clock, std::uint64_t seed) {
  return std::make_unique<ErrorModel>(p, clock, seed);
}

}  // namespace wtsim::models::sensors
