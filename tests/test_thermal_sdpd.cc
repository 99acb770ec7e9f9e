// Non-isothermal SDPD (doc/sdpd_thermal.md): the two laws of
// thermodynamics, the fluctuations of a particle's temperature, and
// conduction against the heat equation.
#include <micropolar/particles/thermal_job.h>
#include <micropolar/particles/thermal_sdpd.h>

#include <gtest/gtest.h>

#include "test_support.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <vector>

using namespace micropolar::particles;
using micropolar::Summary;

namespace
{
  constexpr double pi = 3.141592653589793;

  unsigned int test_threads()
  {
    const char *threads = std::getenv("MICROPOLAR_TEST_THREADS");
    return threads ? std::max(1, std::atoi(threads)) : 2;
  }

  /// A box of lattice spacing 1, Lucy kernel of cut-off 3, mass 1.
  ThermalSdpdSettings settings_of(const std::array<double, 3>       &box,
                                  const ThermalEquationOfState::Type type)
  {
    ThermalSdpdSettings s;
    s.box_lengths                           = box;
    s.equation_of_state.type                = type;
    s.equation_of_state.reference_volume    = 1.;
    s.equation_of_state.mass                = 1.;
    s.equation_of_state.sound_speed         = 10.;
    s.equation_of_state.reference_density   = 1.;
    s.equation_of_state.gas_constant        = 1.;
    s.equation_of_state.background_pressure = 0.;
    s.viscosity                             = 1.;
    s.conductivity                          = 10.;
    s.threads                               = test_threads();
    return s;
  }

  /// A shear wave u_x = U sin(2 pi y / L_y) and a temperature mode along x.
  template <int dim>
  void start_disturbed(ThermalSdpdSystem<dim> &system, const ThermalSdpdSettings &s, double C)
  {
    const double lx = s.box_lengths[0], ly = s.box_lengths[1];
    system.initialize_lattice(
      [&](const double *x) { return 1. + 0.2 * std::sin(2. * pi * x[0] / lx); },
      [&](const double *) { return C; },
      [&](const double *x, double *v) {
        v[0] = 0.5 * std::sin(2. * pi * x[1] / ly);
        v[1] = 0.2 * std::cos(2. * pi * x[0] / lx);
      });
  }

  /// The amplitude of sin(k x) in the particles' temperatures (about T0).
  template <int dim>
  double sine_amplitude(const ThermalSdpdSystem<dim> &system, double k)
  {
    double sum = 0.;
    for (unsigned int i = 0; i < system.n_particles(); ++i)
      sum += system.temperature(i) * std::sin(k * system.position[dim * i]);
    return 2. * sum / system.n_particles();
  }
} // namespace

// Without noise the exchange step conserves energy to round-off and the
// velocity-Verlet step of the reversible part to second order: the largest
// energy error over a fixed time falls four times per halving of dt.
TEST(ThermalSdpd, EnergyIsConservedToSecondOrderAndMomentumExactly)
{
  const auto          s0 = settings_of({{16., 16., 0.}}, ThermalEquationOfState::Type::ideal_gas);
  const double        end_time = 20.;
  std::vector<double> errors;
  for (const double dt : {0.008, 0.004, 0.002})
    {
      auto s      = s0;
      s.time_step = dt;
      ThermalSdpdSystem<2> system(s);
      start_disturbed(system, s, 5.);
      ASSERT_LT(dt, system.stable_time_step());
      const double E0 = system.total_energy(), K0 = system.kinetic_energy();
      double       largest = 0.;
      const auto   steps   = static_cast<unsigned int>(std::lround(end_time / dt));
      for (unsigned int n = 0; n < steps; ++n)
        {
          system.step();
          largest = std::max(largest, std::abs(system.total_energy() - E0));
        }
      ASSERT_TRUE(system.instability().empty()) << system.instability();
      for (const double p : system.total_momentum())
        EXPECT_LT(std::abs(p), 1e-11);
      // the shear wave decays: energy is exchanged, not only kept
      EXPECT_LT(system.kinetic_energy(), 0.5 * K0);
      errors.push_back(largest / E0);
      std::cout << "dt " << dt << " steps " << steps << " largest |E - E0| / E0 " << largest / E0
                << std::endl;
    }
  for (unsigned int k = 1; k < errors.size(); ++k)
    {
      const double order = std::log2(errors[k - 1] / errors[k]);
      std::cout << "order " << order << std::endl;
      EXPECT_GT(order, 1.8);
      EXPECT_LT(order, 2.2);
    }
}

