// The fast regime's balances (scene/equations = fast) in simple shear
// against model.md 4.3: Bagnold's state held to the regularization's
// size over a decade of shear rates, the mass conserved, a perturbed
// density relaxing to uniform shear, the automatic-differentiation tangent
// against a difference quotient, and a density within 1e-6 of close
// packing that never reaches it.
#include <micropolar/core/run_control.h>

#include <gtest/gtest.h>

#include "test_support.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

using micropolar::Summary;
using micropolar::testing::run_scene;
using micropolar::testing::str;

namespace
{
  const std::string shear = "prm/fast_simple_shear.prm";
  // the scene's law and gap: rho0 0.64, T_e 1, a 0.2, mu 0.5, rho_s 1, depth 1, area 1/8
  constexpr double rho0 = 0.64, partition = 1., a = 0.2, mu = 0.5, area = 0.125;
  constexpr double micropolar_scene_radius = a;

  struct Bagnold
  {
    double pressure, shear_stress, ratio;
  };

  /// model.md 4.3 at density rho and shear rate gamma, for grains of radius @p a.
  Bagnold bagnold(const double rho, const double gamma, const double a = micropolar_scene_radius)
  {
    const double crowding   = rho0 * rho / (rho0 - rho);
    const double occupation = std::cbrt(rho);
    const double C = 2. * std::sqrt(6.) / 5. * partition * mu * a * a * occupation * crowding;
    return {3. / 50. * partition * a * a * crowding * gamma * gamma,
            3. * std::sqrt(15.) / 200. * C * gamma * gamma,
            3. * std::sqrt(10.) / 10. * mu * occupation};
  }

  /// The generator arguments of a periodic 2D column of @p cells square
  /// cells of total @p height (one cell across).
  std::string column_of_cells(const unsigned int cells, const double height)
  {
    return "1," + std::to_string(cells) + " : 0,0 : " + str(height / cells) + "," + str(height) +
           " : true";
  }

  /// Runs @p prm_file with the Jacobian check at every Newton iteration:
  /// the assembled tangent against a central difference of the residual.
  void expect_exact_tangent(const std::string                 &prm_file,
                            const std::string                 &name,
                            std::map<std::string, std::string> changes)
  {
    changes["nonlinear solver/check jacobian"] = "true";
    int           code                         = -1;
    const Summary s = run_scene(prm_file, name, changes, MPI_COMM_WORLD, &code);
    ASSERT_EQ(code, micropolar::exit_success);
    EXPECT_LT(s.measure("jacobian_relative_difference"), 1e-6);
  }
} // namespace

// Uniform shear at rho = 0.3 held for 10 steps: p, sigma_yx and their
// ratio against 4.3, both as the volume means of the law at the solved
// state and as the force on the moving wall (the reaction of its
// velocity unknowns in the assembled residual: a wrong chi or p in the
// assembly changes it). Error budget: the regularization delta = 1e-6 adds
// delta^2 / omega_hat^2 = 6.7e-12 / gamma^2 to p; round-off 1e-13.
TEST(FastFlow, SimpleShearHoldsBagnoldsStateOverADecadeOfRates)
{
  for (const double gamma : {1., std::sqrt(10.), 10.})
    {
      int           code = -1;
      const Summary s    = run_scene(
        shear,
        "fast_shear_" + str(gamma),
        {{"initial state/density", "rho_m"},
            {"loads/function constants", "U=" + str(gamma) + ", rho_m=0.3, pi=3.141592653589793"},
            {"time stepping/end time", "0.5"}},
        MPI_COMM_WORLD,
        &code);
      ASSERT_EQ(code, micropolar::exit_success);
      const Bagnold exact  = bagnold(0.3, gamma);
      const double  budget = 6.7e-12 / (gamma * gamma) + 1e-12;
      EXPECT_NEAR(s.measure("mean_shear_rate"), gamma, 1e-12 * gamma);
      EXPECT_NEAR(s.measure("mean_pressure"), exact.pressure, 2 * budget * exact.pressure);
      EXPECT_NEAR(
        s.measure("mean_shear_stress"), exact.shear_stress, 2 * budget * exact.shear_stress);
      EXPECT_NEAR(s.measure("mean_shear_stress") / s.measure("mean_pressure"),
                  exact.ratio,
                  4 * budget * exact.ratio);
      // the force on the moving wall, from the residual of the momentum
      // balance (the assembly's chi and p, not the law's at the solved state)
      EXPECT_NEAR(
        s.measure("wall_force_x_3") / area, exact.shear_stress, 2 * budget * exact.shear_stress);
      EXPECT_NEAR(s.measure("wall_force_y_3") / area, -exact.pressure, 2 * budget * exact.pressure);
      EXPECT_NEAR(s.measure("wall_force_x_2"), -s.measure("wall_force_x_3"), 1e-13);
      EXPECT_NEAR(s.measure("max_density"), 0.3, 1e-12);
      EXPECT_NEAR(s.measure("min_density"), 0.3, 1e-12);
      EXPECT_LT(s.measure("max_mass_relative_change"), 1e-12);
    }
}

