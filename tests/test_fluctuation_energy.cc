// The fluctuation-energy equation of the fast regime against the exact
// results of model.md 4.6 and 4.7: relaxation at the rate lambda, the
// asymptotic-preserving limit lambda dt -> infinity, the heat-equation
// decay of a Fourier mode, the steady conduction layer under a prescribed
// value and under an inflow, and eps >= 0 in every accepted state.
#include <micropolar/core/run_control.h>

#include <gtest/gtest.h>

#include "test_support.h"

#include <cmath>

using micropolar::Summary;
using micropolar::testing::run_scene;
using micropolar::testing::str;

namespace
{
  const std::string relaxation = "prm/fluctuation_energy_relaxation.prm";
  const std::string conduction = "prm/fluctuation_energy_conduction.prm";
  const std::string layer      = "prm/fluctuation_energy_layer.prm";

  /// eps_eq = 3/100 T_e a^2 gamma^2 of the relaxation and layer scenes.
  constexpr double equilibrium = 3. / 100. * 1. * 0.1 * 0.1 * 10. * 10.;

} // namespace

// Relaxation at rate lambda: BDF2 errors fall as dt^2 (first step BDF1,
// whose local error is also O(dt^2)); the field is uniform, so the
// space discretization is exact.
TEST(FluctuationEnergy, RelaxesAtRateLambdaWithSecondOrderInTime)
{
  double error[2];
  for (unsigned int k = 0; k < 2; ++k)
    {
      const double  dt   = 0.05 / (1 << k);
      int           code = -1;
      const Summary s    = run_scene(relaxation,
                                  "energy_relaxation_" + std::to_string(k),
                                  {{"time stepping/time step", str(dt)}},
                                  MPI_COMM_WORLD,
                                  &code);
      ASSERT_EQ(code, micropolar::exit_success);
      error[k] = s.measure("fluctuation_energy_l2_relative_error");
      EXPECT_NEAR(s.measure("mean_equilibrium_fluctuation_energy"), equilibrium, 1e-12);
      EXPECT_GE(s.measure("minimum_fluctuation_energy"), 0.);
      EXPECT_EQ(s.measure("step_cuts"), 0);
    }
  // error budget of BDF2 on exp(-lambda t): about lambda t (lambda dt)^2 / 3
  // of the deviation exp(-4) (e0 - eps_eq) relative to eps ~ 0.031: 5e-4
  EXPECT_LT(error[0], 1e-3);
  EXPECT_GE(std::log2(error[0] / error[1]), 1.8);
}

// lambda dt from 1e-2 to 1e8 at a fixed step: every step is accepted at
// the first try, and the deviation from local equilibrium after the steps
// is at most (e0 - eps_eq) / (lambda dt), the bound of the implicit
// relaxation (1 / (1 + lambda dt) per BDF1 step, less for the BDF2 ones).
TEST(FluctuationEnergy, LargeLambdaTimesStepGivesLocalEquilibrium)
{
  const double dt = 0.05, e0 = 0.1;
  for (const double lambda_dt : {1e-2, 1., 1e2, 1e4, 1e8})
    {
      const double  lambda = lambda_dt / dt;
      int           code   = -1;
      const Summary s      = run_scene(
        relaxation,
        "energy_ap_" + str(lambda_dt),
        {{"fluctuation energy/relaxation rate", str(lambda)},
              {"loads/function constants", "gamma=10, a=0.1, Te=1, e0=0.1, lambda=" + str(lambda)},
              {"time stepping/end time", "0.5"}},
        MPI_COMM_WORLD,
        &code);
      ASSERT_EQ(code, micropolar::exit_success) << "lambda dt = " << lambda_dt;
      EXPECT_EQ(s.measure("steps"), 10);
      EXPECT_EQ(s.measure("step_cuts"), 0);
      EXPECT_GE(s.measure("minimum_fluctuation_energy"), 0.);
      const double deviation = std::abs(s.measure("mean_fluctuation_energy") - equilibrium);
      if (lambda_dt >= 1e2)
        EXPECT_LE(deviation, (e0 - equilibrium) / lambda_dt) << "lambda dt = " << lambda_dt;
      // and against the exact relaxation (round-off once it has relaxed)
      EXPECT_LT(s.measure("fluctuation_energy_l2_relative_error"), lambda_dt < 1e2 ? 1e-2 : 1e-9)
        << "lambda dt = " << lambda_dt;
    }
}

// No flow, kappa > 0: the mode cos(2 pi x) decays at kappa k^2 / rho.
// Q2 in space (h^3) and BDF2 in time (dt^2): halving both divides the
// error by at least 4.
TEST(FluctuationEnergy, FourierModeDecaysAtTheHeatEquationRate)
{
  double error[2];
  for (unsigned int k = 0; k < 2; ++k)
    {
      int           code = -1;
      const Summary s    = run_scene(conduction,
                                  "energy_conduction_" + std::to_string(k),
                                  {{"time stepping/time step", str(0.01 / (1 << k))},
                                      {"geometry/global refinements", std::to_string(3 + k)}},
                                  MPI_COMM_WORLD,
                                  &code);
      ASSERT_EQ(code, micropolar::exit_success);
      error[k] = s.measure("fluctuation_energy_l2_relative_error");
    }
  // budget: BDF2 phase error (r dt)^2 r t / 3 of the mode 0.5 exp(-1.3)
  // (r = kappa k^2 / rho = 6.6, dt = 0.01, t = 0.2): 2.5e-4 of |eps| ~ 1
  EXPECT_LT(error[0], 5e-4);
  EXPECT_GE(std::log2(error[0] / error[1]), 1.8);
}

