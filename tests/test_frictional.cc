// Kanatani's frictional law on the inclined layer (model.md 4.2): creep below
// the angle of repose, the critical angle against atan(3 sqrt(10)/10 mu),
// the stress ratio and the slab acceleration (33) above it, the hydrostatic
// pressure, the basal spin layer, the power balance, and the stiff and
// extreme cases, each with its stated outcome.
#include <gtest/gtest.h>

#include "test_support.h"

#include <cmath>
#include <sstream>

using namespace micropolar;
using micropolar::testing::column;
using micropolar::testing::last_profile;
using micropolar::testing::read_profile;
using micropolar::testing::run_scene;

namespace
{
  constexpr double degree = M_PI / 180.;

  double tan_critical(const double mu)
  {
    return 3. * std::sqrt(10.) / 10. * mu;
  }

  double theory_angle(const double mu)
  {
    return std::atan(tan_critical(mu)) / degree;
  }

  /// g cos(theta) (tan theta - tan theta*), eq. (33), with g = 1.
  double slab_acceleration(const double theta_deg, const double mu)
  {
    const double theta = theta_deg * degree;
    return std::cos(theta) * (std::tan(theta) - tan_critical(mu));
  }

  std::string text(const double x)
  {
    std::ostringstream s;
    s.precision(12);
    s << x;
    return s.str();
  }

  /// The function constants of the chute scenes with slope @p theta_deg.
  std::pair<std::string, std::string> slope(const double theta_deg)
  {
    return {"loads/function constants",
            "g=1, theta_deg=" + text(theta_deg) + ", pi=3.141592653589793"};
  }

  std::pair<std::string, std::string> delta(const double value)
  {
    return {"material/frictional/delta", text(value)};
  }

  /// The creep rate of the regularized layer, delta s / sqrt(1 - s^2).
  double creep_rate(const double theta_deg, const double mu, const double delta)
  {
    const double s = std::tan(theta_deg * degree) / tan_critical(mu);
    return delta * s / std::sqrt(1. - s * s);
  }

  /// Checks the bulk creep rate, the stress ratio tan(theta) and the
  /// hydrostatic pressure of a creeping layer's last profile.
  void expect_creep(const std::string &folder,
                    const double       theta_deg,
                    const double       mu,
                    const double       delta,
                    const double       rate_tolerance)
  {
    const auto profile = read_profile(last_profile(folder));
    const auto y = column(profile, "y"), p = column(profile, "pressure"),
               omega_hat = column(profile, "omega_hat"), ratio = column(profile, "stress_ratio");
    ASSERT_GT(y.size(), 10u);
    const double theta = theta_deg * degree, expected = creep_rate(theta_deg, mu, delta);
    for (std::size_t k = 0; k < y.size(); ++k)
      {
        EXPECT_NEAR(p[k], std::cos(theta) * (1. - y[k]), 1e-6) << "y = " << y[k];
        if (y[k] > 0.3 && y[k] < 0.9) // the bulk, above the basal spin layer
          {
            EXPECT_NEAR(omega_hat[k], expected, rate_tolerance * expected) << "y = " << y[k];
            EXPECT_NEAR(ratio[k], std::tan(theta), 1e-5) << "y = " << y[k];
          }
      }
  }
} // namespace

// Below the angle of repose the Bercovier-Engelman-regularized layer creeps
// with omega_hat = delta s / sqrt(1 - s^2) in the bulk (within 2 %), the
// stress ratio is tan(theta) (equilibrium), the pressure hydrostatic, and in
// this steady state the power of gravity equals the dissipation.
TEST(FrictionalChute, CreepsBelowTheAngleOfRepose)
{
  int           code    = -1;
  const Summary summary = run_scene("prm/chute_slow.prm", "chute_creep", {}, MPI_COMM_WORLD, &code);
  ASSERT_EQ(code, 0);
  // from rest with a hydrostatic first iterate: no step cut is needed
  EXPECT_EQ(summary.measure("step_cuts"), 0.);
  EXPECT_NEAR(summary.measure("final_time"), 5., 1e-12);
  expect_creep("test_output/chute_creep", 25., 0.7, 1e-3, 0.02);
  EXPECT_LT(summary.measure("power_balance_relative_residual"), 1e-9);
  EXPECT_LT(std::abs(summary.measure("inertial_power")), 1e-9 * summary.measure("dissipation"));
}

