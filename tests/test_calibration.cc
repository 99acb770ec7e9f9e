// The particle-to-continuum calibration job (set module = calibration,
// issue 13) on its short version, tests/calibration/calibrate_short.prm:
// four grain shear states run to a detected steady state, the fit of mu(I)
// and phi(I), calibrated.prm, and the continuum Couette cell of the
// calibrated law on every state; then the resume of a job whose states are
// done, and of one that lost a state (a kill before that state ended).
#include <deal.II/base/parameter_handler.h>
#include <deal.II/lac/full_matrix.h>

#include <micropolar/core/input_error.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/coupling/calibration_job.h>

#include <gtest/gtest.h>

#include "test_support.h"

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

using namespace micropolar;
using micropolar::testing::read_text;
using micropolar::testing::source_path;

namespace
{
  /// The short calibration writing into test_output/@p name.
  std::string short_calibration(const std::string &name, const std::string &extra = "")
  {
    std::filesystem::create_directories("test_output");
    const std::string file = "test_output/" + name + ".prm";
    std::ofstream(file) << "include " << source_path("tests/calibration/calibrate_short.prm")
                        << "\nsubsection calibration\n  set particle scene = "
                        << source_path("tests/calibration/grains_shear_short.prm")
                        << "\n  set continuum scene = " << source_path("prm/inertial_couette.prm")
                        << "\nend\nsubsection output\n  set directory = test_output/" << name
                        << "\n  set progress = false\nend\n"
                        << extra;
    return file;
  }

  Summary run(const std::string &file, const bool resume, int &code)
  {
    dealii::ParameterHandler handler;
    const auto               prm = coupling::read_calibration_parameters(handler, file, resume);
    Summary                  summary;
    code = coupling::run_calibration_job(prm, MPI_COMM_WORLD, &summary);
    return summary;
  }

  double mu_of_i(const Summary &s, const double I)
  {
    const double mu_s = s.measure("mu_s"), mu_2 = s.measure("mu_2"), I_0 = s.measure("I_0");
    return mu_s + (mu_2 - mu_s) * I / (I + I_0);
  }

  /// The job drew calibration.png where Debian's python3-matplotlib is (as in CI), or said why not.
  void expect_figure(const std::string &dir, const Summary &s)
  {
    EXPECT_TRUE(std::filesystem::exists(dir + "/plot_calibration.py"));
    EXPECT_TRUE(std::filesystem::exists(dir + "/calibration_curve.csv"));
    if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") == 0)
      {
        EXPECT_TRUE(std::filesystem::exists(dir + "/calibration.png"));
        EXPECT_GT(std::filesystem::file_size(dir + "/calibration.png"), 10000u);
        EXPECT_EQ(s.text("figure"), dir + "/calibration.png");
      }
    else
      EXPECT_FALSE(s.warnings().empty());
  }

  /// The calibration/fitted measures entry that fits the coarse-grained measures.
  const std::string fit_the_interface =
    "subsection calibration\n  set fitted measures = homogenization interface\nend\n";

  /**
   * The job of @p file (written with fit_the_interface appended) resumed
   * after @p module, its run on the module's measures: no state runs again
   * (the same particle wall times), each state's measures @p fitted (a
   * table column and the coarse-grained measure) are the coarse-grained
   * ones, calibrated.prm says so, and each of the @p constants lies within
   * @p budget combined standard errors (the two fits') of the module fit's
   * (a budget of 0: printed, not asserted). Returns the refit's summary.
   */
  Summary
  expect_refit_on_the_interface(const std::string                                      &file,
                                const Summary                                          &module,
                                const std::vector<std::pair<std::string, std::string>> &fitted,
                                const std::vector<std::string>                         &constants,
                                const double                                            budget)
  {
    dealii::ParameterHandler handler;
    const auto               prm = coupling::read_calibration_parameters(handler, file, true);
    EXPECT_TRUE(prm.fits_coarse_grained());
    Summary refit;
    EXPECT_EQ(coupling::run_calibration_job(prm, MPI_COMM_WORLD, &refit), exit_success);
    EXPECT_EQ(refit.text("fitted_measures"), "homogenization interface");
    EXPECT_EQ(module.text("fitted_measures"), "particle module");
    const auto rows = refit.table("states"), before = module.table("states");
    EXPECT_EQ(rows.size(), before.size());
    for (unsigned int k = 0; k < std::min(rows.size(), before.size()); ++k)
      {
        EXPECT_EQ(rows[k].at("particle_wall_time_s"), before[k].at("particle_wall_time_s"));
        for (const auto &[column, measure] : fitted)
          {
            // the same numbers (at imposed pressure recomputed from the
            // core's stress and shear rate: to round-off)
            const double value = rows[k].at("coarse_grained_" + measure),
                         error = rows[k].at("coarse_grained_" + measure + "_standard_error");
            EXPECT_NEAR(rows[k].at(column), value, 1e-12 * std::abs(value)) << column;
            EXPECT_NEAR(rows[k].at(column + "_standard_error"), error, 1e-12 * error) << column;
          }
      }
    for (const auto &c : constants)
      {
        const double e =
          std::hypot(module.measure(c + "_standard_error"), refit.measure(c + "_standard_error"));
        if (budget > 0.)
          {
            EXPECT_LT(std::abs(refit.measure(c) - module.measure(c)), budget * e)
              << c << ": interface " << refit.measure(c) << ", module " << module.measure(c)
              << " (combined error " << e << ")";
          }
        std::cout << c << ": fitted to the interface " << refit.measure(c) << " +- "
                  << refit.measure(c + "_standard_error") << ", to the module " << module.measure(c)
                  << " +- " << module.measure(c + "_standard_error") << std::endl;
      }
    const std::string text = read_text(prm.output_directory + "/calibrated.prm");
    EXPECT_NE(text.find("fitted: the homogenization interface's measures"), std::string::npos);
    return refit;
  }
} // namespace

