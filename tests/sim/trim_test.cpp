// Trim of the default configuration: equilibrium at 30, 35 and 40 m/s.
#include "sim/trim.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/config/load.hpp"

namespace wtsim::sim {
namespace {

const Scenario& default_scenario() {
  static const Scenario sc = load_scenario(WTSIM_SOURCE_DIR "/config/table4.yaml");
  return sc;
}

TEST(Trim, ResidualBelowToleranceAt30To40) {
  for (double V : {30.0, 35.0, 40.0, 40.4}) {
    const TrimResult t = trim(default_scenario(), V);
    // residual_max is max |ẋ| of the full state; the Newton tolerance is 1e-10 on the same terms.
    EXPECT_LT(t.residual_max, 1e-8) << "V=" << V;
  }
}

TEST(Trim, IndependentDerivativeCheckAtTheSolution) {
  // Second method: evaluate the plant at the trim state directly; every derivative vanishes.
  const Scenario& sc = default_scenario();
  const TrimResult t = trim(sc, 35.0);
  models::PlantInputs in;
  in.wind_mps = 35.0;
  in.surface_cmd = t.surfaces;
  double xd[models::sx::kSize];
  models::plant_derivatives(sc.plant, 0.0, t.x.data(), in, xd);
  for (int i = 0; i < models::sx::kSize; ++i) EXPECT_NEAR(xd[i], 0.0, 1e-8) << "state " << i;
}

TEST(Trim, AlphaRisesAsWindFalls) {
  // Lift = weight at the tunnel centre: q̄ S CL(α) = m g, so a lower q̄ needs a higher α.
  const double a30 = trim(default_scenario(), 30).alpha, a35 = trim(default_scenario(), 35).alpha,
               a40 = trim(default_scenario(), 40).alpha;
  EXPECT_GT(a30, a35);
  EXPECT_GT(a35, a40);
}

TEST(Trim, LiftBalancesWeightToFirstOrder) {
  // With the cables nearly straight at the centre, CL ≈ m g cos θ / (q̄ S) plus the drag's
  // vertical share; check α against the linear lift equation within 0.5 deg.
  const Scenario& sc = default_scenario();
  const auto& af = sc.plant.airframe;
  const auto& d = sc.plant.aero.d;
  for (double V : {30.0, 40.0}) {
    const TrimResult t = trim(sc, V);
    const double qS = 0.5 * sc.plant.aero.air_density_kg_m3 * V * V * af.area_m2;
    const double CL_needed = af.mass_kg * 9.80665 / qS;
    const double alpha_lin = (CL_needed - d.CL0 - d.CL_de * t.surfaces(0)) / d.CL_alpha;
    EXPECT_NEAR(t.alpha, alpha_lin, 0.5 * M_PI / 180) << "V=" << V;
  }
}

TEST(Trim, InsideLimitsAndAtTheCentre) {
  const Scenario& sc = default_scenario();
  for (double V : {30.0, 35.0, 40.4}) {
    const TrimResult t = trim(sc, V);
    EXPECT_LT(std::fabs(t.surfaces(0)), sc.plant.actuators[0].limit);
    EXPECT_LT(std::fabs(t.alpha), 15 * M_PI / 180);
    EXPECT_NEAR(t.x(2), 0.0, 1e-9) << "lift control floats the model at z = 0";
    EXPECT_NEAR(t.x(1), 0.0, 1e-9);
    for (double T : t.tensions_N) EXPECT_GT(T, 0.0);
  }
}

}  // namespace
}  // namespace wtsim::sim