// The same layer in 3D (periodic across the slope): the creep of the 2D scene,
// the spin about the cross-slope axis only.
TEST(FrictionalChute, CreepIn3DIsThePlaneCreep)
{
  int           code = -1;
  const Summary summary =
    run_scene("prm/chute_slow_3d.prm", "chute_creep_3d", {}, MPI_COMM_WORLD, &code);
  ASSERT_EQ(code, 0);
  EXPECT_EQ(summary.measure("step_cuts"), 0.);
  expect_creep("test_output/chute_creep_3d", 25., 0.7, 1e-3, 0.02);
  const auto profile = read_profile(last_profile("test_output/chute_creep_3d"));
  for (const std::string name : {"spin_x", "spin_y", "velocity_z"})
    for (const double value : column(profile, name))
      EXPECT_LT(std::abs(value), 1e-12) << name;
}

// The angle-of-repose job for mu in {0.3, 0.5, 0.7, 1.0} (a/h = 0.01): the
// critical angle within 0.1 deg of atan(3 sqrt(10)/10 mu), and the slab
// acceleration at 5 deg above it within 1 % of eq. (33).
class AngleOfRepose : public ::testing::TestWithParam<double>
{
};

TEST_P(AngleOfRepose, CriticalAngleMatchesTheory)
{
  const double  mu   = GetParam();
  const auto    name = "angle_of_repose_mu" + text(mu);
  int           code = -1;
  const Summary s    = run_scene("prm/angle_of_repose.prm",
                              name,
                              {{"material/frictional/friction coefficient", text(mu)},
                                  {"angle of repose/sweep", "10 : 50 : 2"},
                                  {"angle of repose/tolerance", "0.02"},
                                  {"output/vtu", "false"}},
                              MPI_COMM_WORLD,
                              &code);
  ASSERT_EQ(code, 0);
  EXPECT_NEAR(s.measure("theory_angle_deg"), theory_angle(mu), 1e-10);
  EXPECT_NEAR(s.measure("critical_angle_deg"), theory_angle(mu), 0.1);
  EXPECT_LE(s.measure("bracket_high_deg") - s.measure("bracket_low_deg"), 0.02);
  EXPECT_NEAR(s.measure("slab_acceleration_ratio"), 1., 0.01);
  EXPECT_NEAR(s.measure("predicted_slab_acceleration"),
              slab_acceleration(s.measure("acceleration_angle_deg"), mu),
              1e-10);
  // every trial is recorded, the creeping ones with (almost) no acceleration
  const auto trials = s.table("angle_trials");
  EXPECT_EQ(double(trials.size()), s.measure("trials") + 1.);
  for (const auto &row : trials)
    if (row.at("flows") == 0.)
      EXPECT_LT(row.at("angle_deg"), theory_angle(mu) + 0.1);
    else
      EXPECT_GT(row.at("angle_deg"), theory_angle(mu) - 0.1);
}

INSTANTIATE_TEST_SUITE_P(FrictionCoefficients,
                         AngleOfRepose,
                         ::testing::Values(0.3, 0.5, 0.7, 1.0));

