// Dry-grain scenes (set module = grains): the simple shear at an imposed
// normal stress (prm/grains_shear.prm) holds its pressure and inertial
// number, gives a stress ratio and solid fraction that do not depend on the
// contact stiffness once it is stiff enough, and a blown-up contact stops
// the run with exit 3 naming the step and the grain.
#include <deal.II/base/parameter_handler.h>

#include <micropolar/core/parameter_file.h>
#include <micropolar/core/run_control.h>
#include <micropolar/particles/grain_job.h>

#include <gtest/gtest.h>

#include "test_support.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace micropolar;
using namespace micropolar::particles;
using micropolar::testing::source_path;

namespace
{
  /// Runs a grain scene with changed entries; returns its summary.
  Summary run_grains(const std::string                        &prm_file,
                     const std::string                        &name,
                     const std::map<std::string, std::string> &changes = {},
                     int                                      *code    = nullptr)
  {
    dealii::ParameterHandler handler;
    GrainParameters::declare(handler);
    read_parameter_file(handler, source_path(prm_file));
    set_entry(handler, "output/directory", "test_output/" + name);
    set_entry(handler, "output/progress", "false");
    set_entry(handler, "output/snapshot interval", "0");
    if (const char *threads = std::getenv("MICROPOLAR_TEST_THREADS"))
      set_entry(handler, "grains/threads", threads);
    for (const auto &[path, value] : changes)
      set_entry(handler, path, value);
    GrainParameters prm;
    prm.parameter_file = prm_file;
    prm.parse(handler);
    std::filesystem::remove_all(prm.output_directory);
    Summary   summary;
    const int c = run_grain_job(prm, handler, MPI_COMM_SELF, &summary);
    if (code)
      *code = c;
    return summary;
  }

  /// The 2D shear of 200 disks over a strain of 6 (sampled over the last 3).
  std::map<std::string, std::string> small_shear(const double stiffness)
  {
    // the time step scales as 1/sqrt(k_n), the damping as sqrt(k_n) (the
    // same restitution, 0.82)
    const double scale = std::sqrt(stiffness / 1e4);
    const auto   steps = static_cast<unsigned int>(std::lround(200000 * scale));
    return {{"grains/count", "200"},
            {"contact/normal stiffness", micropolar::testing::str(stiffness)},
            {"contact/normal damping", micropolar::testing::str(20. * scale)},
            {"time stepping/time step", micropolar::testing::str(3e-4 / scale)},
            {"time stepping/steps", std::to_string(steps)},
            {"sampling/start", std::to_string(steps / 2)},
            {"sampling/interval", std::to_string(static_cast<unsigned int>(50 * scale))}};
  }
} // namespace

// The barostat holds P_yy at the imposed p = 1 (within 3 standard errors
// and 1 %), so the inertial number is the imposed 0.1 (to 1 %); the mean
// spin follows half the vorticity (within 15 %: 200 disks, 10 blocks); the
// stress ratio and the solid fraction at the stiffness levels k_n / (p d)
// = 1e4 and 1e5 agree within 3 combined standard errors (the stiffness
// changes the overlaps, 1.3e-2 and 3.4e-3 of d: in collisions they scale as
// k_n^(-1/2); not the rheology). The
// restitution is the same 0.82 at both (gamma_n scaled with sqrt(k_n)).
TEST(GrainShear, BarostatHoldsThePressureAndTheRheologyDoesNotDependOnTheStiffness)
{
  Summary s[2];
  for (unsigned int k = 0; k < 2; ++k)
    {
      int code = -1;
      s[k]     = run_grains("prm/grains_shear.prm",
                        "grains_shear_" + std::to_string(k),
                        small_shear(k == 0 ? 1e4 : 1e5),
                        &code);
      ASSERT_EQ(code, exit_success);
      const double p = s[k].measure("normal_pressure"),
                   e = s[k].measure("normal_pressure_standard_error");
      EXPECT_NEAR(p, 1., 3. * e + 0.01);
      EXPECT_NEAR(s[k].measure("inertial_number"), 0.1, 1e-3);
      EXPECT_NEAR(s[k].measure("spin_over_half_vorticity"), 1., 0.15);
      EXPECT_NEAR(s[k].measure("restitution"), 0.821, 0.001);
      EXPECT_LT(s[k].measure("largest_overlap_over_run"), k == 0 ? 0.05 : 0.005);
      std::cout << "k_n " << (k == 0 ? "1e4" : "1e5") << ": mu " << s[k].measure("stress_ratio")
                << " +- " << s[k].measure("stress_ratio_standard_error") << ", phi "
                << s[k].measure("solid_fraction") << " +- "
                << s[k].measure("solid_fraction_standard_error") << ", overlap "
                << s[k].measure("largest_overlap_over_run") << std::endl;
    }
  for (const std::string name : {"stress_ratio", "solid_fraction"})
    {
      const double e0 = s[0].measure(name + "_standard_error"),
                   e1 = s[1].measure(name + "_standard_error");
      EXPECT_NEAR(s[0].measure(name), s[1].measure(name), 3. * std::hypot(e0, e1)) << name;
    }
}