// Without noise the total entropy never decreases, in 2D and 3D: viscous
// heating and conduction produce it, the reversible step keeps each
// particle's entropy.
template <int dim>
void entropy_never_decreases()
{
  const auto s = settings_of(dim == 2 ? std::array<double, 3>{{16., 16., 0.}}
                                      : std::array<double, 3>{{10., 10., 10.}},
                             ThermalEquationOfState::Type::ideal_gas);
  auto t      = s;
  t.time_step = 0.005;
  ThermalSdpdSystem<dim> system(t);
  start_disturbed(system, t, 5.);
  const double S0       = system.total_entropy();
  double       previous = S0, smallest_change = 1e300;
  for (unsigned int n = 0; n < (dim == 2 ? 2000u : 600u); ++n)
    {
      system.step();
      const double S  = system.total_entropy();
      smallest_change = std::min(smallest_change, S - previous);
      previous        = S;
    }
  ASSERT_TRUE(system.instability().empty()) << system.instability();
  std::cout << "dim " << dim << ": S - S0 = " << previous - S0 << ", smallest change in a step "
            << smallest_change << std::endl;
  EXPECT_GE(smallest_change, -1e-12 * system.n_particles());
  EXPECT_GT(previous - S0, 1e-3);
}

TEST(ThermalSdpd, EntropyNeverDecreasesWithoutNoise2D)
{
  entropy_never_decreases<2>();
}

TEST(ThermalSdpd, EntropyNeverDecreasesWithoutNoise3D)
{
  entropy_never_decreases<3>();
}

// At equilibrium with noise a particle's temperature fluctuates with
// variance k_B T^2 / C (Einstein; the particle's internal energy is
// Gamma-distributed, so exactly k_B <T>^2 / (C + k_B)), and the kinetic
// temperature m <v^2> / (D k_B) is the particles' mean temperature
// (equipartition between the momenta and the internal energies).
template <int dim>
void temperature_fluctuations(const ThermalEquationOfState::Type type)
{
  auto s = settings_of(
    dim == 2 ? std::array<double, 3>{{16., 16., 0.}} : std::array<double, 3>{{9., 9., 9.}}, type);
  s.boltzmann_constant     = 1.;
  s.conductivity           = 20.;
  s.time_step              = 0.01;
  s.seed                   = 7;
  const double           C = 50.;
  ThermalSdpdSystem<dim> system(s);
  system.initialize_lattice([](const double *) { return 1.; }, [&](const double *) { return C; });
  ASSERT_LT(s.time_step, system.stable_time_step());
  // the variance over the particles in each sample, averaged over samples
  // 10 steps apart after 1000 steps (sum of squares about the sample mean)
  std::vector<double> variance, mean, kinetic;
  for (unsigned int n = 1; n <= (dim == 2 ? 6000u : 3000u); ++n)
    {
      system.step();
      if (n <= 1000 || n % 10 != 0)
        continue;
      double sum = 0., squares = 0.;
      for (unsigned int i = 0; i < system.n_particles(); ++i)
        sum += system.temperature(i);
      const double m = sum / system.n_particles();
      for (unsigned int i = 0; i < system.n_particles(); ++i)
        squares += std::pow(system.temperature(i) - m, 2);
      variance.push_back(squares / (system.n_particles() - 1));
      mean.push_back(m);
      kinetic.push_back(system.kinetic_temperature());
    }
  ASSERT_TRUE(system.instability().empty()) << system.instability();
  auto average = [](const std::vector<double> &v) {
    return std::accumulate(v.begin(), v.end(), 0.) / v.size();
  };
  const double T = average(mean), var = average(variance);
  const double exact = s.boltzmann_constant * T * T / (C + s.boltzmann_constant);
  std::cout << "dim " << dim << ": <T> " << T << ", var T " << var << ", k_B <T>^2/(C + k_B) "
            << exact << " (ratio " << var / exact << "), k_B <T>^2 / C "
            << s.boltzmann_constant * T * T / C << ", kinetic temperature " << average(kinetic)
            << std::endl;
  EXPECT_NEAR(var / exact, 1., 0.05);
  EXPECT_NEAR(average(kinetic) / T, 1., 0.02);
}

