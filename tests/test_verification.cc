// Verification against exact solutions (model.md 4.1 and a manufactured
// solution): convergence at the optimal rates, the classical limit and the
// decoupling of the spin.
#include <gtest/gtest.h>

#include "test_support.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace micropolar;
using micropolar::testing::run_scene;

// model.md 4.1 with Q2-Q1 over six cycles: L2 rates of u and omega at least
// k + 1.8 = 2.8 over the last three cycles, finest relative error < 1e-7.
TEST(Poiseuille, ConvergesAtOptimalRateDegree1)
{
  const Summary s = run_scene("prm/micropolar_poiseuille.prm", "poiseuille_k1");
  EXPECT_GE(s.measure("velocity_l2_rate"), 2.8);
  EXPECT_GE(s.measure("spin_l2_rate"), 2.8);
  EXPECT_GE(s.measure("velocity_h1_rate"), 1.8);
  EXPECT_LT(s.measure("velocity_l2_relative_error"), 1e-7);
  EXPECT_LT(s.measure("spin_l2_relative_error"), 1e-6);
  EXPECT_GE(s.measure("cycles"), 5);
}

// Q3-Q2: rates at least k + 1.8 = 3.8.
TEST(Poiseuille, ConvergesAtOptimalRateDegree2)
{
  const Summary s =
    run_scene("prm/micropolar_poiseuille.prm",
              "poiseuille_k2",
              {{"discretization/pressure degree", "2"}, {"verification/convergence cycles", "5"}});
  EXPECT_GE(s.measure("velocity_l2_rate"), 3.8);
  EXPECT_GE(s.measure("spin_l2_rate"), 3.8);
  EXPECT_LT(s.measure("velocity_l2_relative_error"), 1e-7);
}

// Classical limit: no spin, constant viscosity 3 chi/20: the Stokes
// parabola, which Q2 reproduces to round-off.
TEST(Poiseuille, ClassicalLimitIsTheStokesParabola)
{
  const Summary s = run_scene("prm/micropolar_poiseuille.prm",
                              "poiseuille_classical",
                              {{"scene/spin", "false"},
                               {"boundary conditions/spin", ""},
                               {"verification/convergence cycles", "2"}});
  EXPECT_LT(s.measure("velocity_l2_relative_error"), 1e-10);
  EXPECT_LT(s.measure("pressure_l2_error"), 1e-9);
}

// Coupling c chi -> 0: the velocity tends to the Stokes parabola and the
// spin, driven only through the coupling, vanishes.
TEST(Poiseuille, SpinDecouplesAsCouplingVanishes)
{
  const std::map<std::string, std::string> base = {{"scene/job", "run"},
                                                   {"geometry/global refinements", "3"}};
  auto                                     with = [&](const std::string &c) {
    auto changes                                   = base;
    changes["material/rotational coupling factor"] = c;
    return changes;
  };
  const Summary coupled =
    run_scene("prm/micropolar_poiseuille.prm", "poiseuille_coupled", with("1"));
  const Summary weak = run_scene("prm/micropolar_poiseuille.prm", "poiseuille_weak", with("1e-4"));
  const Summary decoupled =
    run_scene("prm/micropolar_poiseuille.prm", "poiseuille_decoupled", with("1e-8"));
  const double ratio_weak = weak.measure("spin_l2_norm") / coupled.measure("spin_l2_norm");
  const double ratio_decoupled =
    decoupled.measure("spin_l2_norm") / coupled.measure("spin_l2_norm");
  EXPECT_LT(ratio_weak, 1e-2);
  EXPECT_LT(ratio_decoupled, 1e-3 * ratio_weak);
  // against the exact solution with the same (weak) coupling
  EXPECT_LT(decoupled.measure("velocity_l2_relative_error"), 1e-6);
  EXPECT_LT(weak.measure("velocity_l2_relative_error"), 1e-5);
}