// Contacts far too soft for the pressure (k_n / (p d) = 0.1): the
// barostat squeezes the grains into each other until an overlap passes half
// a diameter, and the run stops with exit 3, naming the step and the grain.
TEST(GrainShear, ABlownUpContactStopsTheRunWithExit3)
{
  int           code = -1;
  const Summary s    = run_grains("prm/grains_shear.prm",
                               "grains_blow_up",
                               {{"grains/count", "100"},
                                   {"contact/normal stiffness", "10"},
                                   {"contact/normal damping", "1"},
                                   {"shear/pressure", "100"},
                                   {"time stepping/steps", "20000"},
                                   {"sampling/start", "10000"}},
                               &code);
  EXPECT_EQ(code, exit_numerical_failure);
  EXPECT_EQ(s.text("status"), "failed");
  const std::string message = s.text("message");
  EXPECT_NE(message.find("the grains went unstable at step "), std::string::npos) << message;
  EXPECT_NE(message.find("the contact force blew up: grain "), std::string::npos) << message;
}

namespace
{
  /// The 2D chute of 400 disks (prm/grains_chute.prm with a 2D box) at @p angle.
  std::map<std::string, std::string> small_chute(const double angle)
  {
    return {{"dimension", "2"},
            {"grains/count", "400"},
            {"grains/grain density", micropolar::testing::str(4. / M_PI)}, // m = 1 at d = 1
            {"grains/initial solid fraction", "0.4"},
            {"chute/angle", micropolar::testing::str(angle)},
            {"chute/length", "40"},
            {"chute/base coverage", "0.7"},
            {"time stepping/steps", "300000"},
            {"sampling/start", "150000"}};
  }
} // namespace

// Below the angle of repose (12 deg) the layer stops, and a layer at rest
// is an exact test of the force bookkeeping: the base carries the layer's
// weight, so its force ratio F_x / -F_y is tan theta (to 1e-3; measured
// 1e-4), and sigma_yy in every bulk slab is the weight of the grains above
// (g cos theta times their mass per unit area, both averaged over the
// slab's planes: to 2e-3, measured 4e-4), from the contact forces split
// along their branch vectors.
TEST(GrainChute, ALayerBelowTheAngleOfReposeStopsOnItsBase)
{
  int           code = -1;
  const Summary s =
    run_grains("prm/grains_chute.prm", "grains_chute_stop", small_chute(12.), &code);
  ASSERT_EQ(code, exit_success);
  EXPECT_EQ(s.text("state"), "stopped");
  EXPECT_NEAR(s.measure("base_force_ratio") / s.measure("tan_theta"), 1., 1e-3);
  EXPECT_LT(s.measure("bulk_lithostatic_deviation"), 2e-3);
  EXPECT_GT(s.measure("bulk_solid_fraction"), 0.7);
}