// A density 0.3 (1 + 0.2 cos 2 pi y) in the shear relaxes to uniform shear
// at the mean density; the mass is conserved by the conservative form of
// the mass balance to round-off (1e-12 over the run), and p and sigma_yx
// approach 4.3 at the mean density as the density range shrinks.
TEST(FastFlow, PerturbedDensityRelaxesToUniformShearWithItsMass)
{
  double range[2], pressure_error[2];
  for (unsigned int k = 0; k < 2; ++k)
    {
      int           code = -1;
      const Summary s    = run_scene(shear,
                                  "fast_relax_" + std::to_string(k),
                                  {{"time stepping/time step", "0.2"},
                                      {"time stepping/end time", k == 0 ? "6" : "12"},
                                      {"output/vtu", "false"}},
                                  MPI_COMM_WORLD,
                                  &code);
      ASSERT_EQ(code, micropolar::exit_success);
      EXPECT_LT(s.measure("max_mass_relative_change"), 1e-12);
      EXPECT_EQ(s.measure("step_cuts"), 0);
      const double  mean  = s.measure("mass") / area;
      const Bagnold exact = bagnold(mean, 10.);
      range[k]            = s.measure("max_density") - s.measure("min_density");
      pressure_error[k]   = std::abs(s.measure("mean_pressure") / exact.pressure - 1.);
    }
  EXPECT_LT(range[0], 0.12); // the initial range is 0.12
  // measured: 0.038 at t = 6 and 0.024 at t = 12 (a decay rate of 0.077)
  EXPECT_LT(range[1], 0.8 * range[0]);
  EXPECT_LT(pressure_error[1], pressure_error[0]);
}

// The tangent of the fast assembly (automatic differentiation of the cell
// residual, the law's partial derivatives) against a central difference
// of the residual, at every Newton iteration.
TEST(FastFlow, TangentIsTheDerivativeOfTheResidual)
{
  expect_exact_tangent(shear, "fast_jacobian", {{"time stepping/end time", "0.15"}});
}

// rho0 - rho = 1e-6 rho0: C and p are 1e6 times larger; the steps converge
// (measured: no cut, 1.3 Newton iterations per step with ln p the unknown;
// 5 cuts with p itself) and the density, rho0 p/(p + K) < rho0 by
// construction, never reaches rho0.
TEST(FastFlow, DensityNearClosePackingNeverReachesIt)
{
  int           code = -1;
  const Summary s =
    run_scene(shear,
              "fast_dense",
              {{"initial state/density", "0.64*(1 - 1e-6)"}, {"time stepping/end time", "1"}},
              MPI_COMM_WORLD,
              &code);
  EXPECT_EQ(code, micropolar::exit_success);
  EXPECT_LT(s.measure("max_density"), rho0);
  EXPECT_NEAR(s.measure("max_density"), rho0 * (1. - 1e-6), 1e-12);
  EXPECT_LT(s.measure("max_mass_relative_change"), 1e-12);
  std::cout << "near close packing: " << s.measure("steps") << " steps, " << s.measure("step_cuts")
            << " cuts, " << s.measure("nonlinear_iterations") / s.measure("steps")
            << " Newton iterations per step" << std::endl;
}

// The same uniform shear in 3D (periodic in x and z): p and sigma_yx of 4.3.
TEST(FastFlow, SimpleShearIn3D)
{
  int           code = -1;
  const Summary s    = run_scene("prm/fast_simple_shear_3d.prm",
                              "fast_shear_3d",
                              {{"time stepping/end time", "0.1"}, {"output/vtu", "false"}},
                              MPI_COMM_WORLD,
                              &code);
  ASSERT_EQ(code, micropolar::exit_success);
  const Bagnold exact  = bagnold(0.3, 10.);
  const double  budget = 6.7e-12 / 100. + 1e-12;
  EXPECT_NEAR(s.measure("mean_pressure"), exact.pressure, 2 * budget * exact.pressure);
  EXPECT_NEAR(s.measure("mean_shear_stress"), exact.shear_stress, 2 * budget * exact.shear_stress);
  EXPECT_LT(s.measure("max_mass_relative_change"), 1e-12);
}

// model.md 4.4, reached in time (prm/dilatation.prm): a layer denser than
// the answer dilates under the imposed uniform shear to the hydrostatic
// profile of the formula under the lid. The density's unknown is ln p in
// Q1, so its L2 error falls as h^2 (theory); measured 3.5e-4 and 8.9e-5 on
// 15 and 30 cells at t = 600 (dt 2), where the slow settling mode (decay
// time 58) is below 2e-5. The mass is conserved to round-off (1e-10 is the
// issue's bound), every step is accepted without a cut, and the base
// density is the formula's rho0 / (1 + alpha e^-u0).
TEST(FastFlow, DilatationReachesTheHydrostaticProfileOfTheFormula)
{
  double density_error[2], pressure_error[2];
  for (unsigned int k = 0; k < 2; ++k)
    {
      const unsigned int cells = 15 << k;
      int                code  = -1;
      const Summary      s     = run_scene("prm/dilatation.prm",
                                  "dilatation_" + std::to_string(cells),
                                  {{"geometry/generator arguments", column_of_cells(cells, 3.)},
                                            {"time stepping/time step", "2"},
                                            {"time stepping/end time", "600"},
                                            {"output/vtu", "false"}},
                                  MPI_COMM_WORLD,
                                  &code);
      ASSERT_EQ(code, micropolar::exit_success);
      EXPECT_LT(s.measure("max_mass_relative_change"), 1e-10);
      EXPECT_EQ(s.measure("step_cuts"), 0);
      EXPECT_GT(s.measure("min_density"), 0.);
      EXPECT_LT(s.measure("max_density"), rho0);
      density_error[k]  = s.measure("fast_state_density_error");
      pressure_error[k] = s.measure("fast_state_pressure_error");
    }
  const double density_rate  = std::log2(density_error[0] / density_error[1]);
  const double pressure_rate = std::log2(pressure_error[0] / pressure_error[1]);
  EXPECT_GT(density_rate, 1.8) << density_error[0] << " " << density_error[1];
  EXPECT_LT(density_rate, 2.3);
  EXPECT_GT(pressure_rate, 1.8) << pressure_error[0] << " " << pressure_error[1];
  // the error budget on 30 cells: the measured 8.9e-5 and 2e-5 of transient
  EXPECT_LT(density_error[1], 1.2e-4);
}