// Extreme friction: mu = 2, theta* = 62.2 deg.
TEST(AngleOfReposeExtreme, FrictionCoefficientTwo)
{
  int           code = -1;
  const Summary s    = run_scene("prm/angle_of_repose.prm",
                              "angle_of_repose_mu2",
                              {{"material/frictional/friction coefficient", "2"},
                                  {"angle of repose/sweep", "50 : 75 : 2"},
                                  {"angle of repose/tolerance", "0.02"},
                                  {"output/vtu", "false"}},
                              MPI_COMM_WORLD,
                              &code);
  ASSERT_EQ(code, 0);
  EXPECT_NEAR(theory_angle(2.), 62.20, 0.01);
  EXPECT_NEAR(s.measure("critical_angle_deg"), theory_angle(2.), 0.1);
  EXPECT_NEAR(s.measure("slab_acceleration_ratio"), 1., 0.01);
}

// A sweep that never brackets the critical angle stops with a message.
TEST(AngleOfReposeExtreme, SweepWithoutTransitionStopsWithMessage)
{
  int           code = -1;
  const Summary s    = run_scene("prm/angle_of_repose.prm",
                              "angle_of_repose_no_bracket",
                              {{"angle of repose/sweep", "20 : 24 : 2"}},
                              MPI_COMM_WORLD,
                              &code);
  EXPECT_EQ(code, exit_numerical_failure);
  (void)s;
  const std::string json =
    micropolar::testing::read_text("test_output/angle_of_repose_no_bracket/summary.json");
  EXPECT_NE(json.find("creeps at every angle of the sweep"), std::string::npos);
  EXPECT_NE(json.find("\"status\": \"failed\""), std::string::npos);
}

// Above the angle, from a sheared start (the bulk at yield): the stress ratio
// in the flowing bulk is tan theta* within 0.2 % wherever omega_hat > 30
// delta, for delta from 1e-2 to 1e-4; the pressure stays hydrostatic; the
// discrete power balance holds to solver tolerance and the regularized
// dissipation tends to sqrt(6) mu p omega_hat integrated.
TEST(FlowingChute, StressRatioAtYieldAndPowerBalance)
{
  const double theta = 38.5873 * degree, mu = 0.7;
  for (const double d : {1e-2, 1e-3, 1e-4})
    {
      const auto    name = "chute_flowing_delta" + text(d);
      int           code = -1;
      const Summary s = run_scene("prm/chute_flowing.prm", name, {delta(d)}, MPI_COMM_WORLD, &code);
      ASSERT_EQ(code, 0);
      const auto profile = read_profile(last_profile("test_output/" + name));
      const auto y = column(profile, "y"), p = column(profile, "pressure"),
                 omega_hat = column(profile, "omega_hat"), ratio = column(profile, "stress_ratio");
      unsigned int yielded = 0;
      for (std::size_t k = 0; k < y.size(); ++k)
        {
          EXPECT_NEAR(p[k], std::cos(theta) * (1. - y[k]), 1e-6) << "y = " << y[k];
          if (y[k] >= 0.5 && y[k] < 0.99 && omega_hat[k] > 30. * d)
            {
              ++yielded;
              EXPECT_NEAR(ratio[k] / tan_critical(mu), 1., 2e-3) << "delta " << d << " y " << y[k];
            }
        }
      EXPECT_GE(yielded, 45u) << "delta " << d;
      EXPECT_LT(s.measure("power_balance_relative_residual"), 1e-9) << d;
      // chi omega_hat^2 = sqrt(6) mu p omega_hat * omega_hat / sqrt(omega_hat^2 + delta^2)
      const double ratio_of_dissipations =
        s.measure("dissipation") / s.measure("plastic_dissipation");
      EXPECT_LE(ratio_of_dissipations, 1.) << d;
      EXPECT_GT(ratio_of_dissipations, 1. - 0.05 * d) << d;
    }
}