// The iterative solver (FGMRES, block preconditioner, AMG) gives the
// direct solver's answer to its tolerance.
TEST(Poiseuille, IterativeSolverAgreesWithDirect)
{
  const std::map<std::string, std::string> base    = {{"scene/job", "run"},
                                                      {"geometry/global refinements", "3"}};
  auto                                     changes = base;
  changes["linear solver/type"]                    = "fgmres";
  changes["linear solver/tolerance"]               = "1e-12";
  const Summary direct = run_scene("prm/micropolar_poiseuille.prm", "poiseuille_direct", base);
  const Summary iterative =
    run_scene("prm/micropolar_poiseuille.prm", "poiseuille_fgmres", changes);
  EXPECT_NEAR(iterative.measure("velocity_l2_error"),
              direct.measure("velocity_l2_error"),
              1e-9 * direct.measure("velocity_l2_error"));
  EXPECT_NEAR(iterative.measure("spin_l2_error"),
              direct.measure("spin_l2_error"),
              1e-9 * direct.measure("spin_l2_error"));
  EXPECT_GT(iterative.measure("linear_iterations"), 1);
}

// Every term active in 2D (transient and convective inertia, coupling,
// couple stress): optimal rates, and a consistent Newton tangent.
TEST(Manufactured, ConvergesAtOptimalRate2D)
{
  const Summary s = run_scene("prm/manufactured_2d.prm", "manufactured_2d");
  EXPECT_GE(s.measure("velocity_l2_rate"), 2.8);
  EXPECT_GE(s.measure("spin_l2_rate"), 2.8);
  EXPECT_GE(s.measure("pressure_l2_rate"), 1.8);
  EXPECT_GE(s.measure("velocity_h1_rate"), 1.8);
}

TEST(Manufactured, ConvergesAtOptimalRate3D)
{
  const Summary s = run_scene("prm/manufactured_3d.prm", "manufactured_3d");
  EXPECT_GE(s.measure("velocity_l2_rate"), 2.8);
  EXPECT_GE(s.measure("spin_l2_rate"), 2.8);
  EXPECT_GE(s.measure("pressure_l2_rate"), 1.8);
}

TEST(Manufactured, NewtonTangentIsConsistent)
{
  for (const std::string dimension : {"2", "3"})
    {
      const Summary s = run_scene("prm/manufactured_" + dimension + "d.prm",
                                  "manufactured_jacobian_" + dimension,
                                  {{"nonlinear solver/check jacobian", "true"},
                                   {"verification/convergence cycles", "2"},
                                   {"linear solver/type", "direct"}});
      EXPECT_LT(s.measure("jacobian_relative_difference"), 1e-6) << dimension << "D";
      EXPECT_GT(s.measure("jacobian_relative_difference"), 0.) << dimension << "D";
      // quadratic convergence: few iterations per step
      EXPECT_LE(s.measure("nonlinear_iterations") / s.measure("steps"), 5.) << dimension << "D";
    }
}

// A step whose Newton iteration fails is retried with a cut time step; the
// run then goes on (and the step grows back) and stays exact in time.
TEST(NumericalFailure, StepIsCutAndRetried)
{
  int           code = -1;
  const Summary s    = run_scene("prm/manufactured_2d.prm",
                              "failure_cut",
                              {{"verification/convergence cycles", "2"},
                                  {"time stepping/time step", "2"},
                                  {"time stepping/end time", "2"},
                                  {"nonlinear solver/max iterations", "3"}},
                              MPI_COMM_WORLD,
                              &code);
  EXPECT_EQ(code, 0);
  EXPECT_GE(s.measure("step_cuts"), 1);
  EXPECT_NEAR(s.measure("final_time"), 2., 1e-12);
  EXPECT_GE(s.measure("velocity_l2_rate"), 2.8);
}

// When no cut helps, the run stops with a clear message and exit code 3.
TEST(NumericalFailure, StopsCleanlyAfterBoundedCuts)
{
  int           code = -1;
  const Summary s    = run_scene("prm/manufactured_2d.prm",
                              "failure_stop",
                              {{"verification/convergence cycles", "2"},
                                  {"time stepping/time step", "2"},
                                  {"time stepping/end time", "2"},
                                  {"time stepping/max step cuts", "3"},
                                  {"nonlinear solver/max iterations", "2"}},
                              MPI_COMM_WORLD,
                              &code);
  EXPECT_EQ(code, 3);
  const std::string json = micropolar::testing::read_text("test_output/failure_stop/summary.json");
  EXPECT_NE(json.find("\"status\": \"failed\""), std::string::npos);
  EXPECT_NE(json.find("failed after 3 step cuts"), std::string::npos);
  EXPECT_NE(json.find("did not converge in 2 iterations"), std::string::npos);
}