// model.md 4.6 in time (prm/chute_fast.prm), a finding: started from the
// exact steady chute, the layer leaves it. At fixed pressure the law's
// stress ratio falls as the shear rate rises (rate weakening), and the
// uniform state is unstable: the base compacts, the top thins. The
// departure of the largest density (at the base) grows, measured 0.0471
// at t = 30 and 0.1325 at t = 60 on 16 cells, 0.0473 and 0.1334 on 32 (a
// growth rate of 0.034 per unit time), and is a property of the model,
// not of the mesh: the two agree within 10 % of it (measured 0.7 %). The mass is conserved to
// round-off throughout and no step is cut.
namespace
{
  /**
   * The departure of the largest density from the exact chute state of
   * 4.6 (18 deg) of the chute scene @p prm_file on 16 and 32 cells at the
   * two end times @p ends, each run with its mass conserved to 1e-10, no
   * step cut and the exact density of the law.
   */
  std::array<std::array<double, 2>, 2> chute_departures(const std::string &prm_file,
                                                        const std::string &name,
                                                        const char *const (&ends)[2])
  {
    const double rho = std::pow(10. * std::tan(18. * M_PI / 180.) / (3. * std::sqrt(10.) * mu), 3);
    std::array<std::array<double, 2>, 2> departure{};
    for (unsigned int k = 0; k < 2; ++k)
      for (unsigned int e = 0; e < 2; ++e)
        {
          const unsigned int cells = 16 << k;
          int                code  = -1;
          const Summary      s     = run_scene(prm_file,
                                      name + "_" + std::to_string(cells) + "_" + std::to_string(e),
                                      {{"geometry/generator arguments", column_of_cells(cells, 1.)},
                                                {"time stepping/end time", ends[e]},
                                                {"output/vtu", "false"}},
                                      MPI_COMM_WORLD,
                                      &code);
          EXPECT_EQ(code, micropolar::exit_success);
          EXPECT_LT(s.measure("max_mass_relative_change"), 1e-10);
          EXPECT_EQ(s.measure("step_cuts"), 0);
          EXPECT_NEAR(s.measure("fast_state_exact_density"), rho, 1e-12);
          departure[k][e] = s.measure("max_density") - rho;
        }
    return departure;
  }
} // namespace

TEST(FastFlow, SteadyFastChuteIsAnUnstableStateOfTheModel)
{
  const auto departure = chute_departures("prm/chute_fast.prm", "chute_fast", {"30", "60"});
  for (unsigned int k = 0; k < 2; ++k)
    EXPECT_GT(departure[k][1], 2. * departure[k][0]) << departure[k][0] << " " << departure[k][1];
  EXPECT_NEAR(departure[0][1], departure[1][1], 0.1 * departure[1][1]);
}

// The same chute with the fluctuation-energy closure
// (prm/chute_fast_fluctuation.prm: kappa = 0.1, lambda = 2, the walls
// carrying the flux of the linear eps of 4.6). The exact state is that of
// local equilibrium with eps = eps_eq = 3/100 T_e a^2 gamma_dot^2: at t = 60
// eps matches it within 1 % over the band while the density has left it by
// 0.25 % (a wrong eps_eq, or the walls' flux left out, is off by tens of per
// cent). The state is unstable too, but slower than in local equilibrium:
// the departure of the largest density grows from t = 120 to t = 240 by a
// factor measured as 2.04 on 16 and 2.12 on 32 cells (a rate of 0.006 per
// unit time, against 0.034), and the two meshes agree within 10 % (measured
// 1.6 %). Mass to round-off, no step cut.
TEST(FastFlow, FluctuationEnergyChuteIsUnstableTooButSlower)
{
  const auto departure =
    chute_departures("prm/chute_fast_fluctuation.prm", "chute_fast_fluctuation", {"120", "240"});
  for (unsigned int k = 0; k < 2; ++k)
    {
      EXPECT_GT(departure[k][0], 0.);
      EXPECT_GT(departure[k][1], 1.5 * departure[k][0])
        << departure[k][0] << " " << departure[k][1];
    }
  EXPECT_NEAR(departure[0][1], departure[1][1], 0.1 * departure[1][1]);

  int           code = -1;
  const Summary s    = run_scene("prm/chute_fast_fluctuation.prm",
                              "chute_fast_fluctuation_early",
                              {{"time stepping/end time", "60"}, {"output/vtu", "false"}},
                              MPI_COMM_WORLD,
                              &code);
  ASSERT_EQ(code, micropolar::exit_success);
  EXPECT_LT(s.measure("fast_state_fluctuation_energy_error"), 1e-2);
  EXPECT_LT(s.measure("fast_state_density_error"), 5e-3);
}