// The mean acceleration of the slab above mid-depth against eq. (33) as delta
// and dt fall together: within 1 % at theta* + 5 deg, and within 0.05 % when
// the grain radius is small (a/h = 0.0025: the 0.2 % left at a/h = 0.01 is the
// couple stress, not the discretization).
TEST(FlowingChute, SlabAccelerationConvergesToEquation33)
{
  const double expected = slab_acceleration(38.5873, 0.7);
  for (const auto &[d, dt] :
       std::vector<std::pair<double, double>>{{1e-2, 0.1}, {1e-3, 0.05}, {1e-4, 0.025}})
    {
      int           code = -1;
      const Summary s    = run_scene("prm/chute_flowing.prm",
                                  "chute_flowing_acceleration",
                                  {delta(d), {"time stepping/time step", text(dt)}},
                                  MPI_COMM_WORLD,
                                  &code);
      ASSERT_EQ(code, 0);
      EXPECT_EQ(s.measure("step_cuts"), 0.);
      EXPECT_NEAR(s.measure("slab_acceleration") / expected, 1., 0.01) << d << " " << dt;
    }
  const Summary s = run_scene("prm/chute_flowing.prm",
                              "chute_flowing_small_grains",
                              {delta(1e-4),
                               {"time stepping/time step", "0.025"},
                               {"material/grain radius", "0.0025"},
                               {"geometry/global refinements", "1"},
                               {"output/vtu", "false"}});
  EXPECT_NEAR(s.measure("slab_acceleration") / expected, 1., 5e-4);
}

// The Papanastasiou regularization gives the same acceleration.
TEST(FlowingChute, PapanastasiouRegularization)
{
  int           code = -1;
  const Summary s    = run_scene("prm/chute_flowing.prm",
                              "chute_flowing_papanastasiou",
                              {{"material/frictional/regularization", "papanastasiou"}},
                              MPI_COMM_WORLD,
                              &code);
  ASSERT_EQ(code, 0);
  EXPECT_NEAR(s.measure("slab_acceleration") / slab_acceleration(38.5873, 0.7), 1., 0.01);
  EXPECT_NE(micropolar::testing::read_text("test_output/chute_flowing_papanastasiou/summary.json")
              .find("\"regularization\": \"papanastasiou\""),
            std::string::npos);
}

// The free surface, where p -> 0 and so chi -> 0: finite fields, chi
// vanishing at the surface, the fastest velocity there.
TEST(FlowingChute, FreeSurfaceWherePressureVanishes)
{
  run_scene("prm/chute_flowing.prm", "chute_flowing_surface", {{"output/vtu", "false"}});
  const auto profile = read_profile(last_profile("test_output/chute_flowing_surface"));
  for (const auto &row : profile.rows)
    for (const double value : row)
      ASSERT_TRUE(std::isfinite(value));
  const auto y = column(profile, "y"), chi = column(profile, "chi"),
             u = column(profile, "velocity_x");
  ASSERT_NEAR(y.back(), 1., 1e-12);
  const std::size_t middle = y.size() / 2;
  EXPECT_LT(chi.back(), 1e-6 * chi[middle]);
  EXPECT_GT(u.back(), u[middle]);
}

// With the couple stress the spin departs from half the vorticity only in a
// layer at the base whose thickness scales with a: 1 % criterion, creep at
// 30 deg, a = 0.01 and 0.02 on 64 cells across the depth.
TEST(BasalSpinLayer, ThicknessScalesWithGrainRadius)
{
  std::vector<double> thickness;
  for (const double a : {0.01, 0.02})
    {
      const auto name = "basal_layer_a" + text(a);
      run_scene("prm/chute_slow.prm",
                name,
                {slope(30.),
                 {"material/grain radius", text(a)},
                 {"geometry/global refinements", "2"},
                 {"time stepping/time step", "1"},
                 {"time stepping/end time", "20"},
                 {"output/vtu interval", "0"},
                 {"output/profile", "0.03125,0 : 0.03125,1 : 1001"}});
      const auto profile = read_profile(last_profile("test_output/" + name));
      const auto y = column(profile, "y"), w = column(profile, "spin"),
                 r   = column(profile, "relative_spin");
      double largest = 0.;
      for (std::size_t k = 0; k < y.size(); ++k)
        if (std::abs(r[k]) > 0.01 * std::abs(r[k] + w[k])) // r + w: half the vorticity
          largest = y[k];
      thickness.push_back(largest);
      EXPECT_GT(largest, 3. * a);
      EXPECT_LT(largest, 8. * a);
    }
  EXPECT_NEAR(thickness[1] / thickness[0], 2., 0.2);
}