// The job ends with a fit and the continuum reproduces the fitted law at
// every state: the Couette cell's stress ratio and solid fraction equal
// mu(I) and phi(I) of the constants in summary.json, to the regularization
// budget delta^2 / (0.3 gamma_dot^2) (delta = 1e-4 in the cell; 1.3e-5 at
// the lowest rate, 0.05); calibrated.prm holds those constants and
// includes into a continuum scene. Whether the particles lie within their
// standard errors of the fit is reported (it is the fit's quality, not the
// job's correctness: these 150-disk states are noisy).
TEST(Calibration, ShortJobFitsAndTheContinuumReproducesTheFit)
{
  const std::string name = "calibration_short";
  std::filesystem::remove_all("test_output/" + name);
  int           code = -1;
  const Summary s    = run(
    short_calibration(name, "subsection calibration\n  set coarse-graining interval = 1\nend\n"),
    false,
    code);
  ASSERT_EQ(code, exit_success);
  EXPECT_EQ(s.text("status"), "success");
  const auto states = s.table("states");
  ASSERT_EQ(states.size(), 4u);
  for (const auto &row : states)
    {
      const double I     = row.at("inertial_number");
      const double rate  = I; // p = rho_s = d = 1
      const double bound = 3. * 1e-8 / (0.3 * rate * rate) + 1e-9;
      EXPECT_NEAR(row.at("continuum_stress_ratio"), mu_of_i(s, I), bound * mu_of_i(s, I)) << I;
      const double phi = s.measure("phi_max") - (s.measure("phi_max") - s.measure("phi_min")) * I;
      EXPECT_NEAR(row.at("continuum_solid_fraction"), phi, 1e-6) << I;
      EXPECT_NEAR(row.at("inertial_number"), row.at("nominal_inertial_number"), 0.01 * I);
      EXPECT_GT(row.at("stress_ratio_standard_error"), 0.);
      // the homogenization interface on the same samples: the lattice mean
      // of the coarse-grained fields over the box (spacing w/2, w = 2 d)
      // differs from the box measures only by the lattice's quadrature of
      // the kernel and by the kinetic stress's reference velocity (the
      // local mean there, the imposed profile here: the interface takes it
      // about the box's mean flow too): a tenth of the state's standard
      // error is its budget (measured: at most 0.03 of it; with the
      // kinetic stress about the local velocity the stress ratio is 0.3 to
      // 2.5 % high and fails it at I = 0.2 and 0.4)
      EXPECT_NEAR(row.at("coarse_grained_solid_fraction"),
                  row.at("solid_fraction"),
                  0.1 * row.at("solid_fraction_standard_error"));
      EXPECT_NEAR(row.at("coarse_grained_stress_ratio"),
                  row.at("stress_ratio"),
                  0.1 * row.at("stress_ratio_standard_error"));
      std::cout << "I = " << I << ": coarse-grained phi " << row.at("coarse_grained_solid_fraction")
                << " +- " << row.at("coarse_grained_solid_fraction_standard_error") << ", mu "
                << row.at("coarse_grained_stress_ratio") << " +- "
                << row.at("coarse_grained_stress_ratio_standard_error") << std::endl;
      std::cout << "I = " << I << ": particles mu " << row.at("stress_ratio") << " +- "
                << row.at("stress_ratio_standard_error") << ", continuum "
                << row.at("continuum_stress_ratio") << "; phi " << row.at("solid_fraction")
                << " +- " << row.at("solid_fraction_standard_error") << ", continuum "
                << row.at("continuum_solid_fraction") << std::endl;
    }
  EXPECT_GT(s.measure("mu_s"), 0.);
  EXPECT_GT(s.measure("mu_2"), s.measure("mu_s"));
  EXPECT_GT(s.measure("mu_s_standard_error"), 0.);
  // the solid fraction falls with I (the grains dilate)
  EXPECT_LT(s.measure("phi_min"), s.measure("phi_max"));

  // calibrated.prm is the law with these constants, and a continuum scene includes it
  const std::string calibrated = "test_output/" + name + "/calibrated.prm";
  ASSERT_TRUE(std::filesystem::exists(calibrated));
  EXPECT_NE(read_text(calibrated).find("# Provenance:"), std::string::npos);
  expect_figure("test_output/" + name, s);
  const std::string scene = "test_output/" + name + "_included.prm";
  std::ofstream(scene) << "include " << source_path("prm/inertial_couette.prm") << "\ninclude "
                       << std::filesystem::absolute(calibrated).string()
                       << "\nsubsection loads\n  set function constants = shear_rate=0.2, "
                          "pressure=1\nend\nsubsection output\n  set directory = test_output/"
                       << name << "_included\n  set progress = false\n  set vtu = false\nend\n";
  dealii::ParameterHandler handler;
  const Parameters         prm = read_and_check(handler, scene);
  Summary                  continuum;
  ASSERT_EQ(run_continuum_job(prm, handler, MPI_COMM_WORLD, &continuum), exit_success);
  EXPECT_NEAR(continuum.measure("mean_shear_stress") / continuum.measure("mean_pressure"),
              mu_of_i(s, 0.2),
              1e-6);

  // the fits on the interface's measures of the same states (--resume):
  // they agree with the module's to 0.03 of a standard error, so the
  // constants agree within a tenth of their combined standard error; the
  // continuum reproduces the refitted law at the interface's I
  const Summary refit = expect_refit_on_the_interface(
    short_calibration(name,
                      "subsection calibration\n  set coarse-graining interval = 1\nend\n" +
                        fit_the_interface),
    s,
    {{"stress_ratio", "stress_ratio"}, {"solid_fraction", "solid_fraction"}},
    {"mu_s", "mu_2", "I_0", "phi_max", "phi_min"},
    0.1);
  for (const auto &row : refit.table("states"))
    {
      const double I     = row.at("inertial_number");
      const double bound = 3. * 1e-8 / (0.3 * I * I) + 1e-9;
      EXPECT_NEAR(row.at("continuum_stress_ratio"), mu_of_i(refit, I), bound * mu_of_i(refit, I));
    }
}

// Ensembles of placements for grains (calibration/seeds per state = 2):
// each state runs seeds 1 and 2 (state_NN/seed_0 and seed_1), and its
// stress ratio, solid fraction and inertial number are the means of the
// two runs' summaries with the ensemble's standard error, |a - b| / 2 for
// two (to round-off); the two placements differ; the fit and the
// continuum stand on these means, and calibrated.prm names both seeds.
TEST(Calibration, GrainEnsemblesAverageTheSeedsOfAState)
{
  const std::string name = "calibration_grain_ensemble";
  std::filesystem::remove_all("test_output/" + name);
  int           code = -1;
  const Summary s =
    run(short_calibration(name, "subsection calibration\n  set seeds per state = 2\nend\n"),
        false,
        code);
  ASSERT_EQ(code, exit_success);
  EXPECT_EQ(s.text("status"), "success");
  const auto states = s.table("states");
  ASSERT_EQ(states.size(), 4u);
  for (unsigned int k = 0; k < states.size(); ++k)
    {
      const std::string dir = "test_output/" + name + "/state_0" + std::to_string(k);
      const Summary     a   = Summary::read(dir + "/seed_0/summary.json"),
                    b       = Summary::read(dir + "/seed_1/summary.json");
      for (const std::string measure : {"stress_ratio", "solid_fraction", "inertial_number"})
        {
          const double x = a.measure(measure), y = b.measure(measure);
          EXPECT_NE(x, y) << measure;
          EXPECT_NEAR(states[k].at(measure), 0.5 * (x + y), 1e-14 * std::abs(x + y)) << measure;
          EXPECT_NEAR(states[k].at(measure + "_standard_error"),
                      0.5 * std::abs(x - y),
                      1e-12 * std::abs(x + y))
            << measure;
        }
    }
  EXPECT_NE(read_text("test_output/" + name + "/calibrated.prm").find("seeds 1 to 2 per state"),
            std::string::npos);
}