TEST(ThermalSdpd, TemperatureVarianceIsKbTSquaredOverCIdealGas2D)
{
  temperature_fluctuations<2>(ThermalEquationOfState::Type::ideal_gas);
}

TEST(ThermalSdpd, TemperatureVarianceIsKbTSquaredOverCLiquid2D)
{
  temperature_fluctuations<2>(ThermalEquationOfState::Type::liquid);
}

TEST(ThermalSdpd, TemperatureVarianceIsKbTSquaredOverCIdealGas3D)
{
  temperature_fluctuations<3>(ThermalEquationOfState::Type::ideal_gas);
}

// Two blocks at T1 and T2 of heat capacities C1 and C2 per particle
// equilibrate to (C1 T1 + C2 T2) / (C1 + C2) (no noise). The liquid does
// not move (its pressure does not depend on T); the ideal gas expands and
// its motion is dissipated into heat: with E = C T for the gas too, the
// final temperature is the same.
template <int dim>
void two_blocks(const ThermalEquationOfState::Type type,
                const double                       tolerance,
                const double                       energy_tolerance)
{
  auto s = settings_of(dim == 2 ? std::array<double, 3>{{24., 10., 0.}}
                                : std::array<double, 3>{{24., 10., 10.}},
                       type);
  s.conductivity            = 40.;
  s.time_step               = 0.02;
  const double           T1 = 1., T2 = 2., C1 = 10., C2 = 30., lx = s.box_lengths[0];
  auto                   left = [&](const double *x) { return x[0] < 0.5 * lx; };
  ThermalSdpdSystem<dim> system(s);
  system.initialize_lattice([&](const double *x) { return left(x) ? T1 : T2; },
                            [&](const double *x) { return left(x) ? C1 : C2; });
  ASSERT_LT(s.time_step, system.stable_time_step());
  const double expected = (C1 * T1 + C2 * T2) / (C1 + C2);
  const double E0       = system.total_energy();
  for (unsigned int n = 0; n < 4000; ++n)
    system.step();
  ASSERT_TRUE(system.instability().empty()) << system.instability();
  double largest = 0.;
  for (unsigned int i = 0; i < system.n_particles(); ++i)
    largest = std::max(largest, std::abs(system.temperature(i) - expected));
  std::cout << "dim " << dim << ": expected " << expected << ", largest |T_i - expected| "
            << largest << ", kinetic energy " << system.kinetic_energy() << ", energy change "
            << system.total_energy() - E0 << std::endl;
  EXPECT_LT(largest / (T2 - T1), tolerance);
  EXPECT_LT(std::abs(system.total_energy() - E0), energy_tolerance * E0);
}

TEST(ThermalSdpd, TwoBlocksEquilibrateToTheCapacityWeightedMeanLiquid2D)
{
  // at rest: the reversible step does nothing, energy is kept to round-off
  two_blocks<2>(ThermalEquationOfState::Type::liquid, 1e-4, 1e-12);
}

TEST(ThermalSdpd, TwoBlocksEquilibrateToTheCapacityWeightedMeanIdealGas2D)
{
  // the flow's energy error is the Verlet step's: 3.3e-9 at dt 0.008 in the
  // energy test, so about 2e-8 at dt 0.02
  two_blocks<2>(ThermalEquationOfState::Type::ideal_gas, 1e-3, 1e-7);
}