// The steady conduction layer of the fast chute at a prescribed wall
// value: L2 errors at the element's rate, degree + 1.
TEST(FluctuationEnergy, ConductionLayerConvergesAtTheElementRate)
{
  for (const unsigned int degree : {1u, 2u})
    {
      double error[2];
      for (unsigned int k = 0; k < 2; ++k)
        {
          int           code = -1;
          const Summary s =
            run_scene(layer,
                      "energy_layer_q" + std::to_string(degree) + "_" + std::to_string(k),
                      {{"fluctuation energy/degree", std::to_string(degree)},
                       {"geometry/global refinements", std::to_string(2 + k)}},
                      MPI_COMM_WORLD,
                      &code);
          ASSERT_EQ(code, micropolar::exit_success);
          error[k] = s.measure("fluctuation_energy_l2_relative_error");
          EXPECT_GE(s.measure("minimum_fluctuation_energy"), 0.);
        }
      EXPECT_GE(std::log2(error[0] / error[1]), degree + 1 - 0.2) << "degree " << degree;
    }
}

// An inflow q at the base (kappa d eps/dn = q) and eps = 0 at the free
// surface (model.md 4.6): eps = eps_eq (1 - cosh(k (1 - y))) + B sinh(k (1 - y)),
// B = (q / (kappa k) + eps_eq sinh k) / cosh k.
TEST(FluctuationEnergy, InflowAtTheBaseAndZeroAtTheSurface)
{
  const std::string exact =
    "3/100*Te*a^2*gamma^2*(1 - cosh(sqrt(rho*lambda/kappa)*(1 - y))) + "
    "(q/(kappa*sqrt(rho*lambda/kappa)) + 3/100*Te*a^2*gamma^2*sinh(sqrt(rho*lambda/kappa)))/"
    "cosh(sqrt(rho*lambda/kappa))*sinh(sqrt(rho*lambda/kappa)*(1 - y))";
  double error[2];
  for (unsigned int k = 0; k < 2; ++k)
    {
      int           code = -1;
      const Summary s =
        run_scene(layer,
                  "energy_inflow_" + std::to_string(k),
                  {{"loads/function constants",
                    "gamma=10, a=0.1, Te=1, q=0.002, kappa=0.003, lambda=1, rho=0.3"},
                   {"fluctuation energy/prescribed value", "3: 0"},
                   {"fluctuation energy/inflow", "2: q"},
                   {"fluctuation energy/exact value", exact},
                   {"geometry/global refinements", std::to_string(2 + k)}},
                  MPI_COMM_WORLD,
                  &code);
      ASSERT_EQ(code, micropolar::exit_success);
      error[k] = s.measure("fluctuation_energy_l2_relative_error");
    }
  EXPECT_LT(error[1], 1e-4);
  EXPECT_GE(std::log2(error[0] / error[1]), 2.8);
}

// A step of eps (0 on half the domain) conducted with no flow: with
// degree 1, lumped mass and BDF1 every state is >= 0 by construction; with
// the consistent mass a small step undershoots below zero, which the run
// never accepts: the step is cut (smaller steps undershoot more), and the
// run stops with exit code 3 naming where and when.
TEST(FluctuationEnergy, NegativeEnergyIsNeverAccepted)
{
  const std::map<std::string, std::string> step = {
    {"fluctuation energy/initial value", "x < 0.5 ? 1 : 0"},
    {"fluctuation energy/exact value", ""},
    {"fluctuation energy/degree", "1"},
    {"time stepping/scheme", "bdf1"},
    {"time stepping/time step", "1e-4"},
    {"time stepping/end time", "1e-3"},
    {"time stepping/max step cuts", "2"}};
  {
    auto changes                              = step;
    changes["fluctuation energy/lumped mass"] = "true";
    int           code                        = -1;
    const Summary s =
      run_scene(conduction, "energy_positive_lumped", changes, MPI_COMM_WORLD, &code);
    ASSERT_EQ(code, micropolar::exit_success);
    EXPECT_GE(s.measure("minimum_fluctuation_energy"), 0.);
    EXPECT_EQ(s.measure("steps"), 10);
  }
  {
    auto changes                              = step;
    changes["fluctuation energy/lumped mass"] = "false";
    int           code                        = -1;
    const Summary s =
      run_scene(conduction, "energy_positive_consistent", changes, MPI_COMM_WORLD, &code);
    EXPECT_EQ(code, micropolar::exit_numerical_failure);
    EXPECT_EQ(s.text("status"), "failed");
    EXPECT_NE(s.text("message").find("negative fluctuation energy"), std::string::npos)
      << s.text("message");
    EXPECT_GE(s.measure("minimum_fluctuation_energy"), 0.);
  }
}