// Stiff: delta = 1e-6 (chi up to 1e6 at rest). Creep at 1e-6 s/sqrt(1-s^2)
// within 2 % in at most 30 Newton iterations over 10 steps; the flowing layer
// in at most 3 iterations per step with the acceleration within 1 %.
TEST(StiffCases, RegularizationDeltaOneMillionth)
{
  int           code = -1;
  const Summary creep =
    run_scene("prm/chute_slow.prm", "stiff_delta_creep", {delta(1e-6)}, MPI_COMM_WORLD, &code);
  ASSERT_EQ(code, 0);
  EXPECT_EQ(creep.measure("step_cuts"), 0.);
  EXPECT_LE(creep.measure("nonlinear_iterations"), 30.);
  expect_creep("test_output/stiff_delta_creep", 25., 0.7, 1e-6, 0.02);

  const Summary flow =
    run_scene("prm/chute_flowing.prm", "stiff_delta_flow", {delta(1e-6)}, MPI_COMM_WORLD, &code);
  ASSERT_EQ(code, 0);
  EXPECT_EQ(flow.measure("step_cuts"), 0.);
  EXPECT_LE(flow.measure("nonlinear_iterations"), 3. * flow.measure("steps"));
  EXPECT_NEAR(flow.measure("slab_acceleration") / slab_acceleration(38.5873, 0.7), 1., 0.01);
}

// Within 0.05 deg of theta* on either side, from rest with the time stepping
// of the angle-of-repose job: below, the layer settles into creep (slab
// acceleration below 1e-4 g at t = 40); above, it accelerates at 0.5 to 1.2
// times eq. (33) (still approaching it from the plug start). No step cuts.
TEST(StiffCases, WithinFiveHundredthsOfADegree)
{
  const double critical = theory_angle(0.7);
  for (const double offset : {-0.05, 0.05})
    {
      int           code = -1;
      const Summary s    = run_scene("prm/chute_slow.prm",
                                  "near_critical",
                                  {slope(critical + offset),
                                      {"time stepping/time step", "1"},
                                      {"time stepping/end time", "40"},
                                      {"measures/slab level", "0.5"},
                                      {"output/vtu", "false"}},
                                  MPI_COMM_WORLD,
                                  &code);
      ASSERT_EQ(code, 0) << offset;
      EXPECT_EQ(s.measure("step_cuts"), 0.) << offset;
      const double acceleration = s.measure("slab_acceleration");
      if (offset < 0)
        EXPECT_LT(std::abs(acceleration), 1e-4);
      else
        {
          const double expected = slab_acceleration(critical + offset, 0.7);
          EXPECT_GT(acceleration, 0.5 * expected);
          EXPECT_LT(acceleration, 1.2 * expected);
        }
    }
}

// a/h = 1e-3: the creeping layer converges to the creep rate; the flowing
// layer on a mesh 16 times coarser than a develops the shear-banding
// instability of the rate-independent law and the run stops cleanly with
// a message naming it (exit 3, status failed) instead of a wrong answer.
TEST(StiffCases, SmallGrainRadius)
{
  int           code  = -1;
  const Summary creep = run_scene("prm/chute_slow.prm",
                                  "small_grains_creep",
                                  {{"material/grain radius", "0.001"}},
                                  MPI_COMM_WORLD,
                                  &code);
  ASSERT_EQ(code, 0);
  EXPECT_EQ(creep.measure("step_cuts"), 0.);
  expect_creep("test_output/small_grains_creep", 25., 0.7, 1e-3, 0.02);

  const Summary flow = run_scene("prm/chute_flowing.prm",
                                 "small_grains_flow",
                                 {{"material/grain radius", "0.001"},
                                  {"geometry/global refinements", "2"},
                                  delta(1e-4),
                                  {"time stepping/time step", "0.025"},
                                  {"output/vtu", "false"}},
                                 MPI_COMM_WORLD,
                                 &code);
  EXPECT_EQ(code, exit_numerical_failure);
  const std::string json =
    micropolar::testing::read_text("test_output/small_grains_flow/summary.json");
  EXPECT_NE(json.find("left the parallel flow"), std::string::npos);
  EXPECT_NE(json.find("\"status\": \"failed\""), std::string::npos);
  EXPECT_LT(flow.measure("final_time"), 1.);
  // up to the stop the slab accelerated as eq. (33) says
  EXPECT_NEAR(flow.measure("slab_acceleration") / slab_acceleration(38.5873, 0.7), 1., 0.01);
}