// The fluctuation-energy closure coupled to the fast balances
// (prm/fast_simple_shear_fluctuation.prm: velocity, spin, ln p and ln eps
// in one Newton iteration). In uniform shear eps relaxes at the rate
// lambda, eps(t) = eps_eq + (e0 - eps_eq) exp(-lambda t), the density stays
// uniform and p = 2 rho0 rho eps/(rho0 - rho) follows eps exactly; the
// only error is BDF2's, of order (lambda dt)^2 (measured: p to 4.3e-6 at
// dt 0.01, t = 2). The force on the moving wall is the law's sigma_yx =
// 3/20 gamma chi, chi = sqrt(6) mu (a/r) p/omega_hat, at that p.
TEST(FastFlow, FluctuationEnergyRelaxesAtItsRateInTheCoupledBalances)
{
  const double gamma = 10., rho = 0.3, lambda = 2., t = 2.;
  const double equilibrium = 3. / 100. * partition * a * a * gamma * gamma;
  const double eps         = equilibrium * (1. + std::exp(-lambda * t)); // e0 = 2 eps_eq
  const double p           = 2. * rho0 * rho * eps / (rho0 - rho);
  const double omega_hat   = std::sqrt(3. / 20. * gamma * gamma + 1e-12);
  const double sigma       = 3. / 20. * gamma * std::sqrt(6.) * mu * std::cbrt(rho) * p / omega_hat;
  double       pressure_error[2], force_error[2];
  for (unsigned int k = 0; k < 2; ++k)
    {
      int           code = -1;
      const Summary s =
        run_scene("prm/fast_simple_shear_fluctuation.prm",
                  "fast_fluctuation_" + std::to_string(k),
                  {{"time stepping/time step", k == 0 ? "0.02" : "0.01"}, {"output/vtu", "false"}},
                  MPI_COMM_WORLD,
                  &code);
      ASSERT_EQ(code, micropolar::exit_success);
      EXPECT_LT(s.measure("max_mass_relative_change"), 1e-12);
      EXPECT_EQ(s.measure("step_cuts"), 0);
      EXPECT_NEAR(s.measure("max_density"), rho, 1e-12);
      EXPECT_NEAR(s.measure("min_density"), rho, 1e-12);
      pressure_error[k] = std::abs(s.measure("mean_pressure") / p - 1.);
      force_error[k]    = std::abs(s.measure("wall_force_x_3") / area / sigma - 1.);
    }
  EXPECT_GT(std::log2(pressure_error[0] / pressure_error[1]), 1.8)
    << pressure_error[0] << " " << pressure_error[1];
  EXPECT_LT(pressure_error[1], 1e-5);
  // sigma is linear in p at fixed shear: the same relative error
  EXPECT_NEAR(force_error[1], pressure_error[1], 1e-9);
}

// The tangent with the fluctuation energy a field of the Newton iteration:
// the law's derivatives in eps (of rho and chi) and the energy balance's.
TEST(FastFlow, TangentWithTheFluctuationEnergy)
{
  expect_exact_tangent(
    "prm/fast_simple_shear_fluctuation.prm",
    "fast_fluctuation_jacobian",
    {{"initial state/density", "rho_m*(1 + 0.2*cos(2*pi*y))"}, {"time stepping/end time", "0.03"}});
}

// The stiff limit lambda dt = 1e8 in the coupled balances: the implicit
// relaxation gives local equilibrium in the first step, with no step cut and
// no time-step restriction from lambda; the pressure is then the
// local-equilibrium law's of model.md 4.3 (to the regularization's 1e-12
// and the 1e-8 left of the initial excess after one step).
TEST(FastFlow, StiffRelaxationGivesLocalEquilibriumInTheCoupledBalances)
{
  int           code = -1;
  const Summary s    = run_scene("prm/fast_simple_shear_fluctuation.prm",
                              "fast_fluctuation_stiff",
                              {{"fluctuation energy/relaxation rate", "1e10"},
                                  {"time stepping/end time", "0.05"},
                                  {"output/vtu", "false"}},
                              MPI_COMM_WORLD,
                              &code);
  ASSERT_EQ(code, micropolar::exit_success);
  EXPECT_EQ(s.measure("step_cuts"), 0);
  const Bagnold exact = bagnold(0.3, 10.);
  EXPECT_NEAR(s.measure("mean_pressure"), exact.pressure, 1e-8 * exact.pressure);
  EXPECT_NEAR(s.measure("wall_force_x_3") / area, exact.shear_stress, 1e-8 * exact.shear_stress);
  EXPECT_LT(s.measure("nonlinear_iterations") / s.measure("steps"), 6.);
}

// The dilatation in 3D (prm/dilatation_3d.prm: a column of hexahedra,
// periodic in x and z, the imposed spin (0, 0, -gamma/2)) is the plane
// one: at t = 20 its density and pressure errors and its wall force are
// those of the 2D scene on the same 15 cells to 1e-8 (the Newton
// tolerance's), and the mass is conserved.
TEST(FastFlow, DilatationIn3DIsThePlaneDilatation)
{
  const std::map<std::string, std::string> common = {
    {"time stepping/time step", "2"}, {"time stepping/end time", "20"}, {"output/vtu", "false"}};
  auto plane = common, solid = common;
  plane["geometry/generator arguments"] = column_of_cells(15, 3.);
  plane["output/profile"]               = "0.1,0.1 : 0.1,2.9 : 15";
  int           code[2]                 = {-1, -1};
  const Summary two =
    run_scene("prm/dilatation.prm", "dilatation_plane", plane, MPI_COMM_WORLD, &code[0]);
  const Summary three =
    run_scene("prm/dilatation_3d.prm", "dilatation_3d", solid, MPI_COMM_WORLD, &code[1]);
  ASSERT_EQ(code[0], micropolar::exit_success);
  ASSERT_EQ(code[1], micropolar::exit_success);
  for (const std::string name :
       {"fast_state_density_error", "fast_state_pressure_error", "mean_pressure"})
    EXPECT_NEAR(three.measure(name), two.measure(name), 1e-8 * two.measure(name)) << name;
  // forces per unit area: the 3D wall is 0.2 wide in z
  EXPECT_NEAR(three.measure("wall_force_y_3") / 0.2,
              two.measure("wall_force_y_3"),
              1e-8 * std::abs(two.measure("wall_force_y_3")));
  EXPECT_LT(three.measure("max_mass_relative_change"), 1e-10);
}