// Steady conduction between walls at T_low and T_high: the profile is
// linear, and the conductivity measured from the heat flux into the walls
// over the bulk's temperature gradient is the input kappa within 5 %.
TEST(ThermalSdpd, SteadyConductionBetweenWallsGivesTheInputConductivity)
{
  auto s                   = settings_of({{10., 24., 0.}}, ThermalEquationOfState::Type::liquid);
  s.walls                  = true;
  s.lower_wall_temperature = 1.;
  s.upper_wall_temperature = 1.2;
  s.conductivity           = 40.;
  s.time_step              = 0.02;
  const double         C = 10., ly = s.box_lengths[1];
  ThermalSdpdSystem<2> system(s);
  system.initialize_lattice([](const double *) { return 1.1; }, [&](const double *) { return C; });
  // to the steady state (diffusion time L^2 C d / kappa = 144), then the
  // wall heat rates over a window
  for (unsigned int n = 0; n < 20000; ++n)
    system.step();
  const double lower0 = system.wall_heat(0), upper0 = system.wall_heat(1), t0 = system.time();
  for (unsigned int n = 0; n < 2000; ++n)
    system.step();
  ASSERT_TRUE(system.instability().empty()) << system.instability();
  const double window = system.time() - t0;
  // heat per time and wall length: into the lower wall, out of the upper one
  const double into_lower = (system.wall_heat(0) - lower0) / window / s.box_lengths[0];
  const double from_upper = -(system.wall_heat(1) - upper0) / window / s.box_lengths[0];
  // least-squares slope of T(y) over the middle half
  double sy = 0., st = 0., syy = 0., syt = 0., count = 0.;
  double largest_residual = 0.;
  for (unsigned int i = 0; i < system.n_particles(); ++i)
    {
      const double y = system.position[2 * i + 1];
      if (y < 0.25 * ly || y > 0.75 * ly)
        continue;
      const double T = system.temperature(i);
      sy += y, st += T, syy += y * y, syt += y * T, ++count;
    }
  const double slope     = (count * syt - sy * st) / (count * syy - sy * sy);
  const double intercept = (st - slope * sy) / count;
  for (unsigned int i = 0; i < system.n_particles(); ++i)
    {
      const double y = system.position[2 * i + 1];
      if (y >= 0.25 * ly && y <= 0.75 * ly)
        largest_residual =
          std::max(largest_residual, std::abs(system.temperature(i) - intercept - slope * y));
    }
  const double kappa = 0.5 * (into_lower + from_upper) / slope;
  std::cout << "flux into the lower wall " << into_lower << ", out of the upper " << from_upper
            << ", slope " << slope << ", measured kappa " << kappa << " (input " << s.conductivity
            << "), largest residual of the linear fit " << largest_residual << std::endl;
  EXPECT_NEAR(into_lower / from_upper, 1., 1e-3); // steady
  EXPECT_NEAR(kappa / s.conductivity, 1., 0.05);
  EXPECT_LT(largest_residual, 1e-3 * (s.upper_wall_temperature - s.lower_wall_temperature));
}

// A sinusoidal temperature mode decays as exp(-kappa k^2 t / (rho c_v))
// within 5 %, rho c_v = C d per volume (the liquid: no thermal expansion,
// so c_p = c_v and the mode does not drive a flow).
template <int dim>
void mode_decay()
{
  auto s = settings_of(dim == 2 ? std::array<double, 3>{{64., 10., 0.}}
                                : std::array<double, 3>{{36., 9., 9.}},
                       ThermalEquationOfState::Type::liquid);
  s.conductivity           = 40.;
  s.time_step              = 0.02;
  const double           C = 10., k = 2. * pi / s.box_lengths[0];
  ThermalSdpdSystem<dim> system(s);
  system.initialize_lattice([&](const double *x) { return 1. + 0.1 * std::sin(k * x[0]); },
                            [&](const double *) { return C; });
  const double d        = system.density[0];
  const double expected = s.conductivity * k * k / (C * d);
  const double a0       = sine_amplitude(system, k);
  const double end_time = 1. / expected; // one e-fold
  while (system.time() < end_time - 1e-9)
    system.step();
  const double rate = -std::log(sine_amplitude(system, k) / a0) / system.time();
  std::cout << "dim " << dim << ": decay rate " << rate << ", kappa k^2 / (C d) " << expected
            << " (ratio " << rate / expected << ")" << std::endl;
  EXPECT_NEAR(rate / expected, 1., 0.05);
}