// --resume reads back the states that are done: with all of them, nothing
// runs again (the particle wall times in the table are those of the first
// run) and the constants are the same bits; with one state file removed
// (the job was killed before that state ended), only that state runs,
// and, the grain runs being deterministic, the constants are again the
// same bits; a state whose file says it was not steady runs again.
TEST(Calibration, ResumeRunsOnlyTheStatesNotDone)
{
  const std::string name = "calibration_resume";
  std::filesystem::remove_all("test_output/" + name);
  const std::string file  = short_calibration(name);
  int               code  = -1;
  const Summary     first = run(file, false, code);
  ASSERT_EQ(code, exit_success);
  const Summary again = run(file, true, code);
  ASSERT_EQ(code, exit_success);
  for (const char *constant : {"mu_s", "mu_2", "I_0", "phi_max", "phi_min"})
    EXPECT_EQ(again.measure(constant), first.measure(constant)) << constant;
  for (unsigned int k = 0; k < 4; ++k)
    EXPECT_EQ(again.table("states")[k].at("particle_wall_time_s"),
              first.table("states")[k].at("particle_wall_time_s"));

  std::filesystem::remove("test_output/" + name + "/state_02.json");
  const Summary resumed = run(file, true, code);
  ASSERT_EQ(code, exit_success);
  for (const char *constant : {"mu_s", "mu_2", "I_0", "phi_max", "phi_min"})
    EXPECT_EQ(resumed.measure(constant), first.measure(constant)) << constant;
  for (const unsigned int k : {0u, 1u, 3u})
    EXPECT_EQ(resumed.table("states")[k].at("particle_wall_time_s"),
              first.table("states")[k].at("particle_wall_time_s"));
  EXPECT_NE(resumed.table("states")[2].at("particle_wall_time_s"),
            first.table("states")[2].at("particle_wall_time_s"));

  // a state recorded as not steady runs again on --resume (a file may
  // allow more extensions then)
  const std::string state_file = "test_output/" + name + "/state_01.json";
  Summary           unsteady   = Summary::read(state_file);
  unsteady.set_measure("steady", 0.);
  unsteady.write(state_file);
  const Summary rerun = run(file, true, code);
  ASSERT_EQ(code, exit_success);
  EXPECT_NE(rerun.table("states")[1].at("particle_wall_time_s"),
            resumed.table("states")[1].at("particle_wall_time_s"));
  EXPECT_EQ(rerun.table("states")[0].at("particle_wall_time_s"),
            resumed.table("states")[0].at("particle_wall_time_s"));
  EXPECT_EQ(rerun.measure("mu_s"), first.measure("mu_s"));
}

namespace
{
  /// The short eta_r(phi) calibration writing into test_output/@p name.
  std::string short_suspension_calibration(const std::string &name, const std::string &extra = "")
  {
    std::filesystem::create_directories("test_output");
    const std::string file = "test_output/" + name + ".prm";
    std::ofstream(file) << "include "
                        << source_path("tests/calibration/calibrate_suspension_short.prm")
                        << "\nsubsection calibration\n  set particle scene = "
                        << source_path("tests/calibration/suspension_shear_short.prm")
                        << "\n  set continuum scene = " << source_path("prm/suspension_couette.prm")
                        << "\nend\nsubsection output\n  set directory = test_output/" << name
                        << "\n  set progress = false\nend\n"
                        << extra;
    return file;
  }

  /// eta_r(phi) = (1 - phi/phi_m)^-n of the constants in @p s.
  double eta_r_of(const Summary &s, const double phi)
  {
    return std::pow(1. - phi / s.measure("maximum_solid_fraction"),
                    -s.measure("viscosity_exponent"));
  }

  /// Runs the suspension Couette cell with @p extra entries appended; its summary.
  Summary suspension_cell(const std::string &name, const std::string &extra, int &code)
  {
    const std::string scene = "test_output/" + name + ".prm";
    std::ofstream(scene) << "include " << source_path("prm/suspension_couette.prm") << "\n"
                         << extra << "\nsubsection output\n  set directory = test_output/" << name
                         << "\n  set progress = false\nend\n";
    dealii::ParameterHandler handler;
    const Parameters         prm = read_and_check(handler, scene);
    Summary                  summary;
    code = run_continuum_job(prm, handler, MPI_COMM_WORLD, &summary);
    return summary;
  }
} // namespace

// The law 'suspension' in its Couette cell: the shear stress is eta_f
// eta_r(phi) times the shear rate, eta_r = (1 - phi/phi_m)^-n, to round-off
// (the cell is linear and its exact state is in the Q2 space); at phi = 0
// the fluid's own viscosity. Setting chi = 6 eta instead of 20/3 eta (the
// classical viscosity of the micropolar law is 3 chi / 20) fails it by 10 %.
TEST(SuspensionLaw, CouetteCellGivesTheRelativeViscosity)
{
  for (const auto &[phi, phi_m, n, eta_f, rate] : std::vector<std::array<double, 5>>{
         {{0.3, 0.62, 2., 1., 1.}}, {{0.45, 0.58, 0.8, 5., 0.1}}, {{0., 0.62, 2., 2., 0.5}}})
    {
      std::ostringstream extra;
      extra << std::setprecision(17) << "subsection material\n  subsection suspension\n"
            << "    set solid fraction = " << phi << "\n    set maximum solid fraction = " << phi_m
            << "\n    set viscosity exponent = " << n << "\n    set fluid viscosity = " << eta_f
            << "\n  end\nend\nsubsection loads\n  set function constants = shear_rate=" << rate
            << "\nend\n";
      int           code = -1;
      const Summary s    = suspension_cell("suspension_cell", extra.str(), code);
      ASSERT_EQ(code, exit_success);
      const double eta_r = std::pow(1. - phi / phi_m, -n);
      EXPECT_NEAR(s.measure("mean_shear_stress") / (eta_f * rate), eta_r, 1e-10 * eta_r) << phi;
      EXPECT_NEAR(s.measure("relative_viscosity"), eta_r, 1e-12 * eta_r);
    }
}

// loads/hydrostatic body force: the film of prm/calibrated_suspension_film.prm
// at density 2, once as it is and once submerged in a fluid of density 1
// whose hydrostatic pressure balances gravity's component normal to the
// slope (b_h = (0, -g cos theta)). The film's pressure is linear in the
// depth, so its mean is exactly rho' g cos theta h / 2 with rho' = 2 and
// the excess 2 - 1 = 1 (1e-8); the law's stress does not depend on the
// pressure, so the velocity is the same (1e-10). Without the hydrostatic
// load the submerged film would carry the dry one's pressure, twice the
// expected.
TEST(HydrostaticLoad, SubmergedFilmCarriesTheExcessPressureOnly)
{
  const auto film = [](const std::string &name, const std::string &extra) {
    std::filesystem::create_directories("test_output");
    const std::string scene = "test_output/" + name + ".prm";
    std::ofstream(scene) << "include " << source_path("prm/calibrated_suspension_film.prm")
                         << "\nsubsection material\n  set density = 2\nend\n"
                         << extra << "subsection output\n  set directory = test_output/" << name
                         << "\n  set progress = false\n  set vtu = false\nend\n";
    dealii::ParameterHandler handler;
    const Parameters         prm = read_and_check(handler, scene);
    Summary                  s;
    EXPECT_EQ(run_continuum_job(prm, handler, MPI_COMM_WORLD, &s), exit_success);
    return s;
  };
  const Summary dry       = film("film_dry", "");
  const Summary submerged = film("film_submerged",
                                 "subsection loads\n  set hydrostatic density = 1\n  set "
                                 "hydrostatic body force = 0; -sqrt(g*g - slope*slope)\nend\n");
  const double  g_n = std::sqrt(1. - 0.04 * 0.04), h = 24.;
  EXPECT_NEAR(dry.measure("mean_pressure"), 2. * g_n * h / 2., 1e-8 * g_n * h);
  EXPECT_NEAR(submerged.measure("mean_pressure"), g_n * h / 2., 1e-8 * g_n * h);
  const double u = dry.measure("slab_mean_velocity");
  EXPECT_GT(u, 0.);
  EXPECT_NEAR(submerged.measure("slab_mean_velocity"), u, 1e-10 * u);
}