// The fast regime's iterative path (linear solver/type = fgmres: the block
// preconditioner of the velocity-spin, ln p and ln eps blocks) solves the
// same Newton steps as the direct solver: with the fluctuation energy a
// field and a perturbed density (all three blocks coupled), the same
// number of Newton iterations and the same state. Budget: Newton stops at
// 1e-10 and FGMRES at 1e-10 of the residual, so the two states agree to
// about 1e-10 relative; 1e-8 is asserted.
TEST(FastFlow, IterativeSolverTakesTheDirectSolversSteps)
{
  std::map<std::string, double> result[2];
  for (unsigned int k = 0; k < 2; ++k)
    {
      int           code = -1;
      const Summary s    = run_scene("prm/fast_simple_shear_fluctuation.prm",
                                  std::string("fast_solver_") + (k == 0 ? "direct" : "fgmres"),
                                  {{"initial state/density", "rho_m*(1 + 0.2*cos(2*pi*y))"},
                                      {"time stepping/end time", "0.2"},
                                      {"linear solver/type", k == 0 ? "direct" : "fgmres"},
                                      {"output/vtu", "false"}},
                                  MPI_COMM_WORLD,
                                  &code);
      ASSERT_EQ(code, micropolar::exit_success);
      for (const char *name : {"nonlinear_iterations",
                               "max_density",
                               "min_density",
                               "mean_pressure",
                               "wall_force_x_3",
                               "linear_iterations"})
        result[k][name] = s.measure(name);
    }
  EXPECT_EQ(result[1]["nonlinear_iterations"], result[0]["nonlinear_iterations"]);
  for (const char *name : {"max_density", "min_density", "mean_pressure", "wall_force_x_3"})
    EXPECT_NEAR(result[1][name], result[0][name], 1e-8 * std::abs(result[0][name])) << name;
  // it iterates: more linear iterations than Newton iterations
  EXPECT_GT(result[1]["linear_iterations"], result[1]["nonlinear_iterations"]);
  std::cout << "fgmres: " << result[1]["linear_iterations"] / result[1]["nonlinear_iterations"]
            << " linear iterations per Newton iteration" << std::endl;
}

// The grain size against the layer, a/h from 1e-3 to 0.3 (the issue's
// extreme range; chi scales as a^3 and p as a^2): the uniform shear holds
// Bagnold's state to the regularization's budget at every a, and a
// perturbed density relaxes with every step converging (no cut), the mass
// conserved and 0 < rho < rho0. Measured: 2.35, 2.95, 3.0 and 3.15 Newton
// iterations per step at a/h = 1e-3, 1e-2, 0.1 and 0.3.
TEST(FastFlow, GrainSizeFromAThousandthToAThirdOfTheLayer)
{
  for (const double radius : {1e-3, 1e-2, 0.1, 0.3})
    {
      const std::string name = "fast_radius_" + str(radius);
      int               code = -1;
      const Summary     s    = run_scene(shear,
                                  name + "_uniform",
                                  {{"initial state/density", "rho_m"},
                                          {"material/grain radius", str(radius)},
                                          {"time stepping/end time", "0.25"},
                                          {"output/vtu", "false"}},
                                  MPI_COMM_WORLD,
                                  &code);
      ASSERT_EQ(code, micropolar::exit_success) << radius;
      const Bagnold exact  = bagnold(0.3, 10., radius);
      const double  budget = 6.7e-12 / 100. + 1e-12;
      EXPECT_NEAR(s.measure("mean_pressure"), exact.pressure, 2 * budget * exact.pressure)
        << radius;
      // the wall force is a sum of residual terms of which the inertia's,
      // rho U/dt = 60 per unit area, are the largest: their round-off,
      // 60 x 1e-16, is an absolute floor that matters where sigma_yx ~ a^3
      // is small (1e-6 at a = 1e-3)
      const double round_off = 60. * 1e-16;
      EXPECT_NEAR(s.measure("wall_force_x_3") / area,
                  exact.shear_stress,
                  2 * budget * exact.shear_stress + round_off)
        << radius;

      const Summary p = run_scene(shear,
                                  name + "_perturbed",
                                  {{"material/grain radius", str(radius)},
                                   {"time stepping/end time", "1"},
                                   {"output/vtu", "false"}},
                                  MPI_COMM_WORLD,
                                  &code);
      ASSERT_EQ(code, micropolar::exit_success) << radius;
      EXPECT_EQ(p.measure("step_cuts"), 0) << radius;
      EXPECT_LT(p.measure("max_mass_relative_change"), 1e-12) << radius;
      EXPECT_GT(p.measure("min_density"), 0.) << radius;
      EXPECT_LT(p.measure("max_density"), rho0) << radius;
      std::cout << "a/h = " << radius << ": "
                << p.measure("nonlinear_iterations") / p.measure("steps")
                << " Newton iterations per step" << std::endl;
    }
}

// The fluctuation energy's wall conditions in the fast balances
// (prm/fast_conduction.prm): a layer at rest between a wall held at eps =
// e0 (a Dirichlet condition on ln eps) and a wall through which the flux q
// enters (the boundary term of the energy balance) reaches the conduction
// profile e0 + q y / kappa. ln eps is Q1, so the L2 error falls as h^2
// (measured 5.80e-5, 1.46e-5 and 3.75e-6 on 2 x 16, 4 x 32 and 8 x 64
// cells); the layer is frictionally locked at rest, so the density moves by
// the creep only (measured 2e-6), and the mass is conserved.
TEST(FastFlow, FluctuationEnergyConductsFromAHeldWallToAHeatedOne)
{
  double error[2];
  for (unsigned int k = 0; k < 2; ++k)
    {
      int           code = -1;
      const Summary s =
        run_scene("prm/fast_conduction.prm",
                  "fast_conduction_" + std::to_string(k),
                  {{"geometry/global refinements", std::to_string(k + 1)}, {"output/vtu", "false"}},
                  MPI_COMM_WORLD,
                  &code);
      ASSERT_EQ(code, micropolar::exit_success);
      EXPECT_EQ(s.measure("step_cuts"), 0);
      EXPECT_LT(s.measure("max_mass_relative_change"), 1e-12);
      EXPECT_NEAR(s.measure("min_density"), 0.3, 1e-5);
      EXPECT_NEAR(s.measure("max_density"), 0.3, 1e-5);
      error[k] = s.measure("fluctuation_energy_error");
    }
  EXPECT_GT(std::log2(error[0] / error[1]), 1.8) << error[0] << " " << error[1];
  EXPECT_LT(error[1], 2e-5);
}