TEST(ThermalSdpd, TemperatureModeDecaysAtTheHeatEquationsRate2D)
{
  mode_decay<2>();
}

TEST(ThermalSdpd, TemperatureModeDecaysAtTheHeatEquationsRate3D)
{
  mode_decay<3>();
}

namespace
{
  /// Runs the scene of @p file (one of prm/) into test_output/@p name.
  Summary run_thermal_scene(const std::string &file, const std::string &name)
  {
    dealii::ParameterHandler handler;
    auto prm             = read_thermal_parameters(handler, micropolar::testing::source_path(file));
    prm.output_directory = "test_output/" + name;
    prm.progress         = false;
    prm.settings.threads = test_threads();
    std::filesystem::remove_all(prm.output_directory);
    Summary   summary;
    const int code = run_thermal_job(prm, handler, MPI_COMM_SELF, &summary);
    EXPECT_EQ(code, 0);
    return summary;
  }
} // namespace

// The three scenes of prm/ reach what their files state (doc/sdpd_thermal.md).
TEST(ThermalScenes, ConductionBetweenWallsMeasuresKappa)
{
  const auto summary = run_thermal_scene("prm/sdpd_thermal_conduction.prm", "thermal_conduction");
  EXPECT_LT(std::abs(summary.measure("conductivity_relative_error")), 0.05);
  EXPECT_NEAR(summary.measure("heat_flux_into_lower_wall") /
                summary.measure("heat_flux_from_upper_wall"),
              1.,
              1e-3);
  // with the reservoirs' Q / T_wall, entropy never decreases
  EXPECT_GE(summary.measure("smallest_entropy_change_in_a_step"), -1e-12);
  EXPECT_LT(summary.measure("energy_change_over_energy"), 1e-12); // at rest: no Verlet error
}

TEST(ThermalScenes, ModeDecaysAtTheHeatEquationsRate)
{
  const auto summary = run_thermal_scene("prm/sdpd_thermal_mode.prm", "thermal_mode");
  EXPECT_LT(std::abs(summary.measure("mode_decay_rate_relative_error")), 0.05);
  EXPECT_GE(summary.measure("smallest_entropy_change_in_a_step"), -1e-12);
}

TEST(ThermalScenes, EquilibriumFluctuations)
{
  const auto summary = run_thermal_scene("prm/sdpd_thermal_equilibrium.prm", "thermal_equilibrium");
  EXPECT_LT(std::abs(summary.measure("temperature_variance_relative_error")), 0.05);
  EXPECT_LT(std::abs(summary.measure("kinetic_temperature_relative_error")), 0.02);
  EXPECT_LT(summary.measure("energy_change_over_energy"), 1e-5);
  EXPECT_EQ(summary.measure("snapshots"), 6.);
}

TEST(ThermalScenes, TwoBlocksReachTheCapacityWeightedMean)
{
  const auto summary = run_thermal_scene("prm/sdpd_thermal_blocks.prm", "thermal_blocks");
  EXPECT_DOUBLE_EQ(summary.measure("expected_final_temperature"), 1.75);
  EXPECT_LT(summary.measure("largest_temperature_deviation_over_difference"), 1e-3);
  EXPECT_GE(summary.measure("smallest_entropy_change_in_a_step"), -1e-12);
}