// The sediment of prm/calibrated_suspension_incline.prm (the continuum side
// of the suspension on an incline, benchmarks/suspension_incline): spheres
// three times as dense as the fluid under gravity g = 0.05 at 30 degrees,
// the calibrated mu(J) and phi(J), the particle pressure pinned at the base
// to the spheres' buoyant weight per unit area. The steady state must
// balance, on the scene's 84 cells:
// - along y, the base's pressure less the top's is the solids' buoyant
//   weight (rho_p - rho_f) g cos(theta) int phi dy, int phi dy from the
//   mesh's mass (rho_f + 2 phi over the 0.5 wide strip), to 1e-4 of the
//   base pressure (measured 3.4e-6 of it); the clear fluid's pressure, zero
//   in the exact state, is the discrete one's error, within 2e-4 of it
//   (measured 1.03e-4);
// - along x, the shear stress falls at the mixture's weight along the
//   slope, d tau/dy = -(rho_f + 2 phi) g sin(theta), within 2 % where the
//   sediment is (central differences of the profile at spacing 0.25, whose
//   error is the budget: phi and the stress vary fastest near the
//   sediment's top; measured at most 1.5 %) and at the clear fluid's
//   rho_f g sin(theta) above it (2 clear of the sediment), where phi = 0,
//   the particle pressure vanishes and the law is the fluid's own
//   viscosity, within 1 % (the differences across the elements' kinks of
//   the stress: measured 0.3 % next to the wall, 0.2 % inside);
// - the sediment's top, from the inventory alone, is where phi drops, and
//   it is mesh-converged: the mean velocity on 84 and 168 cells agrees to
//   1e-3 (measured 4e-5).
// With the hydrostatic load left out (the break tried once) the pressure
// carries the fluid's weight too and the first check fails by 1.8.
TEST(SedimentOnAnIncline, BaseCarriesTheBuoyantWeightAndTheClearFluidIsNewtonian)
{
  const double g = 0.05, theta = M_PI / 6., base_pressure = 0.9382;
  const auto   sediment = [&](const std::string &name, const unsigned int cells) {
    return micropolar::testing::run_scene(
      "prm/calibrated_suspension_incline.prm",
      name,
      {{"geometry/generator arguments", "1," + std::to_string(cells) + " : 0,6 : 0.5,48 : true"},
       {"boundary conditions/pressure level", micropolar::testing::str(base_pressure)},
       {"loads/function constants",
        "g=0.05, theta=0.5235987755982988, base_pressure=" +
          micropolar::testing::str(base_pressure)},
       {"output/vtu", "false"}});
  };
  const Summary fine = sediment("sediment_168", 168), scene = sediment("sediment_84", 84);
  ASSERT_EQ(scene.text("status"), "success");
  ASSERT_EQ(fine.text("status"), "success");
  const auto profile =
    micropolar::testing::read_profile(micropolar::testing::last_profile("test_output/sediment_84"));
  using micropolar::testing::column;
  const auto y = column(profile, "y"), tau = column(profile, "shear_stress"),
             p = column(profile, "pressure"), rho = column(profile, "density");
  const double solid = (scene.measure("mass") / 0.5 - 42.) / 2.; // int phi dy
  EXPECT_NEAR(p.front(), base_pressure, 1e-12);
  EXPECT_NEAR(p.front() - p.back(), 2. * g * std::cos(theta) * solid, 1e-4 * base_pressure);
  EXPECT_LT(std::abs(p.back()), 2e-4 * base_pressure);
  unsigned int in_sediment = 0, in_fluid = 0;
  double       top = 0.;
  for (std::size_t k = 1; k + 1 < y.size(); ++k)
    if (rho[k] > 1.)
      top = y[k];
  for (std::size_t k = 1; k + 1 < y.size(); ++k)
    {
      const double slope = (tau[k + 1] - tau[k - 1]) / (y[k + 1] - y[k - 1]);
      if (rho[k] > 1.4) // the sediment (phi > 0.2)
        {
          EXPECT_NEAR(slope, -rho[k] * g * std::sin(theta), 0.02 * rho[k] * g * std::sin(theta))
            << "y = " << y[k];
          ++in_sediment;
        }
      else if (y[k] > top + 2.) // clear fluid
        {
          EXPECT_EQ(rho[k], 1.);
          EXPECT_NEAR(slope, -g * std::sin(theta), 0.01 * g * std::sin(theta)) << "y = " << y[k];
          EXPECT_LT(std::abs(p[k]), 2e-4 * base_pressure);
          ++in_fluid;
        }
    }
  std::cout << "sediment up to y = " << top << ", " << in_sediment << " profile points in it, "
            << in_fluid << " in the clear fluid; mean velocity "
            << scene.measure("slab_mean_velocity") << " (84 cells), "
            << fine.measure("slab_mean_velocity") << " (168)" << std::endl;
  EXPECT_GT(in_sediment, 60u);
  EXPECT_GT(in_fluid, 40u);
  EXPECT_NEAR(scene.measure("slab_mean_velocity"),
              fine.measure("slab_mean_velocity"),
              1e-3 * fine.measure("slab_mean_velocity"));
}