// A NaN in the equations is detected: never written out as a result.
TEST(NumericalFailure, NotANumberIsDetected)
{
  int code = -1;
  run_scene("prm/micropolar_poiseuille.prm",
            "failure_nan",
            {{"scene/job", "run"},
             {"verification/exact solution", "none"},
             {"time stepping/scheme", "bdf1"},
             {"time stepping/end time", "0.3"},
             {"time stepping/max step cuts", "2"},
             {"loads/body force", "1/(x-x); 0"}},
            MPI_COMM_WORLD,
            &code);
  EXPECT_EQ(code, 3);
  const std::string json = micropolar::testing::read_text("test_output/failure_nan/summary.json");
  EXPECT_NE(json.find("not a number"), std::string::npos);
  // only the initial state was written
  EXPECT_TRUE(std::filesystem::exists("test_output/failure_nan/solution_0000.pvtu"));
  EXPECT_FALSE(std::filesystem::exists("test_output/failure_nan/solution_0001.pvtu"));
}

// The same scene read from a Gmsh file gives the generator's result.
TEST(Poiseuille, GmshMeshGivesTheSameResult)
{
  const std::map<std::string, std::string> changes = {{"verification/convergence cycles", "3"}};
  const Summary                            generated =
    run_scene("prm/micropolar_poiseuille.prm", "poiseuille_generated", changes);
  const Summary read = run_scene("prm/poiseuille_gmsh.prm", "poiseuille_gmsh", changes);
  EXPECT_NEAR(read.measure("velocity_l2_error"), generated.measure("velocity_l2_error"), 1e-12);
  EXPECT_NEAR(read.measure("spin_l2_error"), generated.measure("spin_l2_error"), 1e-12);
}

// The profile written across the channel against model.md 4.1, written out
// here independently of the solver's exact-solution class.
TEST(Poiseuille, ProfileMatchesEringenSolution)
{
  run_scene("prm/micropolar_poiseuille.prm",
            "poiseuille_profile",
            {{"verification/convergence cycles", "5"}});
  const double a = 0.25, chi = 1., G = 1., h = 1.;
  const double mu = -chi / 10., kappa = chi / 2., gamma = 2. * a * a * chi / 5.;
  const double lambda = std::sqrt(kappa * (2. * mu + kappa) / (gamma * (mu + kappa)));
  EXPECT_NEAR(lambda, std::sqrt(15.) / (4. * a), 1e-12);
  const double K = G / (2. * mu + kappa);
  const auto   profile =
    micropolar::testing::read_profile("test_output/poiseuille_profile/profile_0000.csv");
  EXPECT_EQ(profile.header,
            "s,x,y,velocity_x,velocity_y,spin,pressure,omega_hat,chi,shear_stress,stress_ratio,"
            "relative_spin,density");
  const std::size_t rows  = profile.rows.size();
  double            max_u = 0., max_du = 0., max_dw = 0., max_dstress = 0.;
  for (const auto &v : profile.rows)
    {
      ASSERT_EQ(v.size(), 13u);
      EXPECT_EQ(v[12], 1.); // material/density
      const double y = v[2];
      const double u =
        K * (h * h - y * y -
             kappa * h / ((mu + kappa) * lambda) * (std::cosh(lambda * h) - std::cosh(lambda * y)) /
               std::sinh(lambda * h));
      const double w = K * (y - h * std::sinh(lambda * y) / std::sinh(lambda * h));
      max_u          = std::max(max_u, std::abs(u));
      max_du         = std::max(max_du, std::abs(v[3] - u));
      max_dw         = std::max(max_dw, std::abs(v[5] - w));
      // momentum balance across the channel: d(T_xy)/dy + G = 0, T_xy odd in y
      max_dstress = std::max(max_dstress, std::abs(v[9] + G * y));
      EXPECT_NEAR(v[8], chi, 1e-14);
    }
  // the stress is a gradient, one order below the velocity (largest at the
  // walls: 4.9e-4 on this mesh)
  EXPECT_LT(max_dstress, 1e-3 * G * h);
  EXPECT_EQ(rows, 81u);
  EXPECT_LT(max_du, 1e-5 * max_u);
  EXPECT_LT(max_dw, 1e-5 * max_u);
  EXPECT_GT(max_u, 1.); // a real flow: u(0) = 10/3 (1 - ...)
}