// The fast chute in 3D (prm/chute_fast_3d.prm: a column of hexahedra,
// periodic in x and z) is the plane chute: on 16 cells at t = 30 its
// largest and smallest densities, its pressure error against 4.6 and its
// basal force per unit width are those of the 2D scene to 1e-8 (measured:
// 5e-15, 1e-12 and 3e-12), so the instability found in 2D is the 3D
// model's too; the mass is conserved.
TEST(FastFlow, FastChuteIn3DIsThePlaneChute)
{
  const double width = 1. / 16.;
  Summary      s[2];
  for (unsigned int d = 0; d < 2; ++d)
    {
      int code = -1;
      s[d] =
        run_scene(d == 0 ? "prm/chute_fast.prm" : "prm/chute_fast_3d.prm",
                  "chute_fast_plane_" + std::to_string(d + 2),
                  {{"geometry/generator arguments",
                    d == 0 ? column_of_cells(16, 1.)
                           : "1,16,1 : 0,0,0 : " + str(width) + ",1," + str(width) + " : true"},
                   {"time stepping/end time", "30"},
                   {"output/vtu", "false"}},
                  MPI_COMM_WORLD,
                  &code);
      ASSERT_EQ(code, micropolar::exit_success);
      EXPECT_LT(s[d].measure("max_mass_relative_change"), 1e-10);
      EXPECT_EQ(s[d].measure("step_cuts"), 0);
    }
  for (const char *name : {"max_density", "min_density", "fast_state_pressure_error"})
    EXPECT_NEAR(s[1].measure(name), s[0].measure(name), 1e-8 * s[0].measure(name)) << name;
  EXPECT_NEAR(s[1].measure("mass") / width, s[0].measure("mass"), 1e-8 * s[0].measure("mass"));
  EXPECT_NEAR(s[1].measure("wall_force_x_2") / width,
              s[0].measure("wall_force_x_2"),
              1e-8 * std::abs(s[0].measure("wall_force_x_2")));
}

// The plane-shear stability job from its parameter files: the
// local-equilibrium law is found ill-posed (the growth rate of the largest
// |k| grows as |k|^2, at 45 degrees), the law with fluctuation energy
// bounded; growth_rates.csv holds every |k| and direction of the grid.
TEST(FastFlow, PlaneShearStabilityJobTellsTheIllPosedLawFromTheWellPosedOne)
{
  for (const bool fluctuation : {false, true})
    {
      const std::string name =
        fluctuation ? "plane_shear_stability_fluctuation" : "plane_shear_stability";
      int           code = -1;
      const Summary s    = run_scene("prm/" + name + ".prm",
                                  name,
                                  {{"plane shear stability/wave numbers", "10, 1000, 100000"},
                                      {"plane shear stability/angles", "90"}},
                                  MPI_COMM_WORLD,
                                  &code);
      ASSERT_EQ(code, micropolar::exit_success);
      EXPECT_EQ(s.measure("ill_posed"), fluctuation ? 0 : 1);
      EXPECT_EQ(s.table("most_unstable").size(), 3u);
      if (!fluctuation)
        {
          EXPECT_NEAR(s.measure("growth_rate_exponent"), 2., 0.01);
          EXPECT_NEAR(s.measure("largest_growth_rate_angle_deg"), 45., 2.);
        }
      else
        EXPECT_LT(s.measure("largest_growth_rate"), 0.);
      const std::string csv =
        micropolar::testing::read_text("test_output/" + name + "/growth_rates.csv");
      EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3 * 90);
    }
}

// The iterative solver on the well-posed law in 2D
// (prm/fast_couette_fluctuation.prm): at a fixed Courant number (dt halved
// with h), FGMRES with the block preconditioner (AMG with an ILU smoother
// on the velocity-spin block) takes about as many iterations per Newton
// iteration on 16 x 16 as on 32 x 32 cells (measured 26.0 and 26.5 with the
// AMG hierarchies kept over the step's Newton iterations, 23.2 and 27.3
// built for every solve; with the Chebyshev smoother of the slow regime
// 1455 and 1439), and
// Newton converges in 3 iterations per step. Asserted: within a factor 1.5
// and below 60 on both meshes.
TEST(FastFlow, IterativeSolverIterationsStayFlatAtAFixedCourantNumber)
{
  std::array<double, 2> per_newton{};
  for (unsigned int level = 0; level < 2; ++level)
    {
      const double  dt   = 0.02 / (1 << level);
      int           code = -1;
      const Summary s    = run_scene("prm/fast_couette_fluctuation.prm",
                                  "fast_couette_fluctuation_" + std::to_string(level),
                                  {{"geometry/global refinements", std::to_string(2 + level)},
                                      {"time stepping/time step", str(dt)},
                                      {"time stepping/end time", str(2 * dt)},
                                      {"output/vtu", "false"}},
                                  MPI_COMM_WORLD,
                                  &code);
      ASSERT_EQ(code, micropolar::exit_success);
      EXPECT_EQ(s.measure("step_cuts"), 0);
      EXPECT_EQ(s.measure("nonlinear_iterations"), 6);
      per_newton[level] = s.measure("linear_iterations") / s.measure("nonlinear_iterations");
      EXPECT_LT(per_newton[level], 60.);
      std::cout << "refinement " << 2 + level << ": " << per_newton[level]
                << " FGMRES iterations per Newton iteration" << std::endl;
    }
  EXPECT_LT(std::max(per_newton[0], per_newton[1]) / std::min(per_newton[0], per_newton[1]), 1.5);
}