// The eta_r(phi) job on its short version: three solid fractions of the
// frictional disks, each to a detected steady state, the fit, calibrated.prm
// and the continuum cell on every state. The continuum reproduces the
// fitted law at every state to round-off (a linear law in an exact cell);
// the particles' relative viscosity rises with phi and the lubrication
// carries a growing part of it; calibrated.prm includes into a continuum
// scene and gives eta_r(0.2) of the fitted constants there. Whether the
// particles lie within their standard errors of the fit is printed, not
// asserted (the fit's quality on three short noisy states).
TEST(Calibration, SuspensionShortJobFitsAndTheContinuumReproducesTheFit)
{
  const std::string name = "calibration_suspension_short";
  std::filesystem::remove_all("test_output/" + name);
  dealii::ParameterHandler handler;
  const std::string        every_sample =
    "subsection calibration\n  set coarse-graining interval = 1\nend\n";
  const auto prm = coupling::read_calibration_parameters(
    handler, short_suspension_calibration(name, every_sample), false);
  Summary   s;
  const int code = coupling::run_calibration_job(prm, MPI_COMM_WORLD, &s);
  ASSERT_EQ(code, exit_success);
  EXPECT_EQ(s.text("status"), "success");
  const auto states = s.table("states");
  ASSERT_EQ(states.size(), 3u);
  double previous = 1., previous_lubrication = -1.;
  for (const auto &row : states)
    {
      const double phi = row.at("solid_fraction");
      EXPECT_NEAR(phi, row.at("nominal_solid_fraction"), 0.03); // whole disks in a small box
      EXPECT_NEAR(
        row.at("continuum_relative_viscosity"), eta_r_of(s, phi), 1e-9 * eta_r_of(s, phi));
      EXPECT_NEAR(row.at("fitted_relative_viscosity"), eta_r_of(s, phi), 1e-12 * eta_r_of(s, phi));
      EXPECT_GT(row.at("relative_viscosity"), previous) << phi;
      EXPECT_GT(row.at("lubrication_part"), previous_lubrication) << phi;
      EXPECT_GT(row.at("relative_viscosity_standard_error"), 0.);
      previous             = row.at("relative_viscosity");
      previous_lubrication = row.at("lubrication_part");
      // the homogenization interface on every sample: the lattice mean of
      // the coarse-grained shear stress (spacing w and w/2, w = 0.75 body
      // diameters; the kinetic part about the box's mean flow) over eta_f
      // gamma_dot differs from the module's virial only by the lattice's
      // quadrature of the kernel: a fifth of the standard error is its
      // budget (measured: at most 0.1 of it)
      EXPECT_NEAR(row.at("coarse_grained_relative_viscosity"),
                  row.at("relative_viscosity"),
                  0.2 * row.at("relative_viscosity_standard_error"));
      std::cout << "phi = " << phi << ": coarse-grained eta_r "
                << row.at("coarse_grained_relative_viscosity") << " +- "
                << row.at("coarse_grained_relative_viscosity_standard_error") << ", phi "
                << row.at("coarse_grained_solid_fraction") << std::endl;
      std::cout << "phi = " << phi << ": particles eta_r " << row.at("relative_viscosity") << " +- "
                << row.at("relative_viscosity_standard_error") << ", continuum "
                << row.at("continuum_relative_viscosity") << std::endl;
    }
  EXPECT_GT(s.measure("maximum_solid_fraction"), states.back().at("solid_fraction"));
  EXPECT_LE(s.measure("maximum_solid_fraction"), 1.);
  EXPECT_GT(s.measure("viscosity_exponent"), 0.);
  EXPECT_GT(s.measure("maximum_solid_fraction_standard_error"), 0.);

  const std::string calibrated = "test_output/" + name + "/calibrated.prm";
  ASSERT_TRUE(std::filesystem::exists(calibrated));
  EXPECT_NE(read_text(calibrated).find("# Provenance:"), std::string::npos);
  expect_figure("test_output/" + name, s);
  int           cell_code = -1;
  const Summary cell =
    suspension_cell(name + "_included",
                    "include " + std::filesystem::absolute(calibrated).string() +
                      "\nsubsection material\n  subsection suspension\n    set solid fraction = "
                      "0.2\n  end\nend\nsubsection loads\n  set function constants = "
                      "shear_rate=0.1\nend\n",
                    cell_code);
  ASSERT_EQ(cell_code, exit_success);
  const double eta_f = 5.; // the fluid of prm/sdpd_suspension_shear_2d.prm
  EXPECT_NEAR(
    cell.measure("mean_shear_stress") / (eta_f * 0.1), eta_r_of(s, 0.2), 1e-9 * eta_r_of(s, 0.2));

  // --resume with every state done runs none again: the same constants, bit for bit
  dealii::ParameterHandler again_handler;
  const auto               again_prm = coupling::read_calibration_parameters(
    again_handler, short_suspension_calibration(name, every_sample), true);
  Summary again;
  ASSERT_EQ(coupling::run_calibration_job(again_prm, MPI_COMM_WORLD, &again), exit_success);
  EXPECT_EQ(again.measure("maximum_solid_fraction"), s.measure("maximum_solid_fraction"));
  EXPECT_EQ(again.measure("viscosity_exponent"), s.measure("viscosity_exponent"));
  for (unsigned int k = 0; k < 3; ++k)
    EXPECT_EQ(again.table("states")[k].at("particle_wall_time_s"),
              states[k].at("particle_wall_time_s"));

  // eta_r(phi) fitted to the interface's eta_r of the same samples: within
  // a fifth of the combined standard error of the module fit's constants
  const Summary refit = expect_refit_on_the_interface(
    short_suspension_calibration(name, every_sample + fit_the_interface),
    s,
    {{"relative_viscosity", "relative_viscosity"}},
    {"maximum_solid_fraction", "viscosity_exponent"},
    0.2);
  for (const auto &row : refit.table("states"))
    EXPECT_NEAR(row.at("continuum_relative_viscosity"),
                eta_r_of(refit, row.at("solid_fraction")),
                1e-9 * eta_r_of(refit, row.at("solid_fraction")));
}

namespace
{
  /// The short mu(J) calibration writing into test_output/@p name.
  /// The short mu(J) job of tests/calibration/calibrate_suspension_KIND_short.prm
  /// (KIND friction: imposed fractions; pressure: imposed pressures).
  std::string short_friction_calibration(const std::string &name,
                                         const std::string &kind  = "friction",
                                         const std::string &extra = "")
  {
    std::filesystem::create_directories("test_output");
    const std::string file = "test_output/" + name + ".prm";
    std::ofstream(file) << "include "
                        << source_path("tests/calibration/calibrate_suspension_" + kind +
                                       "_short.prm")
                        << "\nsubsection calibration\n  set particle scene = "
                        << source_path("tests/calibration/suspension_" + kind + "_short.prm")
                        << "\n  set continuum scene = " << source_path("prm/viscous_couette.prm")
                        << "\nend\nsubsection output\n  set directory = test_output/" << name
                        << "\n  set progress = false\nend\n"
                        << extra;
    return file;
  }
} // namespace

// The mu(J) job on its short version: the 3D frictional spheres at phi =
// 0.35 and 0.45 (strain 2 each), their particle pressure, viscous number
// and macroscopic friction, the fits of phi_c (phi(J) = phi_c / (1 +
// J^(1/2))) and of the contact friction mu_c (mu = mu_c + J + 5/2 phi_c
// J^(1/2)), calibrated.prm, and the continuum cell of prm/viscous_couette.prm
// at every state's shear rate and particle pressure. The cell's J is the
// particles' (the same eta_f gamma_dot / Pi), so its stress ratio is the
// fitted mu(J) there to the cell's Newton tolerance and its delta (1e-5),
// and the law's phi(J) is the fitted one. The denser state has the larger
// Pi and the smaller J; calibrated.prm includes into the Couette cell and
// gives mu(J) at J = 0.5; --resume gives the same constants bit for bit.
// Measured: Pi = 0.51 and 2.37, J = 0.99 and 0.21, mu = 3.40 +- 0.47 and
// 1.66 +- 0.20, phi_c = 0.662 +- 0.016, mu_c = 0.70 +- 0.19 (Boyer et al.
// 2011: 0.585 and mu_2 = 0.7).
TEST(Calibration, SuspensionFrictionShortJobFitsMuOfJ)
{
  const std::string name = "calibration_suspension_friction_short";
  std::filesystem::remove_all("test_output/" + name);
  dealii::ParameterHandler handler;
  const auto               prm =
    coupling::read_calibration_parameters(handler, short_friction_calibration(name), false);
  Summary   s;
  const int code = coupling::run_calibration_job(prm, MPI_COMM_WORLD, &s);
  ASSERT_EQ(code, exit_success);
  EXPECT_EQ(s.text("status"), "success");
  const double phi_c = s.measure("critical_solid_fraction"), mu_c = s.measure("contact_friction");
  const auto   mu_of  = [&](const double J) { return mu_c + J + 2.5 * phi_c * std::sqrt(J); };
  const auto   states = s.table("states");
  ASSERT_EQ(states.size(), 2u);
  for (const auto &row : states)
    {
      const double J = row.at("viscous_number");
      EXPECT_GT(row.at("particle_pressure"), 0.);
      EXPECT_GT(row.at("friction_standard_error"), 0.);
      EXPECT_NEAR(row.at("fitted_friction"), mu_of(J), 1e-12 * mu_of(J));
      EXPECT_NEAR(row.at("continuum_friction"), mu_of(J), 1e-5 * mu_of(J));
      EXPECT_NEAR(row.at("continuum_solid_fraction"), phi_c / (1. + std::sqrt(J)), 1e-6);
      std::cout << "phi = " << row.at("solid_fraction") << ": J " << J << ", particles mu "
                << row.at("friction") << " +- " << row.at("friction_standard_error")
                << ", continuum " << row.at("continuum_friction") << std::endl;
    }
  EXPECT_GT(states[1].at("particle_pressure"), states[0].at("particle_pressure"));
  EXPECT_LT(states[1].at("viscous_number"), states[0].at("viscous_number"));
  EXPECT_GT(phi_c, states[1].at("solid_fraction"));
  EXPECT_LT(phi_c, 1.);
  EXPECT_GT(mu_c, 0.);
  EXPECT_GT(s.measure("critical_solid_fraction_standard_error"), 0.);
  EXPECT_GT(s.measure("contact_friction_standard_error"), 0.);

  const std::string calibrated = "test_output/" + name + "/calibrated.prm";
  ASSERT_TRUE(std::filesystem::exists(calibrated));
  EXPECT_NE(read_text(calibrated).find("# Provenance:"), std::string::npos);
  expect_figure("test_output/" + name, s);
  // the calibrated law in the Couette cell at J = eta_f gamma_dot / p = 5 * 0.1 / 1 = 0.5
  const std::string scene = "test_output/" + name + "_included.prm";
  std::ofstream(scene) << "include " << source_path("prm/viscous_couette.prm") << "\ninclude "
                       << std::filesystem::absolute(calibrated).string()
                       << "\nsubsection loads\n  set function constants = shear_rate=0.1, "
                          "pressure=1\nend\nsubsection output\n  set directory = test_output/"
                       << name << "_included\n  set progress = false\nend\n";
  dealii::ParameterHandler cell_handler;
  const Parameters         cell_prm = read_and_check(cell_handler, scene);
  Summary                  cell;
  ASSERT_EQ(run_continuum_job(cell_prm, cell_handler, MPI_COMM_WORLD, &cell), exit_success);
  EXPECT_NEAR(cell.measure("mean_shear_stress") / cell.measure("mean_pressure"),
              mu_of(0.5),
              1e-5 * mu_of(0.5));

  // --resume with every state done runs none again: the same constants, bit for bit
  dealii::ParameterHandler again_handler;
  const auto               again_prm =
    coupling::read_calibration_parameters(again_handler, short_friction_calibration(name), true);
  Summary again;
  ASSERT_EQ(coupling::run_calibration_job(again_prm, MPI_COMM_WORLD, &again), exit_success);
  EXPECT_EQ(again.measure("critical_solid_fraction"), phi_c);
  EXPECT_EQ(again.measure("contact_friction"), mu_c);
}