// a/h = 0.2: the couple stress spans the layer. Creep and flow converge
// without step cuts; the creep rate is below the a -> 0 value (the couple
// stress carries part of the load) and the equilibrium holds.
TEST(StiffCases, LargeGrainRadius)
{
  int           code  = -1;
  const Summary creep = run_scene("prm/chute_slow.prm",
                                  "large_grains_creep",
                                  {{"material/grain radius", "0.2"}},
                                  MPI_COMM_WORLD,
                                  &code);
  ASSERT_EQ(code, 0);
  EXPECT_EQ(creep.measure("step_cuts"), 0.);
  EXPECT_LT(creep.measure("power_balance_relative_residual"), 1e-9);
  const auto   profile = read_profile(last_profile("test_output/large_grains_creep"));
  const auto   y = column(profile, "y"), omega_hat = column(profile, "omega_hat");
  const double expected = creep_rate(25., 0.7, 1e-3);
  for (std::size_t k = 0; k < y.size(); ++k)
    if (y[k] > 0.3 && y[k] < 0.9)
      {
        EXPECT_LT(omega_hat[k], expected);
        EXPECT_GT(omega_hat[k], 0.5 * expected);
      }

  const Summary flow = run_scene("prm/chute_flowing.prm",
                                 "large_grains_flow",
                                 {{"material/grain radius", "0.2"}, {"output/vtu", "false"}},
                                 MPI_COMM_WORLD,
                                 &code);
  ASSERT_EQ(code, 0);
  EXPECT_EQ(flow.measure("step_cuts"), 0.);
  EXPECT_LT(flow.measure("power_balance_relative_residual"), 1e-9);
  EXPECT_GT(flow.measure("slab_acceleration"), 0.);
}

// A time step 100 times the explicit (forward Euler) limit of the stiffest
// term converges without step cuts; the scene's own step is over 1e7 times it.
TEST(StiffCases, TimeStepFarBeyondTheExplicitLimit)
{
  const Summary first =
    run_scene("prm/chute_slow.prm", "explicit_limit", {{"output/vtu", "false"}});
  const double limit = first.measure("explicit_time_step_limit");
  ASSERT_GT(limit, 0.);
  EXPECT_GT(0.5 / limit, 1e7);
  int           code = -1;
  const Summary s    = run_scene("prm/chute_slow.prm",
                              "explicit_limit_100",
                              {{"time stepping/time step", text(100. * limit)},
                                  {"time stepping/end time", text(1000. * limit)},
                                  {"output/vtu", "false"}},
                              MPI_COMM_WORLD,
                              &code);
  ASSERT_EQ(code, 0);
  EXPECT_EQ(s.measure("step_cuts"), 0.);
  EXPECT_EQ(s.measure("steps"), 10.);
  EXPECT_LE(s.measure("nonlinear_iterations"), 60.);
}

