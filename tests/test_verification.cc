// Verification against exact solutions (model.md 4.1 and a manufactured
// solution): convergence at the optimal rates, the classical limit and the
// decoupling of the spin.
#include <gtest/gtest.h>

#include "test_support.h"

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
  const Summary s = run_scene("prm/micropolar_poiseuille.prm",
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
  const std::map<std::string, std::string> base = {{"scene/job", "run"}, {"geometry/global refinements", "3"}};
  auto with = [&](const std::string &c) {
    auto changes = base;
    changes["material/rotational coupling factor"] = c;
    return changes;
  };
  const Summary coupled   = run_scene("prm/micropolar_poiseuille.prm", "poiseuille_coupled", with("1"));
  const Summary weak      = run_scene("prm/micropolar_poiseuille.prm", "poiseuille_weak", with("1e-4"));
  const Summary decoupled = run_scene("prm/micropolar_poiseuille.prm", "poiseuille_decoupled", with("1e-8"));
  const double  ratio_weak      = weak.measure("spin_l2_norm") / coupled.measure("spin_l2_norm");
  const double  ratio_decoupled = decoupled.measure("spin_l2_norm") / coupled.measure("spin_l2_norm");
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
  const std::map<std::string, std::string> base = {{"scene/job", "run"}, {"geometry/global refinements", "3"}};
  auto changes = base;
  changes["linear solver/type"]      = "fgmres";
  changes["linear solver/tolerance"] = "1e-12";
  const Summary direct    = run_scene("prm/micropolar_poiseuille.prm", "poiseuille_direct", base);
  const Summary iterative = run_scene("prm/micropolar_poiseuille.prm", "poiseuille_fgmres", changes);
  EXPECT_NEAR(iterative.measure("velocity_l2_error"), direct.measure("velocity_l2_error"), 1e-9 * direct.measure("velocity_l2_error"));
  EXPECT_NEAR(iterative.measure("spin_l2_error"), direct.measure("spin_l2_error"), 1e-9 * direct.measure("spin_l2_error"));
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