// The mu(J) job at imposed particle pressure on its short version: the 3D
// frictional spheres between rough planes at Pi = 0.6 and 2.4 (1600 steps).
// Each state's phi, J and mu are the layer core's, with block errors; the
// barostat holds Pi within 5 %; the larger Pi packs the core denser (by
// more than the two errors) and gives the smaller J. phi(J) is fitted with
// phi's error and J's carried through the law: phi_c is the weighted mean
// the test recomputes from the states' table (to 1e-9; with the errors of
// J left out of the weights, tried once, it misses by 8.7e-4). The
// continuum cell at the state's core shear rate and particle pressure has
// the particles' J, so its stress ratio is the fitted mu(J) (1e-5, the
// cell's Newton tolerance) and its phi(J) the fitted curve (1e-6); --resume
// gives the same constants bit for bit.
TEST(Calibration, SuspensionPressureShortJobFitsMuAndPhiOfJ)
{
  const std::string name = "calibration_suspension_pressure_short";
  std::filesystem::remove_all("test_output/" + name);
  dealii::ParameterHandler handler;
  const std::string        every_fifth_sample =
    "subsection calibration\n  set coarse-graining interval = 5\nend\n";
  const auto prm = coupling::read_calibration_parameters(
    handler, short_friction_calibration(name, "pressure", every_fifth_sample), false);
  ASSERT_TRUE(prm.imposed_pressure());
  Summary   s;
  const int code = coupling::run_calibration_job(prm, MPI_COMM_WORLD, &s);
  ASSERT_EQ(code, exit_success);
  EXPECT_EQ(s.text("status"), "success");
  const double phi_c = s.measure("critical_solid_fraction"), mu_c = s.measure("contact_friction");
  const auto   mu_of  = [&](const double J) { return mu_c + J + 2.5 * phi_c * std::sqrt(J); };
  const auto   states = s.table("states");
  ASSERT_EQ(states.size(), 2u);
  const double imposed[2] = {0.6, 2.4};
  // phi_c of the weighted fit phi = phi_c g(J), g = 1 / (1 + J^(1/2)), each
  // state's variance sigma_phi^2 + (phi_c g'(J) sigma_J)^2 at the phi_c of
  // the pass before (the job's two passes from the unweighted mean)
  const auto weighted_phi_c_of = [](const std::vector<std::map<std::string, double>> &rows,
                                    const double                                      slope_phi_c) {
    double numerator = 0., denominator = 0.;
    for (const auto &row : rows)
      {
        const double root     = std::sqrt(row.at("viscous_number"));
        const double g        = 1. / (1. + root);
        const double slope    = slope_phi_c * g * g / (2. * root);
        const double variance = std::pow(row.at("solid_fraction_standard_error"), 2) +
                                std::pow(slope * row.at("viscous_number_standard_error"), 2);
        numerator += g * row.at("solid_fraction") / variance;
        denominator += g * g / variance;
      }
    return numerator / denominator;
  };
  // the job's two passes from the unweighted mean
  const auto fitted_phi_c = [&](const std::vector<std::map<std::string, double>> &rows) {
    double start = 0.;
    for (const auto &row : rows)
      start += row.at("solid_fraction") * (1. + std::sqrt(row.at("viscous_number"))) / rows.size();
    return weighted_phi_c_of(rows, weighted_phi_c_of(rows, start));
  };
  EXPECT_NEAR(phi_c, fitted_phi_c(states), 1e-9);
  for (unsigned int k = 0; k < 2; ++k)
    {
      const auto  &row = states[k];
      const double J   = row.at("viscous_number");
      EXPECT_EQ(row.at("imposed_particle_pressure"), imposed[k]);
      EXPECT_LT(std::abs(row.at("particle_pressure") - imposed[k]), 0.05 * imposed[k])
        << row.at("particle_pressure") << " +- " << row.at("particle_pressure_standard_error");
      EXPECT_GT(row.at("solid_fraction_standard_error"), 0.);
      EXPECT_GT(row.at("viscous_number_standard_error"), 0.);
      EXPECT_GT(row.at("friction_standard_error"), 0.);
      EXPECT_GT(row.at("shear_rate"), 0.);
      EXPECT_LT(row.at("shear_rate"), 0.1 * 1.5); // the core's, about the box's 0.1
      EXPECT_NEAR(J, 5. * row.at("shear_rate") / row.at("particle_pressure"), 1e-10 * J);
      EXPECT_NEAR(row.at("fitted_friction"), mu_of(J), 1e-12 * mu_of(J));
      EXPECT_NEAR(row.at("continuum_friction"), mu_of(J), 1e-5 * mu_of(J));
      EXPECT_NEAR(row.at("continuum_solid_fraction"), phi_c / (1. + std::sqrt(J)), 1e-6);
      // the homogenization interface in the layer's core (w = 0.75 body
      // diameters, every fifth sample): its solid fraction, and its shear
      // stress and shear rate (as mu and J at the planes' pressure) are
      // local measures of the same steady layer as the module's (the
      // core's particles and the planes' forces), so they agree within 3
      // combined standard errors; its particle pressures (the mixture's
      // balance, and the bodies' own stress) are reported
      const auto agree = [&](const std::string &coarse, const std::string &module) {
        const double e = std::hypot(row.at("coarse_grained_" + coarse + "_standard_error"),
                                    row.at(module + "_standard_error"));
        EXPECT_GT(e, 0.) << coarse;
        EXPECT_LT(std::abs(row.at("coarse_grained_" + coarse) - row.at(module)), 3. * e)
          << coarse << ": " << row.at("coarse_grained_" + coarse) << " against " << module << " = "
          << row.at(module) << " (combined error " << e << ")";
        std::cout << "Pi = " << imposed[k] << ": coarse-grained " << coarse << " "
                  << row.at("coarse_grained_" + coarse) << " +- "
                  << row.at("coarse_grained_" + coarse + "_standard_error") << ", module "
                  << row.at(module) << " +- " << row.at(module + "_standard_error") << std::endl;
      };
      agree("solid_fraction", "solid_fraction");
      agree("viscous_number", "viscous_number");
      agree("macroscopic_friction", "friction");
      std::cout << "Pi = " << imposed[k] << ": coarse-grained particle pressure "
                << row.at("coarse_grained_particle_pressure") << " +- "
                << row.at("coarse_grained_particle_pressure_standard_error") << ", the bodies' own "
                << row.at("coarse_grained_body_pressure") << " +- "
                << row.at("coarse_grained_body_pressure_standard_error") << std::endl;
      std::cout << "Pi = " << row.at("particle_pressure") << ": phi " << row.at("solid_fraction")
                << " +- " << row.at("solid_fraction_standard_error") << ", J " << J << " +- "
                << row.at("viscous_number_standard_error") << ", mu " << row.at("friction")
                << " +- " << row.at("friction_standard_error") << ", continuum phi(J) "
                << row.at("continuum_solid_fraction") << std::endl;
    }
  EXPECT_GT(states[1].at("solid_fraction") - states[0].at("solid_fraction"),
            states[0].at("solid_fraction_standard_error") +
              states[1].at("solid_fraction_standard_error"));
  EXPECT_LT(states[1].at("viscous_number"), states[0].at("viscous_number"));
  EXPECT_GT(phi_c, states[1].at("solid_fraction"));
  EXPECT_LT(phi_c, 1.);
  EXPECT_GT(mu_c, 0.);
  EXPECT_GT(s.measure("critical_solid_fraction_standard_error"), 0.);
  EXPECT_GT(s.measure("contact_friction_standard_error"), 0.);
  EXPECT_TRUE(s.has_measure("states_solid_fraction_within_standard_error"));

  const std::string calibrated = "test_output/" + name + "/calibrated.prm";
  ASSERT_TRUE(std::filesystem::exists(calibrated));
  const std::string text = read_text(calibrated);
  EXPECT_NE(text.find("# Provenance:"), std::string::npos);
  EXPECT_NE(text.find("imposed Pi = 0.6"), std::string::npos);
  expect_figure("test_output/" + name, s);

  dealii::ParameterHandler again_handler;
  const auto               again_prm = coupling::read_calibration_parameters(
    again_handler, short_friction_calibration(name, "pressure", every_fifth_sample), true);
  Summary again;
  ASSERT_EQ(coupling::run_calibration_job(again_prm, MPI_COMM_WORLD, &again), exit_success);
  EXPECT_EQ(again.measure("critical_solid_fraction"), phi_c);
  EXPECT_EQ(again.measure("contact_friction"), mu_c);

  // phi_c and mu_c fitted to the interface's phi, J and mu of the core:
  // phi_c is the weighted fit of the interface's table (1e-9), and the
  // continuum cell at the interface's core shear rate has the interface's
  // J, so it gives the refitted mu(J) there. How far the constants move is
  // printed: on every fifth of 41 samples the interface's phi and J differ
  // from the module's by up to 1.5 combined errors, and phi_c moved by 2.9
  // combined errors (0.745 +- 0.017 against 0.691 +- 0.008)
  const Summary refit = expect_refit_on_the_interface(
    short_friction_calibration(name, "pressure", every_fifth_sample + fit_the_interface),
    s,
    {{"solid_fraction", "solid_fraction"},
     {"viscous_number", "viscous_number"},
     {"friction", "macroscopic_friction"}},
    {"critical_solid_fraction", "contact_friction"},
    0.);
  EXPECT_NEAR(refit.measure("critical_solid_fraction"), fitted_phi_c(refit.table("states")), 1e-9);
  for (const auto &row : refit.table("states"))
    {
      const double J        = row.at("viscous_number"),
                   refit_mu = refit.measure("contact_friction") + J +
                              2.5 * refit.measure("critical_solid_fraction") * std::sqrt(J);
      EXPECT_NEAR(row.at("continuum_friction"), refit_mu, 1e-5 * refit_mu);
    }
}