// The 3D iterative solver on the well-posed law
// (prm/fast_couette_fluctuation_3d.prm, 4^3 and 6^3 hexahedra, 4,624 and
// 13,868 unknowns, at a fixed Courant number): FGMRES iterations per Newton
// iteration about the same on both meshes (measured 15.2 and 14.2), with
// one build of the AMG hierarchies kept over the 6 Newton iterations of the
// 2 steps. Built for every solve instead, the run takes the same Newton
// iterations and reaches the same state: two converged Newton solutions of
// a step differ by the Newton tolerance (1e-9 of the residual) times the
// step's condition; measured 2e-16 in the mean pressure, asserted 1e-8.
TEST(FastFlow, IterativeSolverIn3DKeepsItsIterationsAndItsPreconditioner)
{
  const auto run = [](const unsigned int n, const bool reuse) {
    const double  dt   = 0.08 / n;
    int           code = -1;
    const Summary s    = run_scene("prm/fast_couette_fluctuation_3d.prm",
                                "fast_couette_fluctuation_3d_" + std::to_string(n) +
                                  (reuse ? "_reuse" : "_rebuild"),
                                {{"geometry/generator arguments",
                                     std::to_string(n) + "," + std::to_string(n) + "," +
                                       std::to_string(n) + " : 0,0,0 : 1,1,1 : true"},
                                    {"time stepping/time step", str(dt)},
                                    {"time stepping/end time", str(2 * dt)},
                                    {"linear solver/reuse preconditioner", reuse ? "true" : "false"},
                                    {"output/vtu", "false"}},
                                MPI_COMM_WORLD,
                                &code);
    EXPECT_EQ(code, micropolar::exit_success);
    EXPECT_EQ(s.measure("step_cuts"), 0);
    return s;
  };
  const Summary         coarse = run(4, true), rebuilt = run(4, false), fine = run(6, true);
  std::array<double, 2> per_newton{};
  unsigned int          i = 0;
  for (const Summary *s : {&coarse, &fine})
    {
      EXPECT_EQ(s->measure("nonlinear_iterations"), 6);
      EXPECT_LT(s->measure("preconditioner_builds"), 3);
      per_newton[i] = s->measure("linear_iterations") / s->measure("nonlinear_iterations");
      EXPECT_LT(per_newton[i], 30.);
      std::cout << "3D, " << 4 + 2 * i << "^3 cells: " << per_newton[i]
                << " FGMRES iterations per Newton iteration, "
                << s->measure("preconditioner_builds") << " preconditioner builds" << std::endl;
      ++i;
    }
  EXPECT_LT(std::max(per_newton[0], per_newton[1]) / std::min(per_newton[0], per_newton[1]), 1.5);
  EXPECT_EQ(rebuilt.measure("preconditioner_builds"), rebuilt.measure("nonlinear_iterations"));
  EXPECT_EQ(rebuilt.measure("nonlinear_iterations"), coarse.measure("nonlinear_iterations"));
  EXPECT_NEAR(coarse.measure("mean_pressure"),
              rebuilt.measure("mean_pressure"),
              1e-8 * rebuilt.measure("mean_pressure"));
}

// A kept preconditioner that no longer does its work within the iteration
// limit is built again and the solve repeated, without a step cut: the 3D
// Couette flow at 4^3 for 5 steps with fgmres limited to 12 iterations
// (fresh hierarchies take about 10, kept ones up to 21 late in the run)
// builds 3 times (measured) and reaches the state of the unlimited run
// (one build) to the Newton tolerance (asserted 1e-8, as above).
TEST(FastFlow, KeptPreconditionerIsBuiltAgainWhenASolveFails)
{
  const auto run = [](const std::string &name, const std::string &limit) {
    int           code = -1;
    const Summary s    = run_scene("prm/fast_couette_fluctuation_3d.prm",
                                name,
                                {{"time stepping/end time", "0.1"},
                                    {"linear solver/max iterations", limit},
                                    {"output/vtu", "false"}},
                                MPI_COMM_WORLD,
                                &code);
    EXPECT_EQ(code, micropolar::exit_success);
    EXPECT_EQ(s.measure("steps"), 5);
    EXPECT_EQ(s.measure("step_cuts"), 0);
    return s;
  };
  const Summary limited = run("kept_preconditioner_limited", "12");
  const Summary free    = run("kept_preconditioner_free", "1000");
  EXPECT_EQ(free.measure("preconditioner_builds"), 1);
  EXPECT_GE(limited.measure("preconditioner_builds"), 2);
  EXPECT_LT(limited.measure("preconditioner_builds"), limited.measure("nonlinear_iterations"));
  EXPECT_NEAR(limited.measure("mean_pressure"),
              free.measure("mean_pressure"),
              1e-8 * free.measure("mean_pressure"));
}

namespace
{
  /// The entries that put prm/chute_fast_fluctuation_3d.prm on n x 8n x n
  /// hexahedra (0.125 wide, 1 deep), with steps of @p dt to @p end_time,
  /// @p solver (at most 5000 FGMRES iterations) and no VTU or profile.
  std::map<std::string, std::string> chute_3d_entries(const unsigned int n,
                                                      const double       dt,
                                                      const double       end_time,
                                                      const std::string &solver)
  {
    const std::string n_text = std::to_string(n);
    return {
      {"geometry/generator arguments",
       n_text + "," + std::to_string(8 * n) + "," + n_text + " : 0,0,0 : 0.125,1,0.125 : true"},
      {"time stepping/time step", str(dt)},
      {"time stepping/end time", str(end_time)},
      {"linear solver/type", solver},
      {"linear solver/max iterations", "5000"},
      {"output/vtu", "false"},
      {"output/profile", ""}};
  }
} // namespace