// The Newton tangent of the frictional law against a central difference of
// the residual, on periodic chutes (the periodic rows are constraints and
// are left out of the comparison: before they were compared too and the
// check reported relative differences of 13 and 665 on these scenes).
// Creep (chute_slow) and flow (chute_flowing, BDF2, convective) both within
// 1e-6; the difference is the O(eps^2) of the central difference and round-off.
TEST(NewtonTangent, FrictionalJacobianMatchesFiniteDifferenceOnPeriodicChutes)
{
  for (const std::string scene : {"chute_slow", "chute_flowing"})
    {
      const Summary s = run_scene("prm/" + scene + ".prm",
                                  scene + "_jacobian",
                                  {{"nonlinear solver/check jacobian", "true"},
                                   {"time stepping/end time", "0.1"},
                                   {"output/vtu", "false"}});
      EXPECT_LT(s.measure("jacobian_relative_difference"), 1e-6) << scene;
      EXPECT_GT(s.measure("jacobian_relative_difference"), 0.) << scene;
    }
}

// FGMRES with the block preconditioner from a zero pressure, where the
// frictional chi vanishes: the Schur weight is finite (its inertial part
// rho c0 h^2/dt holds it) and the run takes the direct solver's path (the
// same step cuts: the zero-pressure start is hard for Newton with either
// solver) to its result. Before, the weight was 1/(0.2 chi) = inf and
// FGMRES failed at every step cut, ending the run.
TEST(LinearSolver, FgmresFromZeroPressureWithFrictionalLaw)
{
  const std::map<std::string, std::string> zero_start = {
    {"initial state/pressure", "0"}, {"output/vtu", "false"}, {"time stepping/end time", "2"}};
  auto fgmres                       = zero_start;
  fgmres["linear solver/type"]      = "fgmres";
  fgmres["linear solver/tolerance"] = "1e-10";
  int           code_direct = -1, code_fgmres = -1;
  const Summary direct    = run_scene("prm/chute_slow.prm",
                                   "chute_slow_zero_pressure_direct",
                                   zero_start,
                                   MPI_COMM_WORLD,
                                   &code_direct);
  const Summary iterative = run_scene(
    "prm/chute_slow.prm", "chute_slow_zero_pressure_fgmres", fgmres, MPI_COMM_WORLD, &code_fgmres);
  ASSERT_EQ(code_direct, 0);
  ASSERT_EQ(code_fgmres, 0) << "FGMRES failed from a zero pressure";
  EXPECT_EQ(iterative.measure("step_cuts"), direct.measure("step_cuts"));
  EXPECT_EQ(iterative.measure("steps"), direct.measure("steps"));
  EXPECT_NEAR(iterative.measure("kinetic_energy") / direct.measure("kinetic_energy"), 1., 1e-6);
  EXPECT_NEAR(iterative.measure("dissipation") / direct.measure("dissipation"), 1., 1e-6);
}

// A run whose time-step control cut the step in most steps still succeeds,
// but says so: a warning in summary.json and the count in the progress line
// (chute_flowing with Picard iterations, which need the cuts at dt = 0.05).
// A run without cuts has no warnings.
TEST(TimeStepControl, ManyStepCutsAreReportedAsWarnings)
{
  const Summary picard = run_scene("prm/chute_flowing.prm",
                                   "chute_flowing_picard_warnings",
                                   {{"nonlinear solver/method", "picard"},
                                    {"time stepping/end time", "0.2"},
                                    {"output/vtu", "false"}});
  EXPECT_EQ(picard.text("status"), "success");
  ASSERT_GT(picard.measure("step_cuts"), 0.);
  ASSERT_FALSE(picard.warnings().empty());
  EXPECT_NE(picard.warnings()[0].find("cut the step"), std::string::npos) << picard.warnings()[0];
  // and it is in the file, read back
  const Summary read = Summary::read("test_output/chute_flowing_picard_warnings/summary.json");
  EXPECT_EQ(read.warnings(), picard.warnings());

  const Summary newton = run_scene("prm/chute_flowing.prm",
                                   "chute_flowing_newton_warnings",
                                   {{"time stepping/end time", "0.2"}, {"output/vtu", "false"}});
  EXPECT_EQ(newton.measure("step_cuts"), 0.);
  EXPECT_TRUE(newton.warnings().empty());
}