// calibration/friction form = full fits all three constants of the
// contact part, mu_1 + (mu_2 - mu_1)/(1 + J_0/J). Five states made from
// Boyer et al.'s law with known constants (mu_1 = 0.32, mu_2 = 0.7, J_0 =
// 0.02, phi_c = 0.585 at J = 0.005 to 0.3, exact phi at imposed fractions,
// errors of 1 % in mu and 5 % in J) are written as finished state files, so
// --resume runs none of them and the job fits them: the constants come back
// to 1e-8 (Levenberg-Marquardt on exact data, from the lowest and highest
// contact parts), the continuum cell of each state gives the law's mu(J)
// (1e-5, the cell's Newton tolerance), and calibrated.prm sets J_0. The
// constant form on the same states leaves a chi^2 per degree of freedom
// above 100 (the contact part rises from 0.33 to 0.63). Two states are too
// few for the full form (a message naming calibration/friction form).
TEST(Calibration, FullFrictionFormRecoversKnownConstants)
{
  const std::string name = "calibration_full_friction";
  const std::string dir  = "test_output/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const double mu_1 = 0.32, mu_2 = 0.7, J_0 = 0.02, phi_c = 0.585, eta_f = 5., rate = 0.1;
  const auto   mu_of = [&](const double J) {
    return mu_1 + (mu_2 - mu_1) * J / (J + J_0) + J + 2.5 * phi_c * std::sqrt(J);
  };
  const std::vector<double> viscous_numbers = {0.005, 0.01, 0.03, 0.1, 0.3};
  std::ostringstream        fractions;
  fractions << std::setprecision(17);
  for (unsigned int k = 0; k < viscous_numbers.size(); ++k)
    {
      const double J = viscous_numbers[k], phi = phi_c / (1. + std::sqrt(J)), Pi = eta_f * rate / J;
      fractions << (k > 0 ? ", " : "") << phi;
      Summary state;
      state.set("status", "success");
      for (const char *zero : {"relative_viscosity_drift_in_standard_errors",
                               "fluid_viscosity_ratio",
                               "lubrication_viscosity_ratio",
                               "contact_viscosity_ratio",
                               "contacts_per_body",
                               "largest_overlap_over_diameter",
                               "first_normal_stress_difference",
                               "first_normal_stress_difference_standard_error",
                               "solid_fraction_standard_error",
                               "wall_time_s",
                               "extensions"})
        state.set_measure(zero, 0.);
      state.set_measure("nominal_solid_fraction", phi);
      state.set_measure("seed", 1.);
      state.set_measure("seeds", 1.);
      state.set_measure("steady", 1.);
      state.set_measure("steps", 1000.);
      state.set_measure("dimension", 3.);
      state.set_measure("solid_fraction", phi);
      state.set_measure("relative_viscosity", mu_of(J) / J);
      state.set_measure("relative_viscosity_standard_error", 0.01 * mu_of(J) / J);
      state.set_measure("shear_rate", rate);
      state.set_measure("fluid_viscosity", eta_f);
      state.set_measure("fluid_density", 1.);
      state.set_measure("particle_pressure", Pi);
      state.set_measure("particle_pressure_standard_error", 0.05 * Pi);
      state.set_measure("viscous_number", J);
      state.set_measure("viscous_number_standard_error", 0.05 * J);
      state.set_measure("macroscopic_friction", mu_of(J));
      state.set_measure("macroscopic_friction_standard_error", 0.01 * mu_of(J));
      state.write(dir + "/state_0" + std::to_string(k) + ".json");
    }
  const auto job = [&](const std::string &form, const std::string &list) {
    return short_friction_calibration(name,
                                      "friction",
                                      "subsection calibration\n  set solid fractions = " + list +
                                        "\n  set friction form = " + form + "\nend\n");
  };
  dealii::ParameterHandler handler;
  const auto               prm =
    coupling::read_calibration_parameters(handler, job("full", fractions.str()), true);
  Summary s;
  ASSERT_EQ(coupling::run_calibration_job(prm, MPI_COMM_WORLD, &s), exit_success);
  EXPECT_EQ(s.text("friction_form"), "full");
  EXPECT_NEAR(s.measure("static_contact_friction"), mu_1, 1e-8);
  EXPECT_NEAR(s.measure("limiting_contact_friction"), mu_2, 1e-8);
  EXPECT_NEAR(s.measure("reference_viscous_number"), J_0, 1e-8);
  EXPECT_NEAR(s.measure("critical_solid_fraction"), phi_c, 1e-10);
  EXPECT_FALSE(s.has_measure("contact_friction"));
  for (const auto &row : s.table("states"))
    {
      const double J = row.at("viscous_number");
      EXPECT_EQ(row.at("particle_wall_time_s"), 0.); // read back, not run
      EXPECT_NEAR(row.at("continuum_friction"), mu_of(J), 1e-5 * mu_of(J)) << J;
    }
  const std::string text  = read_text(dir + "/calibrated.prm");
  const std::string entry = "set reference viscous number = ";
  const auto        at    = text.find(entry);
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_NEAR(std::stod(text.substr(at + entry.size())), J_0, 1e-8);
  EXPECT_NE(text.find("mu_1 + (mu_2 - mu_1)/(1 + J_0/J)"), std::string::npos);

  // the constant form cannot follow the rising contact part
  dealii::ParameterHandler constant_handler;
  const auto               constant_prm =
    coupling::read_calibration_parameters(constant_handler, job("constant", fractions.str()), true);
  Summary constant;
  ASSERT_EQ(coupling::run_calibration_job(constant_prm, MPI_COMM_WORLD, &constant), exit_success);
  EXPECT_GT(constant.measure("friction_chi_squared_per_degree_of_freedom"), 100.);

  dealii::ParameterHandler few;
  try
    {
      coupling::read_calibration_parameters(few, job("full", "0.35, 0.45"), true);
      ADD_FAILURE() << "two states accepted for the full form";
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("calibration/friction form = full"), std::string::npos)
        << e.what();
    }
}