// What limits the 3D iterative solver is the Courant number, not the
// chute's unstable state: on the 3D fast chute of
// prm/chute_fast_fluctuation_3d.prm at a Courant number of 1 (dt = h /
// |v|max, h the smallest vertex distance over the velocity degree, |v|max
// = 2/3 B of model.md 4.6 at the lid) FGMRES takes the same iterations per
// Newton iteration on 2 x 16 x 2 and 3 x 24 x 3 hexahedra (5,256 and
// 15,206 unknowns: 12.5 and 13.8 measured, asserted below 25 and within a
// factor 1.5) and ends where MUMPS does (mean pressure to 1e-8; 4e-16
// measured); at a Courant number of 8 the same step takes 90.8
// (asserted more than 3 times as many) (benchmarks/fast_flow/courant_3d.sh
// measures the whole curve, doc/verification_fast.md, "Solvers").
TEST(FastFlow, IterativeSolverOnThe3DChuteAtACourantNumberOfOne)
{
  const double speed = micropolar::testing::fast_chute_lid_speed();
  const auto   run   = [&](const unsigned int n,
                       const double       courant,
                       const unsigned int steps,
                       const std::string &solver) {
    const double  h    = 1. / (8 * n) / 2; // Q2 velocity
    const double  dt   = courant * h / speed;
    int           code = -1;
    const Summary s =
      run_scene("prm/chute_fast_fluctuation_3d.prm",
                "chute_fast_3d_courant_" + std::to_string(n) + "_" + str(courant) + "_" + solver,
                chute_3d_entries(n, dt, steps * dt, solver),
                MPI_COMM_WORLD,
                &code);
    EXPECT_EQ(code, micropolar::exit_success);
    EXPECT_EQ(s.measure("step_cuts"), 0);
    // the measured Courant limit is h over the largest speed at a quadrature
    // point, just below the lid's: within 1 % of h / |v|max
    const double limit = s.measure("advective_time_step_limit");
    EXPECT_GE(limit, h / speed);
    EXPECT_LT(limit, 1.01 * h / speed);
    return s;
  };
  const auto per_newton = [](const Summary &s) {
    return s.measure("linear_iterations") / s.measure("nonlinear_iterations");
  };
  const Summary coarse = run(2, 1., 2, "fgmres"), fine = run(3, 1., 2, "fgmres");
  const Summary direct = run(2, 1., 2, "direct"), long_step = run(2, 8., 1, "fgmres");
  std::cout << "3D chute, Courant number 1: " << per_newton(coarse) << " and " << per_newton(fine)
            << " FGMRES iterations per Newton iteration; Courant number 8: "
            << per_newton(long_step) << std::endl;
  EXPECT_LT(per_newton(coarse), 25.);
  EXPECT_LT(per_newton(fine), 25.);
  EXPECT_LT(std::max(per_newton(coarse), per_newton(fine)) /
              std::min(per_newton(coarse), per_newton(fine)),
            1.5);
  EXPECT_EQ(coarse.measure("nonlinear_iterations"), direct.measure("nonlinear_iterations"));
  EXPECT_NEAR(coarse.measure("mean_pressure"),
              direct.measure("mean_pressure"),
              1e-8 * direct.measure("mean_pressure"));
  EXPECT_GT(per_newton(long_step), 3 * per_newton(coarse));
  // the long step says so in the summary; the others do not
  EXPECT_NEAR(long_step.measure("max_courant_number"), 8., 0.1);
  EXPECT_NEAR(coarse.measure("max_courant_number"), 1., 0.01);
  EXPECT_TRUE(coarse.warnings().empty());
  ASSERT_EQ(long_step.warnings().size(), 1u);
  EXPECT_NE(long_step.warnings()[0].find("Courant number"), std::string::npos);
}

// time stepping/max courant number keeps every step of the 3D chute at
// its Courant limit: asked for dt = 0.05 (C = 60 on 2 x 16 x 2 hexahedra,
// where one step takes 6272 FGMRES iterations) and capped at C = 1, the
// run takes steps of about h / |v|max = 8.4e-4 to t = 0.01, every one at
// C <= 1 within the change of |v|max over a step (1 % asserted), with the
// iterations of the C = 1 runs above and without the Courant warning.
TEST(FastFlow, CourantCapKeepsThe3DChuteStepsAtTheLimit)
{
  auto entries                                = chute_3d_entries(2, 0.05, 0.01, "fgmres");
  entries["time stepping/max courant number"] = "1";
  int           code                          = -1;
  const Summary s                             = run_scene("prm/chute_fast_fluctuation_3d.prm",
                              "chute_fast_3d_courant_cap",
                              entries,
                              MPI_COMM_WORLD,
                              &code);
  ASSERT_EQ(code, micropolar::exit_success);
  EXPECT_EQ(s.measure("step_cuts"), 0);
  EXPECT_NEAR(s.measure("final_time"), 0.01, 1e-12);
  EXPECT_LE(s.measure("max_courant_number"), 1.01);
  EXPECT_GT(s.measure("max_courant_number"), 0.9);
  // steps of at most h / |v|max: at least 0.01 / 8.43e-4 of them
  EXPECT_GE(s.measure("steps"), 12);
  EXPECT_LT(s.measure("linear_iterations") / s.measure("nonlinear_iterations"), 25.);
  EXPECT_TRUE(s.warnings().empty());
}

// The parse-time bound on the number of steps (end time / time step) does
// not see the Courant cap, so the run itself stops at time stepping/max
// steps: exit 3 and a message naming both entries.
TEST(FastFlow, CourantCapStopsAtTheMaximumNumberOfSteps)
{
  auto entries                                = chute_3d_entries(2, 0.05, 0.05, "fgmres");
  entries["time stepping/max courant number"] = "1";
  entries["time stepping/max steps"]          = "3";
  int           code                          = -1;
  const Summary s                             = run_scene("prm/chute_fast_fluctuation_3d.prm",
                              "chute_fast_3d_courant_cap_steps",
                              entries,
                              MPI_COMM_WORLD,
                              &code);
  EXPECT_EQ(code, micropolar::exit_numerical_failure);
  EXPECT_EQ(s.measure("steps"), 3);
  EXPECT_NE(s.text("message").find("time stepping/max steps = 3"), std::string::npos)
    << s.text("message");
  EXPECT_NE(s.text("message").find("max courant number"), std::string::npos);
}