// The base cut from a settled packing (chute/base = settled, 2 base
// diameters): every frozen grain has its centre below the cut (read back
// from the LAMMPS data file of the initial state), the cut holds a random
// packing's worth of disks (40 x 2 at a mean solid fraction between 0.6
// and 0.85, the layer on the flat wall being looser than the bulk: 61 to
// 87; measured 72), it is rough (the frozen centres spread over more than
// one diameter in height: measured 0.45 to 1.95), and it holds a layer at
// 12 deg like the random
// layer does: stopped, the base force ratio tan theta to 1e-3.
TEST(GrainChute, ASettledBaseIsRoughAndHoldsALayer)
{
  auto changes                         = small_chute(12.);
  changes["chute/base"]                = "settled";
  changes["chute/base thickness"]      = "2";
  changes["output/initial state file"] = "true";
  int           code                   = -1;
  const Summary s = run_grains("prm/grains_chute.prm", "grains_chute_settled", changes, &code);
  ASSERT_EQ(code, exit_success);
  EXPECT_EQ(s.text("state"), "stopped");
  EXPECT_NEAR(s.measure("base_force_ratio") / s.measure("tan_theta"), 1., 1e-3);
  const double frozen = s.measure("base_grains");
  EXPECT_GE(frozen, 61.);
  EXPECT_LE(frozen, 87.);
  EXPECT_LT(s.measure("base_settling_time"), 100.) << "the base did not settle";
  std::ifstream data("test_output/grains_chute_settled/initial_state.data");
  ASSERT_TRUE(data) << "no initial_state.data";
  std::string line;
  while (std::getline(data, line) && line.rfind("Atoms", 0) != 0)
    ;
  double       lowest = 1e9, highest = -1e9;
  unsigned int read = 0;
  while (std::getline(data, line))
    {
      std::istringstream row(line);
      unsigned int       id, type;
      double             diameter, density, x, y;
      if (!(row >> id >> type >> diameter >> density >> x >> y) || type != 2)
        continue;
      ++read;
      lowest  = std::min(lowest, y);
      highest = std::max(highest, y);
    }
  EXPECT_EQ(read, frozen);
  EXPECT_LT(highest, 2.);
  EXPECT_GT(highest - lowest, 1.);
}

// Above it (22 deg) the layer flows. Whatever its state, the layer obeys
// M dV/dt = M g sin theta - F_x: the change of its momentum over the
// sampling window equals the impulse the base force leaves (the base force
// is summed every step) to 1e-5 g. Velocity Verlet takes the trapezoid of
// the step's end forces where the sum takes one end, so the budget is
// dt |F_x(end) - F_x(start)| / (2 M T): measured 3.5e-7 g, and 5e-7 and
// 6e-7 g with the grains renumbered or another seed. Leaving out the
// frozen grains' force makes it fail by 0.36 g; leaving out the flat
// wall's under them, which few grains reach through the base, by 1.2e-5 g.
// (The least-squares slope of the mean velocity, which
// this test compared before, differs from the mean acceleration by up to
// 5e-3 g when the acceleration changes over the window.) The y balance holds on
// average (sigma_yy the weight above within 5 %: the window average's
// noise, measured 1.5 %); the mean spin follows half the vorticity in the
// bulk (within 20 %).
TEST(GrainChute, AFlowingLayerObeysItsMomentumBalance)
{
  int           code = -1;
  const Summary s =
    run_grains("prm/grains_chute.prm", "grains_chute_flow", small_chute(22.), &code);
  ASSERT_EQ(code, exit_success);
  EXPECT_NE(s.text("state"), "stopped");
  EXPECT_GT(s.measure("mean_velocity"), 0.5);
  EXPECT_NEAR(s.measure("acceleration"), s.measure("acceleration_from_base_force"), 1e-5);
  EXPECT_LT(s.measure("bulk_lithostatic_deviation"), 0.05);
  EXPECT_NEAR(s.measure("bulk_spin_over_half_vorticity"), 1., 0.2);
  std::cout << "22 deg: state " << s.text("state") << ", mean velocity "
            << s.measure("mean_velocity") << ", acceleration " << s.measure("acceleration")
            << " (from the base force " << s.measure("acceleration_from_base_force")
            << "), base force ratio " << s.measure("base_force_ratio") << " against tan theta "
            << s.measure("tan_theta") << std::endl;
}