// The power form of phi(I) (calibration/dilatancy form = power): the same
// short states (the grain runs are deterministic: the same bits as the
// linear job's), phi_max - (phi_max - phi_min) I^alpha fitted by
// Levenberg-Marquardt from the line, the law 'inertial' with dilatancy =
// power in calibrated.prm, and the continuum cells' solid fraction equal
// to the fitted curve at every state (1e-6: the cell's Newton tolerance).
// The power form has one constant more, so its chi^2 (not per degree of
// freedom) is at most the line's, which it starts from. The friction
// constants' covariance in summary.json is (J^T W J)^-1 computed again here.
TEST(Calibration, PowerDilatancyFitsAndTheContinuumReproducesIt)
{
  const std::string name = "calibration_power";
  std::filesystem::remove_all("test_output/" + name);
  int           code = -1;
  const Summary s    = run(short_calibration(name,
                                          "subsection calibration\n  set dilatancy form = "
                                             "power\nend\n"),
                        false,
                        code);
  ASSERT_EQ(code, exit_success);
  const double phi_max = s.measure("phi_max"), phi_min = s.measure("phi_min");
  const double alpha = s.measure("dilatancy_exponent");
  EXPECT_GE(alpha, 0.5);
  EXPECT_LE(alpha, 4.);
  EXPECT_GT(s.measure("dilatancy_exponent_standard_error"), 0.);
  for (const auto &row : s.table("states"))
    {
      const double I = row.at("inertial_number");
      EXPECT_NEAR(row.at("continuum_solid_fraction"),
                  phi_max - (phi_max - phi_min) * std::pow(I, alpha),
                  1e-6)
        << I;
    }
  EXPECT_NE(read_text("test_output/" + name + "/calibrated.prm").find("= power"),
            std::string::npos);

  const std::string line_name = "calibration_power_line";
  std::filesystem::remove_all("test_output/" + line_name);
  const Summary line = run(short_calibration(line_name), false, code);
  ASSERT_EQ(code, exit_success);
  const double chi2_power = s.measure("dilatancy_chi_squared_per_degree_of_freedom"),
               chi2_line  = line.measure("dilatancy_chi_squared_per_degree_of_freedom");
  const double states     = s.table("states").size();
  EXPECT_LE(chi2_power * (states - 3.), chi2_line * (states - 2.) * (1. + 1e-9));
  EXPECT_EQ(line.measure("dilatancy_exponent"), 1.);

  // the covariance of the friction constants (the standard errors and
  // covariance_* of summary.json, what a prediction's uncertainty needs) is
  // (J^T W J)^-1 of mu(I) linearized at the fitted constants, W = 1 /
  // sigma^2 of the states' stress ratios: computed here again from the
  // states (1e-4: the Levenberg-Marquardt iterate's distance from the minimum)
  {
    const double               mu_s = line.measure("mu_s"), mu_2 = line.measure("mu_2");
    const double               I_0 = line.measure("I_0");
    dealii::FullMatrix<double> normal(3, 3), covariance(3, 3);
    for (const auto &row : line.table("states"))
      {
        const double                I = row.at("inertial_number"), f = I / (I + I_0);
        const double                w = 1. / std::pow(row.at("stress_ratio_standard_error"), 2);
        const std::array<double, 3> g = {{1. - f, f, -(mu_2 - mu_s) * I / ((I + I_0) * (I + I_0))}};
        for (unsigned int j = 0; j < 3; ++j)
          for (unsigned int k = 0; k < 3; ++k)
            normal(j, k) += w * g[j] * g[k];
      }
    covariance.invert(normal);
    const std::array<std::string, 3> names = {{"mu_s", "mu_2", "I_0"}};
    for (unsigned int j = 0; j < 3; ++j)
      {
        EXPECT_NEAR(line.measure(names[j] + "_standard_error"),
                    std::sqrt(covariance(j, j)),
                    1e-4 * std::sqrt(covariance(j, j)))
          << names[j];
        for (unsigned int k = j + 1; k < 3; ++k)
          EXPECT_NEAR(line.measure("covariance_" + names[j] + "_" + names[k]),
                      covariance(j, k),
                      1e-4 * std::sqrt(covariance(j, j) * covariance(k, k)))
            << names[j] << ", " << names[k];
      }
    std::cout << "correlation of mu_2 and I_0: "
              << covariance(1, 2) / std::sqrt(covariance(1, 1) * covariance(2, 2)) << std::endl;
  }
  std::cout << "chi^2 per degree of freedom of phi(I): line " << chi2_line << ", power "
            << chi2_power << " (alpha = " << alpha << " +- "
            << s.measure("dilatancy_exponent_standard_error") << ")" << std::endl;
}