// The steady manufactured problem (no time derivative in the forcing),
// with convective inertia: Newton on the steady equations.
TEST(Manufactured, SteadyConvergesAtOptimalRate2D)
{
  const Summary s =
    run_scene("prm/manufactured_2d.prm",
              "manufactured_2d_steady",
              {{"time stepping/scheme", "steady"}, {"verification/convergence cycles", "4"}});
  EXPECT_GE(s.measure("velocity_l2_rate"), 2.8);
  EXPECT_GE(s.measure("spin_l2_rate"), 2.8);
  EXPECT_GE(s.measure("pressure_l2_rate"), 1.8);
}

// Time discretization: the manufactured solution with a factor 1 + sin t on
// a fine Q4-Q3 mesh (space error far below the time error), dt halved
// twice: BDF1 converges at order 1 and BDF2 at order 2.
TEST(Manufactured, TimeSteppingOrder)
{
  for (const std::string scheme : {"bdf1", "bdf2"})
    {
      std::vector<double> errors;
      for (const std::string dt : {"0.1", "0.05", "0.025"})
        {
          const Summary s = run_scene("prm/manufactured_2d.prm",
                                      "manufactured_time_" + scheme + "_" + dt,
                                      {{"scene/job", "run"},
                                       {"verification/manufactured time profile", "sine"},
                                       {"discretization/pressure degree", "3"},
                                       {"geometry/global refinements", "2"},
                                       {"time stepping/scheme", scheme},
                                       {"time stepping/time step", dt},
                                       {"time stepping/end time", "0.5"},
                                       {"output/vtu", "false"}});
          errors.push_back(s.measure("velocity_l2_error"));
        }
      const double order_1  = std::log2(errors[0] / errors[1]);
      const double order_2  = std::log2(errors[1] / errors[2]);
      const double expected = scheme == "bdf1" ? 1. : 2.;
      EXPECT_GT(std::min(order_1, order_2), expected - 0.2) << scheme;
      EXPECT_LT(std::max(order_1, order_2), expected + 0.3) << scheme;
    }
}

// An exact solution given by expressions (verification/exact solution =
// expressions) on the Stokes limit (no spin, no convection, eta = 3 chi/20 = 1): the
// divergence-free v = (y^2, x^2) and p = x + y lie in the Q2-Q1 space, so
// with the body force -eta lap v + grad p = (-1, -1) and exact velocity on
// the boundary the discrete solution is exact to round-off; a body force
// with the wrong sign, or exact values that missed a field, would leave an
// O(1) error. The same scene with a Q2-exact but wrong pressure shows the
// pressure error is measured.
TEST(ExpressionSolution, StokesPolynomialIsReproducedExactly)
{
  const std::map<std::string, std::string> scene = {
    {"scene/job", "run"},
    {"scene/spin", "false"},
    {"boundary conditions/spin", ""},
    {"boundary conditions/periodic", ""},
    {"boundary conditions/velocity", "0: exact, 1: exact, 2: exact, 3: exact"},
    {"material/newtonian/chi", "6.666666666666667"},
    {"material/convective inertia", "false"},
    {"geometry/generator arguments", "2,2 : 0,0 : 1,1 : true"},
    {"geometry/global refinements", "2"},
    {"loads/body force", "-1; -1"},
    {"verification/exact solution", "expressions"},
    {"verification/exact velocity", "y^2; x^2"},
    {"verification/exact pressure", "x + y"},
    {"output/vtu", "false"},
    {"output/profile", ""}};
  const Summary s = run_scene("prm/micropolar_poiseuille.prm", "expression_stokes", scene);
  EXPECT_LT(s.measure("velocity_l2_relative_error"), 1e-10);
  EXPECT_LT(s.measure("velocity_h1_error"), 1e-6); // difference-quotient gradients
  EXPECT_LT(s.measure("pressure_l2_error"), 1e-9);
  EXPECT_GT(s.measure("pressure_l2_norm"), 0.1);

  auto wrong                           = scene;
  wrong["verification/exact pressure"] = "2 * (x + y)";
  const Summary w = run_scene("prm/micropolar_poiseuille.prm", "expression_stokes_wrong", wrong);
  EXPECT_GT(w.measure("pressure_l2_error"), 0.1);
}
