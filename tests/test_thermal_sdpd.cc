// Non-isothermal SDPD (doc/sdpd_thermal.md): the two laws of
// thermodynamics, the fluctuations of a particle's temperature, and
// conduction against the heat equation.
#include <micropolar/particles/thermal_sdpd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numeric>
#include <vector>

using namespace micropolar::particles;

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
                                  const ThermalEquationOfState::Type type,
                                  const unsigned int                 dim)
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
    (void)dim;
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
  const auto          s0 = settings_of({{16., 16., 0.}}, ThermalEquationOfState::Type::ideal_gas, 2);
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
                             ThermalEquationOfState::Type::ideal_gas,
                             dim);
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
