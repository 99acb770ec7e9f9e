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

using namespace micropolar;
using namespace micropolar::particles;
using micropolar::testing::set_entry;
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
