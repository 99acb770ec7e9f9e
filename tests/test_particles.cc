// The SDPD particle module (model.md 5): kernels, the pair noise and its
// covariance (fluctuation-dissipation), equal and opposite pair forces,
// Lees-Edwards images, the equilibrium temperature, the shear viscosity,
// determinism over threads, and bad input.
#include <deal.II/base/parameter_handler.h>

#include <micropolar/core/input_error.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/particles/particle_job.h>
#include <micropolar/particles/sdpd.h>

#include <gtest/gtest.h>

#include "sheared_disks.h"
#include "test_support.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <zlib.h>

using namespace micropolar;
using namespace micropolar::particles;
using micropolar::testing::sheared_disks;
using micropolar::testing::source_path;

namespace
{
  /// int W over the plane or space by the midpoint rule in r.
  template <int dim>
  double kernel_integral(const Kernel<dim> &kernel)
  {
    const unsigned int n = 200000;
    const double       h = kernel.cutoff(), dr = h / n;
    double             sum = 0.;
    for (unsigned int k = 0; k < n; ++k)
      {
        const double r = (k + 0.5) * dr;
        sum += kernel.value(r) * (dim == 2 ? 2. * M_PI * r : 4. * M_PI * r * r) * dr;
      }
    return sum;
  }

  /// Runs a particle scene with changed entries; returns its summary.
  Summary run_particles(const std::string                        &prm_file,
                        const std::string                        &name,
                        const std::map<std::string, std::string> &changes = {},
                        int                                      *code    = nullptr,
                        MPI_Comm                                  comm    = MPI_COMM_SELF)
  {
    dealii::ParameterHandler handler;
    ParticleParameters::declare(handler);
    read_parameter_file(handler, source_path(prm_file));
    set_entry(handler, "output/directory", "test_output/" + name);
    set_entry(handler, "output/progress", "false");
    // ctest runs the particle cases on one thread each, side by side (the
    // results do not depend on the thread count: SdpdScenes.SameResultWithOneAndTwoThreads);
    // a case that sets the threads itself keeps them
    if (const char *threads = std::getenv("MICROPOLAR_TEST_THREADS"))
      set_entry(handler, "particles/threads", threads);
    for (const auto &[path, value] : changes)
      set_entry(handler, path, value);
    ParticleParameters prm;
    prm.parameter_file = prm_file;
    prm.parse(handler);
    // each case starts from an empty folder (what an earlier test session
    // left there would be kept in place of a failed run)
    if (dealii::Utilities::MPI::this_mpi_process(comm) == 0)
      std::filesystem::remove_all(prm.output_directory);
    MPI_Barrier(comm);
    Summary   summary;
    const int c = run_particle_job(prm, handler, comm, &summary);
    if (code)
      *code = c;
    return summary;
  }
} // namespace

// Both kernels integrate to one in 2D and 3D, and F = -W'(r)/r matches a
// central difference of W.
TEST(Kernel, NormalisedWithConsistentGradient)
{
  for (const auto type : {Kernel<2>::Type::lucy, Kernel<2>::Type::wendland_c2})
    {
      const Kernel<2> k2(type, 2.5);
      const Kernel<3> k3(type, 2.5);
      EXPECT_NEAR(kernel_integral(k2), 1., 1e-8) << Kernel<2>::name(type);
      EXPECT_NEAR(kernel_integral(k3), 1., 1e-8) << Kernel<2>::name(type);
      for (const double r : {0.1, 0.7, 1.3, 2.0, 2.4})
        {
          const double eps         = 1e-6;
          const double derivative2 = (k2.value(r + eps) - k2.value(r - eps)) / (2 * eps);
          const double derivative3 = (k3.value(r + eps) - k3.value(r - eps)) / (2 * eps);
          EXPECT_NEAR(
            k2.gradient_factor(r), -derivative2 / r, 1e-7 * k2.gradient_factor(r) + 1e-12);
          EXPECT_NEAR(
            k3.gradient_factor(r), -derivative3 / r, 1e-7 * k3.gradient_factor(r) + 1e-12);
        }
      EXPECT_EQ(k2.value(2.5), 0.);
      EXPECT_EQ(k2.gradient_factor(2.6), 0.);
    }
}

// The pair noise has the covariance the fluctuation-dissipation theorem
// needs: A^2 <t t^T> + B^2 <tr^2>/D^2 e e^T = 2 kT gamma (a I + b e e^T) dt
// with a = eta (D+2)/D, b = eta (D+2)(D-2)/D, A^2 = 4 kT a gamma,
// B^2 = 2 kT gamma eta (D+2)(D-2)(D-1)/D (doc/sdpd.md). Sampled over 4e5
// pair keys; the mean is zero.
template <int dim>
void check_noise_covariance()
{
  const CounterRandom random(42);
  const double        dt = 0.01, kT = 0.7, eta = 1.3, gamma = 0.9, D = dim;
  double              e[dim];
  for (unsigned int d = 0; d < dim; ++d)
    e[d] = 1. + d;
  double norm = 0.;
  for (unsigned int d = 0; d < dim; ++d)
    norm += e[d] * e[d];
  for (unsigned int d = 0; d < dim; ++d)
    e[d] /= std::sqrt(norm);
  const double       a = eta * (D + 2.) / D, b = eta * (D + 2.) * (D - 2.) / D;
  const double       A = std::sqrt(4. * kT * a * gamma);
  const double       B = std::sqrt(2. * kT * gamma * eta * (D + 2.) * (D - 2.) * (D - 1.) / D);
  const unsigned int samples   = 400000;
  double             mean[dim] = {}, covariance[dim][dim] = {};
  for (unsigned int k = 0; k < samples; ++k)
    {
      double traceless[dim], trace;
      particles::internal::pair_noise<dim>(random.pair_key(7, k, k + 1), e, dt, traceless, trace);
      double x[dim];
      for (unsigned int p = 0; p < dim; ++p)
        x[p] = A * traceless[p] + B * trace / D * e[p];
      for (unsigned int p = 0; p < dim; ++p)
        {
          mean[p] += x[p] / samples;
          for (unsigned int q = 0; q < dim; ++q)
            covariance[p][q] += x[p] * x[q] / samples;
        }
    }
  for (unsigned int p = 0; p < dim; ++p)
    {
      EXPECT_NEAR(mean[p], 0., 0.01 * std::sqrt(2. * kT * gamma * (a + b) * dt));
      for (unsigned int q = 0; q < dim; ++q)
        {
          const double expected = 2. * kT * gamma * (a * (p == q) + b * e[p] * e[q]) * dt;
          EXPECT_NEAR(covariance[p][q], expected, 0.01 * 2. * kT * gamma * (a + b) * dt)
            << dim << "D " << p << q;
        }
    }
}

TEST(PairNoise, CovarianceSatisfiesFluctuationDissipation2D)
{
  check_noise_covariance<2>();
}

TEST(PairNoise, CovarianceSatisfiesFluctuationDissipation3D)
{
  check_noise_covariance<3>();
}

// The counter-based numbers: uniform of unit variance, the same for the
// same counters, different for different ones.
TEST(PairNoise, CounterBasedNumbers)
{
  const CounterRandom random(3);
  EXPECT_EQ(random.pair_key(5, 1, 2), random.pair_key(5, 1, 2));
  EXPECT_NE(random.pair_key(5, 1, 2), random.pair_key(6, 1, 2));
  EXPECT_NE(random.pair_key(5, 1, 2), random.pair_key(5, 2, 1));
  double sum = 0., sum2 = 0.;
  for (unsigned int k = 0; k < 100000; ++k)
    {
      const double x = CounterRandom::centred(random.pair_key(1, k, 0), 0);
      EXPECT_LE(std::abs(x), std::sqrt(3.));
      sum += x, sum2 += x * x;
    }
  EXPECT_NEAR(sum / 1e5, 0., 0.01);
  EXPECT_NEAR(sum2 / 1e5, 1., 0.01);
}

// Lees-Edwards minimum image: a particle near the bottom sees one near the
// top through the image above, shifted by the offset and the velocity jump.
TEST(LeesEdwards, ImageMapping)
{
  const std::array<double, 3> box{{10., 12., 0.}};
  const double                offset = 3.25, jump = 0.5 * 12.;
  const double xi[2] = {1., 0.5}, xj[2] = {3.75, 11.5}, vi[2] = {0.1, 0.2}, vj[2] = {-0.3, 0.};
  double       r[2], v[2];
  particles::internal::separation<2>(xi, xj, vi, vj, box, offset, jump, r, v);
  // j's image below the box: (3.75 - 3.25, 11.5 - 12) = (0.5, -0.5)
  EXPECT_NEAR(r[0], 0.5, 1e-14);
  EXPECT_NEAR(r[1], 1.0, 1e-14);
  EXPECT_NEAR(v[0], 0.1 - (-0.3 - jump), 1e-14);
  EXPECT_NEAR(v[1], 0.2, 1e-14);
  // and the other way round: exactly opposite
  double r2[2], v2[2];
  particles::internal::separation<2>(xj, xi, vj, vi, box, offset, jump, r2, v2);
  for (unsigned int d = 0; d < 2; ++d)
    {
      EXPECT_NEAR(r2[d], -r[d], 1e-14);
      EXPECT_NEAR(v2[d], -v[d], 1e-14);
    }
  // periodic wrap along x
  const double xk[2] = {9.5, 0.5};
  particles::internal::separation<2>(xi, xk, vi, vi, box, offset, jump, r, v);
  EXPECT_NEAR(r[0], 1.5, 1e-14);
  EXPECT_NEAR(r[1], 0., 1e-14);
}

// Pair forces are equal and opposite: the forces of a thermal state sum to
// round-off, in 2D and 3D, and the total momentum stays at round-off.
template <int dim>
void check_momentum()
{
  SdpdSettings s;
  for (unsigned int d = 0; d < dim; ++d)
    s.box_lengths[d] = 10.;
  s.cutoff_ratio = 3.;
  s.temperature  = 1.;
  s.time_step    = 0.005;
  SdpdSystem<dim> system(s);
  system.initialize_lattice();
  for (unsigned int k = 0; k < 50; ++k)
    system.step();
  double net[dim] = {}, scale = 0.;
  for (unsigned int i = 0; i < system.n_particles(); ++i)
    for (unsigned int d = 0; d < dim; ++d)
      {
        net[d] += system.force[dim * i + d];
        scale += std::abs(system.force[dim * i + d]);
      }
  const auto   momentum = system.total_momentum();
  const double thermal  = system.n_particles() * std::sqrt(system.particle_mass() * s.temperature);
  for (unsigned int d = 0; d < dim; ++d)
    {
      EXPECT_LT(std::abs(net[d]), 1e-12 * scale) << dim << "D";
      EXPECT_LT(std::abs(momentum[d]), 1e-12 * thermal) << dim << "D";
    }
}

TEST(PairForces, EqualAndOpposite2D)
{
  check_momentum<2>();
}

TEST(PairForces, EqualAndOpposite3D)
{
  check_momentum<3>();
}

// Equilibrium (prm/sdpd_equilibrium.prm): m <v_a^2> / k_B T within 2 % of 1
// per component; momentum conserved to round-off.
TEST(SdpdScenes, EquilibriumTemperature)
{
  int           code = -1;
  const Summary s    = run_particles("prm/sdpd_equilibrium.prm", "sdpd_equilibrium", {}, &code);
  ASSERT_EQ(code, 0);
  EXPECT_NEAR(s.measure("temperature_ratio_x"), 1., 0.02);
  EXPECT_NEAR(s.measure("temperature_ratio_y"), 1., 0.02);
  EXPECT_LT(s.measure("max_momentum_relative"), 1e-12);
}

// The same state in 3D (Wendland kernel): within 2 %.
TEST(SdpdScenes, EquilibriumTemperature3D)
{
  int           code = -1;
  const Summary s    = run_particles("prm/sdpd_equilibrium.prm",
                                  "sdpd_equilibrium_3d",
                                  {{"dimension", "3"},
                                      {"particles/box", "10, 10, 10"},
                                      {"particles/kernel", "wendland"},
                                      {"particles/cutoff", "2.5"},
                                      {"time stepping/steps", "1500"}},
                                  &code);
  ASSERT_EQ(code, 0);
  for (const std::string c : {"x", "y", "z"})
    EXPECT_NEAR(s.measure("temperature_ratio_" + c), 1., 0.02) << c;
  EXPECT_LT(s.measure("max_momentum_relative"), 1e-12);
}

// A run does not depend on the number of threads.
TEST(SdpdScenes, SameResultWithOneAndTwoThreads)
{
  const std::map<std::string, std::string> short_run = {{"time stepping/steps", "300"},
                                                        {"sampling/start", "100"}};
  auto                                     one = short_run, two = short_run;
  one["particles/threads"] = "1";
  two["particles/threads"] = "2";
  const Summary a          = run_particles("prm/sdpd_equilibrium.prm", "sdpd_threads_1", one);
  const Summary b          = run_particles("prm/sdpd_equilibrium.prm", "sdpd_threads_2", two);
  EXPECT_EQ(a.measure("temperature_ratio_x"), b.measure("temperature_ratio_x"));
  EXPECT_EQ(a.measure("pressure_xy"), b.measure("pressure_xy"));
}

// The neighbour list's skin, the threads and leaving out the virial do not
// change a trajectory, bit for bit: a thermal fluid under Lees-Edwards shear
// with two rigid disks (2D, cold: the shear flow sets the rebuilds), and a
// thermal fluid between walls, the upper one
// moving (3D). The skin is really used: the list is rebuilt in fewer than a
// third of the steps.
template <int dim>
void check_neighbour_skin(const SdpdSettings &base, const unsigned int steps)
{
  SdpdSettings plain = base, skinned = base;
  plain.skin      = 0.;
  plain.threads   = 1;
  skinned.skin    = 0.8;
  skinned.threads = 2;
  SdpdSystem<dim> a(plain), b(skinned);
  a.initialize_lattice();
  b.initialize_lattice();
  for (unsigned int step = 1; step <= steps; ++step)
    {
      a.step();
      b.step(step % 3 == 0); // the virial only every third step
    }
  EXPECT_GT(a.n_list_builds(), steps - 1) << dim << "D";
  EXPECT_LT(3 * b.n_list_builds(), steps) << dim << "D";
  EXPECT_EQ(a.position, b.position) << dim << "D";
  EXPECT_EQ(a.velocity, b.velocity) << dim << "D";
  EXPECT_EQ(a.density, b.density) << dim << "D";
  for (unsigned int k = 0; k < a.n_bodies(); ++k)
    EXPECT_EQ(a.body(k).angular_momentum, b.body(k).angular_momentum) << k;
  // the last step kept the virial (steps is a multiple of 3)
  EXPECT_EQ(a.pressure_tensor(), b.pressure_tensor()) << dim << "D";
  b.step(false);
  EXPECT_THROW(b.pressure_tensor(), std::logic_error);
}

TEST(SdpdNeighbours, SkinThreadsAndVirialDoNotChangeTheTrajectory)
{
  SdpdSettings sheared;
  sheared.box_lengths  = {{24., 24., 0.}};
  sheared.cutoff_ratio = 3.;
  sheared.temperature  = 0.01; // the shear, not the noise, sets the rebuilds
  sheared.shear_rate   = 1.;
  sheared.time_step    = 0.01;
  sheared.bodies       = {{{7.5, 14.5, 0., 3.}}, {{17.5, 9.5, 0., 3.}}};
  check_neighbour_skin<2>(sheared, 300);

  SdpdSettings walls;
  walls.box_lengths            = {{9., 9., 9.}};
  walls.cutoff_ratio           = 2.;
  walls.temperature            = 1.;
  walls.walls                  = true;
  walls.wall_velocity          = 1.;
  walls.time_step              = 0.01;
  walls.equation_of_state.type = EquationOfState::Type::tait;
  check_neighbour_skin<3>(walls, 150);
}

// Lees-Edwards shear without noise: the viscous pair force on the sheared
// lattice gives the input viscosity to the lattice-sum error (0.2 %).
TEST(SdpdScenes, ShearViscosityWithoutNoise)
{
  int           code = -1;
  const Summary s    = run_particles("prm/sdpd_shear_viscosity.prm",
                                  "sdpd_shear_cold",
                                  {{"particles/temperature", "0"},
                                      {"particles/cutoff", "3"},
                                      {"time stepping/steps", "1000"},
                                      {"sampling/start", "200"}},
                                  &code);
  ASSERT_EQ(code, 0);
  EXPECT_NEAR(s.measure("shear_viscosity_ratio"), 1., 0.005);
}

// Lees-Edwards shear at k_B T = 1 (prm/sdpd_shear_viscosity.prm): the
// measured viscosity within 5 % of the input at eta = 5, 10 and shear
// rates 0.5, 1.
TEST(SdpdScenes, ShearViscosityTwoViscositiesTwoRates)
{
  unsigned int seed = 7;
  for (const double eta : {5., 10.})
    for (const double rate : {0.5, 1.})
      {
        int           code = -1;
        const Summary s    = run_particles("prm/sdpd_shear_viscosity.prm",
                                        "sdpd_shear",
                                        {{"particles/viscosity", std::to_string(eta)},
                                            {"particles/shear rate", std::to_string(rate)},
                                            {"particles/seed", std::to_string(seed++)}},
                                        &code);
        ASSERT_EQ(code, 0);
        EXPECT_NEAR(s.measure("shear_viscosity_ratio"), 1., 0.05) << eta << " " << rate;
      }
}

// Bad input: a time step above the stable limit and a box shorter than
// three cut-offs are named, and nothing is written.
TEST(SdpdScenes, BadInputNamesTheParameter)
{
  for (const auto &[entry, value, name] :
       std::vector<std::tuple<std::string, std::string, std::string>>{
         {"time stepping/time step", "0.2", "time stepping/time step"},
         {"particles/box", "6, 32", "particles/box"},
         {"particles/kernel", "gauss", "particles/kernel"},
         {"particles/rigid bodies", "10, 10, 0.5", "particles/rigid bodies"},
         {"particles/rigid bodies", "10, 40, 3", "particles/rigid bodies"},
         {"particles/rigid bodies", "10, 10, 3; 15, 10, 3", "particles/rigid bodies"},
         {"particles/rigid bodies", "2, 10, 3; 29, 10, 3", "particles/rigid bodies"},
         {"lubrication/minimum gap", "0", "lubrication/minimum gap"},
         {"lubrication/cutoff gap", "0.001", "lubrication/cutoff gap"}})
    {
      const std::string folder = "test_output/sdpd_bad_input";
      std::filesystem::remove_all(folder);
      try
        {
          run_particles("prm/sdpd_equilibrium.prm", "sdpd_bad_input", {{entry, value}});
          ADD_FAILURE() << "no error for " << entry << " = " << value;
        }
      catch (const InputError &e)
        {
          EXPECT_EQ(e.parameter(), name);
        }
      EXPECT_FALSE(std::filesystem::exists(folder)) << entry;
    }
}

// Velocity Verlet of the viscous pair force loses stability near 0.085 h^2
// rho / eta (Lucy, cut-off 3: stable at 0.078, a runaway at 0.09 and 0.1).
// The parse-time limit 0.06 h^2 rho / eta refuses such a step; a state run
// there anyway (the system class does not check) is caught by the
// instability check that the job makes after every step, long before the
// numbers overflow.
TEST(SdpdStability, ViscousLimitAndRunawayDetection)
{
  try
    {
      run_particles("prm/sdpd_equilibrium.prm",
                    "sdpd_viscous_limit",
                    {{"particles/viscosity", "50"}, {"time stepping/time step", "0.018"}});
      ADD_FAILURE() << "no error";
    }
  catch (const InputError &e)
    {
      EXPECT_EQ(e.parameter(), "time stepping/time step");
    }
  SdpdSettings settings;
  settings.box_lengths = {{32., 32., 0.}};
  settings.viscosity   = 50.;
  settings.time_step   = 0.1 * 9. / 50.; // 0.1 h^2 rho / eta
  SdpdSystem<2> system(settings);
  system.initialize_lattice();
  unsigned int caught = 0;
  for (unsigned int step = 1; step <= 5000 && caught == 0; ++step)
    {
      system.step();
      if (!system.instability().empty())
        caught = step;
    }
  ASSERT_GT(caught, 0u) << "the runaway was not caught";
  double largest = 0.;
  for (const double v : system.velocity)
    largest = std::max(largest, std::abs(v));
  EXPECT_TRUE(std::isfinite(largest)) << "caught only after the overflow";
  EXPECT_NE(system.instability().find("kernel cut-offs per step"), std::string::npos);
  // at the stable 0.06 h^2 rho / eta the same state keeps its temperature
  settings.time_step = 0.06 * 9. / 50.;
  SdpdSystem<2> stable(settings);
  stable.initialize_lattice();
  for (unsigned int step = 1; step <= 1000; ++step)
    {
      stable.step();
      ASSERT_TRUE(stable.instability().empty()) << "step " << step;
    }
  EXPECT_NEAR(stable.temperature_ratio()[0], 1., 0.1);
}

namespace
{
  /// Starting Poiseuille flow between walls at y = 0 and L (Morris et al. 1997).
  double starting_poiseuille(
    const double y, const double t, const double F, const double nu, const double L)
  {
    double u = F / (2. * nu) * y * (L - y);
    for (unsigned int n = 0; n < 200; ++n)
      {
        const double k = 2. * n + 1.;
        u -= 4. * F * L * L / (nu * std::pow(M_PI * k, 3)) * std::sin(k * M_PI * y / L) *
             std::exp(-k * k * M_PI * M_PI * nu * t / (L * L));
      }
    return u;
  }

  /// The relative L2 difference of a profile_NNNN.csv against @p exact(y).
  template <typename Exact>
  double profile_error(const std::string &file, Exact &&exact)
  {
    const auto profile = micropolar::testing::read_profile(file);
    const auto y       = micropolar::testing::column(profile, "y"),
               u       = micropolar::testing::column(profile, "velocity_x");
    double difference = 0., norm = 0.;
    for (std::size_t k = 0; k < y.size(); ++k)
      {
        difference += std::pow(u[k] - exact(y[k]), 2);
        norm += std::pow(exact(y[k]), 2);
      }
    EXPECT_GT(y.size(), 10u) << file;
    return std::sqrt(difference / norm);
  }
} // namespace

// Body-force-driven flow between walls of frozen particles
// (prm/sdpd_poiseuille.prm): the profile at t = 2, 5, 40 (nu t / L^2 =
// 0.05, 0.125, 1) against the series solution, L2 relative error < 2 %.
TEST(SdpdScenes, StartingPoiseuilleFlowBetweenWalls)
{
  int           code = -1;
  const Summary s    = run_particles("prm/sdpd_poiseuille.prm", "sdpd_poiseuille", {}, &code);
  ASSERT_EQ(code, 0);
  ASSERT_EQ(s.measure("profiles"), 3.);
  const double times[] = {2., 5., 40.};
  for (unsigned int k = 0; k < 3; ++k)
    {
      const std::string file =
        "test_output/sdpd_poiseuille/profile_000" + std::to_string(k) + ".csv";
      const double error = profile_error(
        file, [&](const double y) { return starting_poiseuille(y, times[k], 0.01, 10., 20.); });
      EXPECT_LT(error, 0.02) << "t = " << times[k];
    }
}

// A shear-thinning matrix in Lees-Edwards shear without noise
// (prm/sdpd_shear_thinning.prm): over two decades of shear rate (lambda
// gamma_dot = 0.1 to 10) the measured viscosity is the input Carreau curve
// to the lattice-sum error of the Newtonian case (0.5 %, its test above),
// and Cross's at one rate. Each particle's SPH shear rate is the imposed one.
TEST(SdpdScenes, ShearThinningMatrixFollowsTheInputCurve)
{
  for (const char *model : {"carreau", "cross"})
    for (const double rate : {0.01, 0.1, 1.})
      {
        if (std::string(model) == "cross" && rate != 0.1)
          continue;
        int           code = -1;
        const Summary s    = run_particles("prm/sdpd_shear_thinning.prm",
                                        "sdpd_thinning",
                                        {{"particles/shear rate", micropolar::testing::str(rate)},
                                            {"matrix/viscosity model", model}},
                                        &code);
        ASSERT_EQ(code, 0);
        const double expected = s.measure("matrix_viscosity_ratio_at_shear_rate");
        std::cout << model << " rate " << rate << ": eta / eta0 "
                  << s.measure("shear_viscosity_ratio") << ", input " << expected
                  << ", mean SPH shear rate " << s.measure("mean_local_shear_rate") << std::endl;
        EXPECT_NEAR(s.measure("shear_viscosity_ratio") / expected, 1., 0.005)
          << model << " " << rate;
        EXPECT_NEAR(s.measure("mean_local_shear_rate") / rate, 1., 0.005);
      }
}

namespace
{
  /**
   * The steady Poiseuille profile of a Carreau fluid between walls at y =
   * 0 and L under a body force g (density 1): sigma_xy = g (L/2 - y) =
   * eta(gamma_dot) gamma_dot, inverted for gamma_dot by bisection and
   * integrated from the wall by Simpson's rule (1e-9 relative).
   */
  double carreau_poiseuille(const double           y,
                            const double           g,
                            const double           L,
                            const MatrixViscosity &matrix,
                            const double           eta0)
  {
    auto rate = [&](const double stress) {
      double low = 0., high = 1.;
      while (matrix.viscosity(eta0, high) * high < stress)
        high *= 2.;
      for (unsigned int k = 0; k < 200; ++k)
        {
          const double middle                                             = 0.5 * (low + high);
          (matrix.viscosity(eta0, middle) * middle < stress ? low : high) = middle;
        }
      return 0.5 * (low + high);
    };
    const double       end = std::min(y, L - y);
    const unsigned int n   = 2000;
    double             u   = 0.;
    for (unsigned int k = 0; k < n; ++k)
      {
        const double a = end * k / n, b = end * (k + 1) / n;
        u += (rate(g * (0.5 * L - a)) + 4. * rate(g * (0.5 * L - 0.5 * (a + b))) +
              rate(g * (0.5 * L - b))) *
             (b - a) / 6.;
      }
    return u;
  }
} // namespace

// A shear-thinning (Carreau) matrix driven between walls
// (prm/sdpd_shear_thinning_poiseuille.prm): the steady profile at t = 150
// against the exact one of the input curve.
TEST(SdpdScenes, ShearThinningPoiseuilleFlowBetweenWalls)
{
  int           code = -1;
  const Summary s =
    run_particles("prm/sdpd_shear_thinning_poiseuille.prm", "sdpd_thinning_poiseuille", {}, &code);
  ASSERT_EQ(code, 0);
  MatrixViscosity carreau;
  carreau.type          = MatrixViscosity::Type::carreau;
  carreau.time_constant = 50.;
  carreau.exponent      = 0.5;
  const double error =
    profile_error("test_output/sdpd_thinning_poiseuille/profile_0000.csv",
                  [&](const double y) { return carreau_poiseuille(y, 0.05, 20., carreau, 10.); });
  // The resolution's error: 1.8 % here (20 spacings across), 0.31 % for
  // the same flow in a channel of 40 spacings (doc/sdpd.md); the run is
  // deterministic, so the bound is 2 %. The Newtonian parabola of eta0 is
  // 45 % below this profile at the centre.
  std::cout << "L2 relative error " << error << std::endl;
  EXPECT_LT(error, 0.02);
}

// A moving upper wall: the steady Couette profile u = U y / L within 2 %.
TEST(SdpdScenes, CouetteFlowBetweenMovingWalls)
{
  int           code = -1;
  const Summary s    = run_particles("prm/sdpd_poiseuille.prm",
                                  "sdpd_couette",
                                  {{"particles/body force", "0"},
                                      {"particles/wall velocity", "0.05"},
                                      {"sampling/profile times", "40"}},
                                  &code);
  ASSERT_EQ(code, 0);
  const double error = profile_error("test_output/sdpd_couette/profile_0000.csv",
                                     [](const double y) { return 0.05 * y / 20.; });
  EXPECT_LT(error, 0.02);
}

// One rigid disk in Lees-Edwards shear (prm/sdpd_sphere_in_shear.prm,
// central viscous force): it rotates at half the vorticity within 3 %.
TEST(SdpdScenes, RigidDiskRotatesAtHalfTheVorticity)
{
  int           code = -1;
  const Summary s    = run_particles("prm/sdpd_sphere_in_shear.prm", "sdpd_disk", {}, &code);
  ASSERT_EQ(code, 0);
  EXPECT_NEAR(s.measure("body_spin_over_half_vorticity_0"), 1., 0.03);
  EXPECT_NEAR(s.measure("body_angular_velocity_0"), -0.05, 0.0015);
}

// One rigid sphere in 3D Lees-Edwards shear (prm/sdpd_sphere_in_shear_3d.prm):
// it rotates about the vorticity axis at half the vorticity within 3 %, and
// its spin about the other two axes is below a tenth of that.
TEST(SdpdScenes, RigidSphereRotatesAtHalfTheVorticity)
{
  int           code = -1;
  const Summary s = run_particles("prm/sdpd_sphere_in_shear_3d.prm", "sdpd_sphere_3d", {}, &code);
  ASSERT_EQ(code, 0);
  EXPECT_NEAR(s.measure("body_spin_over_half_vorticity_0"), 1., 0.03);
  EXPECT_LT(std::abs(s.measure("body_angular_velocity_x_0")), 0.005);
  EXPECT_LT(std::abs(s.measure("body_angular_velocity_y_0")), 0.005);
  // the window-averaged spin profile: the body's bin holds its spin
  const auto profile  = micropolar::testing::read_profile("test_output/sdpd_sphere_3d/profile.csv");
  const auto spin     = micropolar::testing::column(profile, "body_spin_z");
  const auto count    = micropolar::testing::column(profile, "body_samples");
  double     spin_sum = 0., samples = 0.;
  for (std::size_t k = 0; k < spin.size(); ++k)
    spin_sum += spin[k] * count[k], samples += count[k];
  EXPECT_EQ(samples, s.measure("samples"));
  EXPECT_NEAR(spin_sum / samples, s.measure("body_angular_velocity_0"), 1e-9);
}

namespace
{
  std::string base64_decode(const std::string &text)
  {
    const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string       out;
    unsigned int      buffer = 0, bits = 0;
    for (const char c : text)
      {
        if (c == '=')
          break;
        const auto v = alphabet.find(c);
        if (v == std::string::npos)
          continue;
        buffer = (buffer << 6) | v;
        bits += 6;
        if (bits >= 8)
          {
            bits -= 8;
            out.push_back(char((buffer >> bits) & 0xff));
          }
      }
    return out;
  }

  /// The Float32 values of the DataArray @p name of a zlib-compressed,
  /// base64-encoded VTU file (one block: a header of four UInt32, then the
  /// compressed data, each base64-encoded on its own).
  std::vector<float> decode_vtu_array(const std::string &vtu, const std::string &name)
  {
    const auto tag = vtu.find("Name=\"" + name + "\"");
    EXPECT_NE(tag, std::string::npos) << name;
    if (tag == std::string::npos)
      return {};
    const auto        begin  = vtu.find('>', tag) + 1;
    const std::string text   = micropolar::trim(vtu.substr(begin, vtu.find('<', begin) - begin));
    const auto        header = base64_decode(text.substr(0, 24)); // 16 bytes
    std::uint32_t     h[4];
    std::memcpy(h, header.data(), 16);
    EXPECT_EQ(h[0], 1u); // one block
    const std::string  compressed = base64_decode(text.substr(24));
    std::vector<float> values(h[1] / sizeof(float));
    uLongf             size = h[1];
    EXPECT_EQ(uncompress(reinterpret_cast<Bytef *>(values.data()),
                         &size,
                         reinterpret_cast<const Bytef *>(compressed.data()),
                         compressed.size()),
              Z_OK);
    return values;
  }
} // namespace

// Particle snapshots for ParaView: particles_NNNN.vtu every interval,
// written by deal.II's DataOutBase (compressed binary VTU) and listed with
// their times in particles.pvd; every particle is a vertex, the kind array
// marks the members of the disk (as many as its lattice particles) and the
// walls.
TEST(SdpdScenes, SnapshotsForParaView)
{
  int           code = -1;
  const Summary s    = run_particles(
    "prm/sdpd_sphere_in_shear.prm",
    "sdpd_snapshots",
    {{"time stepping/steps", "20"}, {"sampling/start", "0"}, {"output/snapshot interval", "10"}},
    &code);
  ASSERT_EQ(code, 0);
  EXPECT_EQ(s.measure("snapshots"), 2.);
  const std::string pvd =
    micropolar::testing::read_text("test_output/sdpd_snapshots/particles.pvd");
  EXPECT_NE(pvd.find("timestep=\"0.1\""), std::string::npos) << pvd; // dt 0.01, steps 10, 20
  EXPECT_NE(pvd.find("particles_0001.vtu"), std::string::npos);
  const std::string vtu =
    micropolar::testing::read_text("test_output/sdpd_snapshots/particles_0001.vtu");
  const unsigned int n = 32 * 32; // the box of the scene, spacing 1, no walls
  EXPECT_NE(vtu.find("NumberOfPoints=\"" + std::to_string(n) + "\""), std::string::npos);
  // written by DataOutBase: compressed binary, about 30 bytes per particle
  // (the hand-written ASCII file took 73 for these 1024 particles)
  EXPECT_NE(vtu.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_LT(vtu.size(), 40u * n);
  // the kind array: 1 for the disk's members, 0 for the fluid
  const std::vector<float> kind = decode_vtu_array(vtu, "kind");
  ASSERT_EQ(kind.size(), n);
  unsigned int members = 0, fluid = 0;
  for (const float k : kind)
    members += k == 1.f, fluid += k == 0.f;
  EXPECT_EQ(members + fluid, n);
  EXPECT_NEAR(double(members) / n, s.measure("solid_fraction"), 1e-12);
}

// A body needs a centre coordinate per dimension: a 3D file with a 2D disk
// (x, y, radius) is refused, naming the entry.
TEST(SdpdScenes, RigidBodyCoordinatesPerDimension)
{
  try
    {
      run_particles("prm/sdpd_sphere_in_shear.prm",
                    "sdpd_disk_3d",
                    {{"dimension", "3"}, {"particles/box", "32, 32, 32"}});
      ADD_FAILURE() << "no error";
    }
  catch (const InputError &e)
    {
      EXPECT_EQ(e.parameter(), "particles/rigid bodies");
    }
  EXPECT_FALSE(std::filesystem::exists("test_output/sdpd_disk_3d"));
}

// Several independent states (seeds 1, 2, 3) spread over the MPI ranks
// (ctest runs this under mpirun -np 2 as well): each writes its folder, and
// summary.json holds the mean over the states and its standard error.
TEST(SdpdStates, IndependentStatesOverRanks)
{
  int           code = -1;
  const Summary s    = run_particles("prm/sdpd_equilibrium.prm",
                                  "sdpd_states",
                                  {{"particles/states", "3"},
                                      {"particles/box", "16, 16"},
                                      {"particles/threads", "1"},
                                      {"time stepping/steps", "1500"}},
                                  &code,
                                  MPI_COMM_WORLD);
  EXPECT_EQ(code, 0);
  if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) != 0)
    return;
  EXPECT_EQ(s.measure("states"), 3.);
  EXPECT_NEAR(s.measure("temperature_ratio_x"), 1., 0.03);
  EXPECT_GT(s.measure("temperature_ratio_x_standard_error"), 0.);
  EXPECT_LT(s.measure("temperature_ratio_x_standard_error"), 0.03);
  for (const std::string k : {"0000", "0001", "0002"})
    EXPECT_TRUE(std::filesystem::exists("test_output/sdpd_states/state_" + k + "/summary.json"))
      << k;
}

namespace
{
  /**
   * Runs the suspension scene @p file and the same fluid without its
   * bodies; checks the solid fraction against @p phi_expected and the
   * intrinsic viscosity (eta_r - 1) / phi_h against the dilute limit
   * @p coefficient (2 for disks, Einstein's 2.5 for spheres) within 15 %.
   * phi_h is the solid fraction of the hydrodynamic radius R - 0.4
   * spacings (doc/sdpd.md: the no-slip surface of a body of frozen members
   * lies 0.39 (2D) to 0.43 (3D) spacings inside the members' radius). The
   * band is the spread of that correction (it changes phi_h by 2 % in 2D,
   * 5 % in 3D) plus the statistical error of one run's increment eta_r - 1,
   * which is only 8 % of eta (not measured separately); measured 2.02 (2D)
   * and 2.34 (3D). The earlier band
   * (eta_r within 10 % of 1 + 2 phi) admitted any intrinsic viscosity from
   * 0 to 4.
   */
  void check_dilute_suspension(const std::string &file,
                               const std::string &name,
                               const double       phi_expected,
                               const double       coefficient,
                               const double       radius,
                               const unsigned int dimension)
  {
    int           code       = -1;
    const Summary suspension = run_particles(file, name, {}, &code);
    ASSERT_EQ(code, 0);
    const Summary fluid =
      run_particles(file, name + "_fluid", {{"particles/rigid bodies", ""}}, &code);
    ASSERT_EQ(code, 0);
    const double phi = suspension.measure("solid_fraction");
    EXPECT_NEAR(phi, phi_expected, 0.002);
    const double relative =
      suspension.measure("shear_viscosity") / fluid.measure("shear_viscosity");
    const double phi_hydrodynamic = phi * std::pow((radius - 0.4) / radius, dimension);
    const double intrinsic        = (relative - 1.) / phi_hydrodynamic;
    EXPECT_NEAR(intrinsic / coefficient, 1., 0.15)
      << "eta_r = " << relative << ", phi = " << phi << ", phi_h = " << phi_hydrodynamic;
  }
} // namespace

// A dilute suspension of rigid disks (prm/sdpd_suspension.prm, phi = 0.054):
// the relative viscosity within 10 % of the dilute limit 1 + 2 phi.
TEST(SdpdScenes, DiluteSuspensionRelativeViscosity)
{
  check_dilute_suspension("prm/sdpd_suspension.prm", "sdpd_suspension", 0.054, 2., 4., 2);
}

// The same in 3D (prm/sdpd_suspension_3d.prm, one sphere, phi = 0.054):
// the relative viscosity within 10 % of Einstein's 1 + 2.5 phi.
TEST(SdpdScenes, DiluteSphereSuspensionRelativeViscosity)
{
  check_dilute_suspension("prm/sdpd_suspension_3d.prm", "sdpd_suspension_3d", 0.054, 2.5, 3., 3);
}

// A dense suspension (prm/sdpd_suspension_dense.prm, 16 disks, phi = 0.40)
// with the lubrication correction: it runs to the end, no two disks ever
// overlap and the smallest gap stays above the minimum gap; the same scene
// without the correction does overlap (in a third of the steps, the last
// ones: the first 5000 steps have none, doc/sdpd.md), so the assertion on
// overlaps is one a broken lubrication fails. The disks turn with the
// flow. The normal stress difference is reported, not asserted: a single
// run's value has a statistical error of its own size.
TEST(SdpdScenes, DenseSuspensionWithLubrication)
{
  int           code = -1;
  const Summary s    = run_particles("prm/sdpd_suspension_dense.prm", "sdpd_dense", {}, &code);
  ASSERT_EQ(code, 0);
  const double phi = s.measure("solid_fraction");
  EXPECT_NEAR(phi, 0.4, 0.01);
  EXPECT_EQ(s.measure("overlapping_steps"), 0.);
  EXPECT_GT(s.measure("smallest_gap"), 0.01);
  EXPECT_GT(s.measure("shear_viscosity_ratio"), 1. + 2. * phi);
  EXPECT_NEAR(s.measure("mean_body_spin_over_half_vorticity"), 1., 0.1);

  const Summary without = run_particles("prm/sdpd_suspension_dense.prm",
                                        "sdpd_dense_without_lubrication",
                                        {{"lubrication/enabled", "false"}},
                                        &code);
  ASSERT_EQ(code, 0);
  EXPECT_GT(without.measure("overlapping_steps"), 100.);
  EXPECT_LT(without.measure("smallest_gap"), 0.);
}

namespace
{
  /// The smallest gap and the largest contact overlap (over a diameter)
  /// of the colliding disks over @p steps, the steps in contact, and the
  /// speed of approach (v_0 - v_1) . n of the step before the first contact.
  std::array<double, 4> collide(SdpdSystem<2> &system, const unsigned int steps)
  {
    std::array<double, 4> result{{std::numeric_limits<double>::infinity(), 0., 0., 0.}};
    double                approach = 0.;
    for (unsigned int step = 0; step < steps; ++step)
      {
        system.step();
        EXPECT_TRUE(system.instability().empty()) << system.instability();
        result[0] = std::min(result[0], system.smallest_gap());
        result[1] = std::max(result[1], system.largest_overlap());
        if (system.n_contacts() > 0 && result[2] == 0.)
          result[3] = approach;
        result[2] += system.n_contacts();
        // the disks never cross y = 0 or L_y here: the minimum image in x only
        const auto &a = system.body(0), &b = system.body(1);
        double      r[2] = {a.centre[0] - b.centre[0], a.centre[1] - b.centre[1]};
        r[0] -= 30. * std::round(r[0] / 30.);
        const double distance = std::hypot(r[0], r[1]);
        approach =
          -((a.velocity[0] - b.velocity[0]) * r[0] + (a.velocity[1] - b.velocity[1]) * r[1]) /
          distance;
      }
    return result;
  }
} // namespace

// Bodies denser than the fluid (particles/rigid body density) under a body
// force along x and y: in a periodic box the total momentum, the fluid's
// plus each body's mass times its velocity, grows at exactly the total
// weight, the fluid's mass plus 2.5 times the bodies' members', times the
// body force (to round-off over 400 steps, with noise, lubrication and
// contacts, which all conserve momentum). With the bodies' extra weight
// left out (the break tried once) this test and the next fail.
TEST(DenseBodies, TotalMomentumGrowsAtTheTotalWeight)
{
  auto settings               = sheared_disks(true, 2e4, true);
  settings.shear_rate         = 0.;
  settings.temperature        = 0.5;
  settings.body_force         = 0.01;
  settings.body_force_y       = -0.02;
  settings.body_density_ratio = 2.5;
  SdpdSystem<2> system(settings);
  system.initialize_lattice();
  double weight = system.particle_mass() * system.n_particles();
  for (unsigned int b = 0; b < system.n_bodies(); ++b)
    {
      const double members = system.particle_mass() * system.body(b).members.size();
      EXPECT_DOUBLE_EQ(system.body(b).mass, 2.5 * members);
      weight += system.body(b).mass - members;
    }
  const auto         start = system.total_momentum();
  const unsigned int steps = 400;
  for (unsigned int k = 0; k < steps; ++k)
    system.step(false);
  const auto   end = system.total_momentum();
  const double t   = steps * settings.time_step;
  EXPECT_NEAR(end[0] - start[0], weight * 0.01 * t, 1e-9 * weight * 0.01 * t);
  EXPECT_NEAR(end[1] - start[1], -weight * 0.02 * t, 1e-9 * weight * 0.02 * t);
}

// Buoyancy: a disk between walls under a body force along -y (g = 0.05,
// no noise) settles through the fluid's hydrostatic pressure, which its
// members feel as the fluid does. Its mean velocity over t = 20 to 30
// (after the column's acoustic transient) is the Stokes settling velocity
// of its buoyant weight (rho_p/rho_f - 1) m g: zero for a neutrally buoyant
// disk (below 2 % of the densest one's; measured 1.1 %), and linear in
// rho_p/rho_f - 1 (the Reynolds number is 0.05): the disk of density 2
// settles twice as fast as the one of 1.5, within 5 % (measured 1.96: the
// nearer base slows the faster one a little). A weight that ignored the
// buoyancy, rho_p m g, would give the ratio 4/3.
TEST(DenseBodies, SettlingVelocityIsLinearInTheBuoyantWeight)
{
  const auto settling = [](const double ratio) {
    auto settings               = sheared_disks(false);
    settings.shear_rate         = 0.;
    settings.walls              = true;
    settings.bodies             = {{{15., 18., 0., 4.}}};
    settings.body_force_y       = -0.05;
    settings.body_density_ratio = ratio;
    SdpdSystem<2> system(settings);
    system.initialize_lattice();
    double mean = 0.;
    for (unsigned int k = 1; k <= 6000; ++k)
      {
        system.step(false);
        if (k > 4000)
          mean += system.body(0).velocity[1] / 2000.;
      }
    std::cout << "rho_p / rho_f = " << ratio << ": settling velocity " << mean
              << " at y = " << system.body(0).centre[1] << std::endl;
    return mean;
  };
  const double neutral = settling(1.), lighter = settling(1.5), denser = settling(2.);
  EXPECT_LT(denser, 0.);
  EXPECT_LT(std::abs(neutral), 0.02 * std::abs(denser));
  EXPECT_NEAR(denser / lighter, 2., 0.1);
}

// A rough base (particles/rough base radius): a row of five frozen disks of
// radius 3 on the lower wall, touching each other (spacing 6, centres at
// y = 3), and two disks of radius 4 twice as dense as the fluid released
// above two of its dips under a body force along -y (no noise, with
// contacts, eta_f = 0.5 so that they land within the test's time). The
// frozen disks and their members never move (exactly: they are obstacles of
// infinite mass), and each falling disk comes to rest in its dip, touching
// its two neighbours of the base: its centre at 3 + sqrt(7^2 - 3^2) = 9.3246
// less the overlap of its buoyant weight, 1e-4 at k_n = 2e4 (measured
// 9.3244; the budget of 0.01 is a hundredth of a lattice spacing). Without
// the frozen bodies' contacts (the break tried once) the disks sink to
// 9.146 and sway. With lubrication (3000 steps: its h^-3/2 drains the last
// gap slowly) the base stays at rest too and no disk reaches into it. The
// solid-fraction profile counts the moving disks' members only: its sum over
// the rows of the initial lattice is their number of members.
TEST(RoughBase, FrozenDisksHoldADenseDiskInTheirDip)
{
  const double resting = 3. + std::sqrt(49. - 9.);
  const auto   run     = [&](const bool lubrication, const unsigned int steps) {
    auto settings                  = sheared_disks(true, 2e4, lubrication);
    settings.viscosity             = 0.5;
    settings.shear_rate            = 0.;
    settings.walls                 = true;
    settings.base_roughness_radius = 3.;
    settings.bodies                = {{{6., 11., 0., 4.}}, {{18., 11., 0., 4.}}};
    settings.body_force_y          = -0.2;
    settings.body_density_ratio    = 2.;
    SdpdSystem<2> system(settings);
    system.initialize_lattice();
    EXPECT_EQ(system.n_bodies(), 7u);
    {
      const auto   fraction = system.solid_fraction_profile(30);
      double       members  = 0.;
      unsigned int moving   = 0;
      for (const double f : fraction)
        members += 30. * f;
      for (unsigned int b = 0; b < 2; ++b)
        moving += system.body(b).members.size();
      EXPECT_NEAR(members, moving, 1e-9);
    }
    std::vector<double> base_members;
    for (unsigned int b = 2; b < 7; ++b)
      {
        EXPECT_TRUE(system.body(b).frozen);
        EXPECT_DOUBLE_EQ(system.body(b).centre[0], 3. + 6. * (b - 2));
        EXPECT_DOUBLE_EQ(system.body(b).centre[1], 3.);
        for (const unsigned int i : system.body(b).members)
          for (unsigned int d = 0; d < 2; ++d)
            base_members.push_back(system.position[2 * i + d]);
      }
    double lowest = std::numeric_limits<double>::infinity();
    for (unsigned int k = 0; k < steps; ++k)
      {
        system.step(false);
        lowest = std::min({lowest, system.body(0).centre[1], system.body(1).centre[1]});
      }
    std::size_t m = 0;
    for (unsigned int b = 2; b < 7; ++b)
      {
        EXPECT_EQ(system.body(b).velocity[0], 0.);
        EXPECT_EQ(system.body(b).velocity[1], 0.);
        EXPECT_EQ(system.body(b).angular_velocity[2], 0.);
        for (const unsigned int i : system.body(b).members)
          for (unsigned int d = 0; d < 2; ++d)
            EXPECT_EQ(system.position[2 * i + d], base_members[m++]);
      }
    // never into the base
    EXPECT_GT(lowest, resting - 0.01) << "lubrication " << lubrication;
    for (unsigned int b = 0; b < 2; ++b)
      {
        const auto &body = system.body(b);
        std::cout << "lubrication " << lubrication << ", disk " << b << ": centre "
                  << body.centre[0] << ", " << body.centre[1] << ", velocity " << body.velocity[0]
                  << ", " << body.velocity[1] << std::endl;
        if (!lubrication) // at rest in the dip
          {
            EXPECT_NEAR(body.centre[1], resting, 0.01);
            EXPECT_NEAR(body.centre[0], 6. + 12. * b, 0.01);
            EXPECT_LT(std::hypot(body.velocity[0], body.velocity[1]), 1e-3);
          }
      }
  };
  run(false, 12000);
  // the lubrication with the frozen disks (obstacles of infinite mass) on
  // the way down: the base stays at rest
  run(true, 3000);
}

// Frictional contacts between suspended bodies (model.md 7): two sheared
// disks that meet. Without contacts (and without lubrication) the fluid
// alone does not keep them apart (measured: a gap of -0.375, 5 % of a
// diameter). With contacts they touch, and the deepest overlap is that of
// a damped linear impact at the measured speed of approach, (v / omega)
// exp(-zeta / sqrt(1 - zeta^2) atan(sqrt(1 - zeta^2) / zeta)): measured
// 9.48e-4 d against 9.33e-4 at k_n = 2e4, 4.95e-4 against 4.96e-4 at 8e4
// (11 and 22 steps per contact). The budget of 10 % is the fluid's force
// during the contact and the step; halving the contact force once made
// both 45 to 51 % too deep. A checkpoint taken in contact continues bit
// for bit (the spring's history is in it). A contact far too soft for its
// load (k_n = 0.01 at gamma_dot = 2) is stopped when the overlap passes a
// tenth of the diameter, naming both bodies; one far too stiff for the
// step (k_n = 1e11) throws the bodies apart and is stopped by the speed
// check before any value overflows.
TEST(SuspensionContacts, ShearedDisksTouchWithoutInterpenetrating)
{
  SdpdSystem<2> without(sheared_disks(false));
  without.initialize_lattice();
  const auto free = collide(without, 3000);
  EXPECT_LT(free[0], -0.2) << "the fluid alone kept the disks apart: the test shows nothing";

  SdpdSystem<2> with(sheared_disks(true));
  with.initialize_lattice();
  const auto touching = collide(with, 3000);
  EXPECT_GT(touching[2], 50.) << "steps in contact";
  EXPECT_GT(touching[1], 0.);
  EXPECT_LT(touching[1], 2e-3);
  EXPECT_GT(touching[0], -2e-3 * 8.);
  SdpdSystem<2> stiffer(sheared_disks(true, 8e4));
  stiffer.initialize_lattice();
  const auto stiff_touching = collide(stiffer, 3000);
  // the deepest overlap of a damped linear impact at speed v: (v / omega)
  // exp(-zeta / sqrt(1 - zeta^2) atan(sqrt(1 - zeta^2) / zeta)), omega =
  // sqrt(k_n / m_eff), zeta = gamma_n / (2 omega); the ratio of two
  // stiffnesses does not depend on v (the same approach before contact)
  auto peak = [&](const double stiffness) {
    const double m_eff = 0.5 * with.body(0).mass, omega = std::sqrt(stiffness / m_eff);
    const double zeta = 5. / (2. * omega), root = std::sqrt(1. - zeta * zeta);
    return std::exp(-zeta / root * std::atan(root / zeta)) / omega;
  };
  const double ratio = touching[1] / stiff_touching[1], predicted = peak(2e4) / peak(8e4);
  EXPECT_NEAR(ratio, predicted, 0.1 * predicted) << touching[1] << " and " << stiff_touching[1];
  std::cout << "deepest overlap / d: " << touching[1] << " at k_n = 2e4, " << stiff_touching[1]
            << " at 8e4 (ratio " << ratio << ", impact " << predicted << "); approach speed "
            << touching[3] << "; without contacts the gap reaches " << free[0] << std::endl;
  // and each against the impact at the measured speed of approach
  EXPECT_GT(touching[3], 0.);
  for (const auto &[run, stiffness] : {std::pair{touching, 2e4}, std::pair{stiff_touching, 8e4}})
    {
      const double deepest = run[3] * peak(stiffness) / 8.; // over the diameter
      EXPECT_NEAR(run[1], deepest, 0.1 * deepest) << "k_n = " << stiffness;
    }

  // a checkpoint in contact
  SdpdSystem<2> first(sheared_disks(true));
  first.initialize_lattice();
  unsigned int in_contact = 0;
  for (unsigned int step = 0; step < 3000 && in_contact < 20; ++step)
    {
      first.step();
      if (first.n_contacts() > 0)
        ++in_contact;
    }
  ASSERT_EQ(in_contact, 20u);
  std::stringstream checkpoint;
  first.save(checkpoint);
  SdpdSystem<2> second(sheared_disks(true));
  second.initialize_lattice();
  second.load(checkpoint);
  for (unsigned int step = 0; step < 200; ++step)
    first.step(), second.step();
  EXPECT_EQ(first.position, second.position);
  EXPECT_EQ(first.velocity, second.velocity);
  EXPECT_EQ(first.body(0).angular_momentum, second.body(0).angular_momentum);

  // too soft for the load: the overlap check
  SdpdSettings fast = sheared_disks(true, 1e-2);
  fast.shear_rate   = 2.;
  SdpdSystem<2> soft(fast);
  soft.initialize_lattice();
  std::string caught;
  for (unsigned int step = 0; step < 3000 && caught.empty(); ++step)
    {
      soft.step();
      caught = soft.instability();
    }
  EXPECT_NE(caught.find("rigid bodies 0 and 1"), std::string::npos) << caught;
  EXPECT_NE(caught.find("contact/normal stiffness"), std::string::npos) << caught;

  // too stiff for the step: the speed check
  SdpdSystem<2> stiffest(sheared_disks(true, 1e11));
  stiffest.initialize_lattice();
  caught.clear();
  for (unsigned int step = 0; step < 3000 && caught.empty(); ++step)
    {
      stiffest.step();
      caught = stiffest.instability();
    }
  EXPECT_NE(caught.find("kernel cut-offs per step"), std::string::npos) << caught;
  for (const double v : stiffest.velocity)
    ASSERT_TRUE(std::isfinite(v));
}

// The particle pressure of a sheared dense suspension (the isotropic part of
// the stress the forces between bodies carry, contacts and lubrication) and
// what it gives in Boyer et al.'s variables: the viscous number J = eta_f
// gamma_dot / Pi and the macroscopic friction mu = tau / Pi. The 3D spheres
// of prm/sdpd_suspension_frictional.prm (radius 3, frictional contacts,
// lubrication), 1000 steps (strain 2, sampled from strain 0.4), at phi =
// 0.3 and 0.4: the forces between bodies push them apart (Pi > 0: a
// pressure of the wrong sign gives no J and the test fails), J and mu are
// those of the run's own Pi, eta_r and rate, and the denser state is the
// more confined one, with the larger Pi and the smaller J (as phi(J) =
// phi_c / (1 + J^(1/2)) of model.md 3b orders them). Measured: Pi = 0.23
// +- 0.08 and 1.68 +- 0.23, J = 2.2 and 0.30, mu = 5.5 and 1.79. (The 2D
// disks of the calibration scene give Pi = -0.06 +- 0.02 to 0.10 +- 0.11 at
// area fractions 0.3 to 0.45, far below their jamming: no J there.)
TEST(SuspensionContacts, ParticlePressureGivesTheViscousNumberAndTheFriction)
{
  std::array<Summary, 2> runs;
  for (unsigned int k = 0; k < 2; ++k)
    {
      int code = -1;
      runs[k]  = run_particles("prm/sdpd_suspension_frictional.prm",
                              "suspension_particle_pressure_" + std::to_string(k),
                              {{"particles/rigid body fraction", k == 0 ? "0.3" : "0.4"},
                                {"particles/threads", "1"},
                                {"time stepping/steps", "1000"},
                                {"sampling/start", "200"}},
                              &code);
      ASSERT_EQ(code, 0);
      const Summary &s     = runs[k];
      const double   eta_f = 5., rate = 0.1; // the fluid and rate of the scene
      const double   pressure = s.measure("particle_pressure");
      EXPECT_GT(pressure, 0.);
      EXPECT_GT(s.measure("particle_pressure_block_error"), 0.);
      EXPECT_LT(s.measure("particle_pressure_block_error"), 0.5 * pressure);
      EXPECT_NEAR(s.measure("viscous_number"), eta_f * rate / pressure, 1e-12);
      EXPECT_NEAR(s.measure("macroscopic_friction"),
                  s.measure("shear_viscosity_ratio") * eta_f * rate / pressure,
                  1e-12);
      EXPECT_GT(s.measure("macroscopic_friction_block_error"), 0.);
    }
  EXPECT_GT(runs[1].measure("particle_pressure"),
            runs[0].measure("particle_pressure") +
              2. * (runs[0].measure("particle_pressure_block_error") +
                    runs[1].measure("particle_pressure_block_error")));
  EXPECT_LT(runs[1].measure("viscous_number"), runs[0].measure("viscous_number"));
}

namespace
{
  // one disk of radius 3 at the middle of a 2D box 20 x 20 of fluid at rest
  // (no noise) between permeable planes at Pi = 0.5 that start @p gap apart
  SdpdSettings one_disk_between_planes(const double gap)
  {
    SdpdSettings s;
    s.box_lengths                  = {{20., 20., 0.}};
    s.temperature                  = 0.;
    s.viscosity                    = 1.;
    s.time_step                    = 0.01;
    s.central_viscous_force        = true;
    s.bodies                       = {{{10., 10., 0., 3.}}};
    s.body_contacts                = true;
    s.contact_law.normal_stiffness = 1e3;
    s.contact_law.normal_damping   = 5.;
    PermeablePlanes &planes        = s.permeable_planes;
    planes.enabled                 = true;
    planes.pressure                = 0.5;
    planes.barostat_rate           = 0.02; // rate t_a gap / (2 delta) = 0.3: stable
    planes.averaging_time          = 0.05;
    planes.initial_gap             = gap;
    return s;
  }

  // @p steps steps of @p system, none of which may be unstable
  void run_stable(SdpdSystem<2> &system, const unsigned int steps)
  {
    for (unsigned int step = 1; step <= steps; ++step)
      {
        system.step();
        ASSERT_TRUE(system.instability().empty())
          << "step " << step << ": " << system.instability();
      }
  }
} // namespace

// Shear at imposed particle pressure (doc/sdpd.md, "Imposed particle
// pressure"): one disk between the permeable planes, in a fluid at rest
// without noise, is squeezed until each plane pushes it with Pi L_x. The
// contact law's spring then overlaps each plane by delta = Pi L_x / k_n, so
// the gap comes to 2 (a - delta) (the fluid passes the planes and, at rest
// and symmetric about the disk, adds no force). Measured: the gap to 1e-9
// of delta, the pressure to 1e-9 relative. The planes' pressure taken over
// one plane's area instead of two (tried once) halves delta (gap 5.99
// against 5.98) and fails it; a barostat moving the wrong way (tried once)
// opens the planes away from the disk (pressure 0) and fails it too.
TEST(ParticlePressure, PlanesSqueezeOneDiskToTheBalanceOfTheContactLaw)
{
  const SdpdSettings     s      = one_disk_between_planes(8.);
  const PermeablePlanes &planes = s.permeable_planes;
  SdpdSystem<2>          system(s);
  system.initialize_lattice();
  run_stable(system, 3000);
  const double delta = planes.pressure * s.box_lengths[0] / s.contact_law.normal_stiffness;
  EXPECT_NEAR(system.plane_pressure(), planes.pressure, 1e-9 * planes.pressure);
  EXPECT_NEAR(system.plane_gap(), 2. * (3. - delta), 1e-9 * delta);
  EXPECT_NEAR(system.body(0).centre[1], 10., 1e-9);
}

// Rough planes: one disk (radius 3) between two rows of frozen disks
// (radius 2.5, four in a box 20 wide: spacing 5), at rest, at the centre of
// a hole of both rows, without friction. Each row touches it at two disks
// 2.5 to either side, along lines at cos(alpha) = h / D from the vertical
// (D = a + r - delta the centres' distance, h its vertical part), so the
// barostat comes to rest where 2 k_n delta h / D = Pi L_x and gap = 2 h:
// solved here by Newton (delta = 5.61e-3, 2 h = 9.785). Flat planes in its
// place (roughness radius 0, tried once) give their 2 (a - Pi L_x/k_n) =
// 5.98 and fail it.
TEST(ParticlePressure, RoughPlanesHoldOneDiskInTheirHoles)
{
  SdpdSettings s                      = one_disk_between_planes(12.);
  s.contact_law.friction              = 0.;
  s.permeable_planes.roughness_radius = 2.5;
  const PermeablePlanes &planes       = s.permeable_planes;
  SdpdSystem<2>          system(s);
  system.initialize_lattice();
  run_stable(system, 4000);
  // 2 k_n delta sqrt(D^2 - 2.5^2) / D = Pi L_x with D = 5.5 - delta
  const double load = planes.pressure * s.box_lengths[0], k_n = s.contact_law.normal_stiffness;
  double       delta = load / (2. * k_n);
  for (unsigned int it = 0; it < 50; ++it)
    {
      const double D = 5.5 - delta, h = std::sqrt(D * D - 6.25);
      const double residual = 2. * k_n * delta * h / D - load;
      // d/d delta of delta h / D, with dD/d delta = -1
      const double slope = 2. * k_n * (h / D - delta * (D / h - h / D) / D);
      delta -= residual / slope;
    }
  const double D = 5.5 - delta, h = std::sqrt(D * D - 6.25);
  EXPECT_NEAR(system.plane_pressure(), planes.pressure, 1e-9 * planes.pressure);
  EXPECT_NEAR(system.plane_gap(), 2. * h, 1e-8 * delta);
  EXPECT_NEAR(system.body(0).centre[1], 10., 1e-9);
  EXPECT_NEAR(system.body(0).centre[0], 10., 1e-9);
  EXPECT_EQ(system.rough_plane_shift(0), 0.); // no shear: the spheres stay
}

// The dense suspension of prm/sdpd_suspension_pressure.prm (3D spheres,
// lubrication and friction) sheared at two imposed particle pressures a
// factor 4 apart (short runs). The barostat holds each (within 5 % and 3
// block errors); the layer shears more slowly than the box (it is more
// viscous than the fluid outside it); the larger pressure packs the core
// denser and gives the smaller viscous number J and the smaller friction
// mu (the order of Boyer et al.'s phi(J) and mu(J)). Measured (1200 steps,
// samples from 400, box 32 high): Pi = 0.597 +- 0.005 and 2.394 +- 0.021;
// J = 0.315 and 0.071, mu = 2.72 and 0.94, core fractions 0.497 +- 0.002
// and 0.511 +- 0.001 (doc/sdpd.md has the full runs). A barostat moving the
// wrong way (tried once) opens the layer until it fills its box: the first
// run stops with exit 3 and this fails.
TEST(ParticlePressure, SuspensionAtImposedParticlePressure)
{
  std::array<Summary, 2> runs;
  const double           pressures[2] = {0.6, 2.4};
  for (unsigned int k = 0; k < 2; ++k)
    {
      int code = -1;
      runs[k]  = run_particles("prm/sdpd_suspension_pressure.prm",
                              "suspension_pressure_" + std::to_string(k),
                              {{"particle pressure/pressure", k == 0 ? "0.6" : "2.4"},
                                {"particles/box", "18, 32, 18"}, // room for the dilute layer
                                {"particles/threads", "1"},
                                {"time stepping/steps", "1200"},
                                {"sampling/start", "400"}},
                              &code);
      ASSERT_EQ(code, 0);
      const Summary &r        = runs[k];
      const double   pressure = r.measure("plane_pressure"),
                   error      = r.measure("plane_pressure_block_error");
      EXPECT_GT(error, 0.);
      EXPECT_NEAR(pressure, pressures[k], std::max(3. * error, 0.05 * pressures[k]));
      EXPECT_LT(std::abs(pressure - pressures[k]), 0.05 * pressures[k]);
      const double rate = r.measure("core_shear_rate");
      EXPECT_GT(rate, 0.);
      EXPECT_LT(rate, 0.3); // the box's
      EXPECT_GT(r.measure("layer_viscosity_ratio"), 1.);
      EXPECT_NEAR(r.measure("viscous_number"), 5. * rate / pressure, 1e-10 * 5. * rate / pressure);
      EXPECT_GT(r.measure("layer_solid_fraction"), 0.);
      EXPECT_LT(r.measure("layer_solid_fraction"), r.measure("core_solid_fraction"));
    }
  auto apart = [&](const std::string &name) {
    return runs[1].measure(name) - runs[0].measure(name) >
           2. * (runs[0].measure(name + "_block_error") + runs[1].measure(name + "_block_error"));
  };
  EXPECT_TRUE(apart("core_solid_fraction"));
  EXPECT_LT(runs[1].measure("viscous_number"), runs[0].measure("viscous_number"));
  EXPECT_LT(runs[1].measure("macroscopic_friction"), runs[0].measure("macroscopic_friction"));
  // a pressure far too low to hold the layer together in its box (the
  // scene in 2D, disks at 0.5 of a layer 24 high in a box 34 high): it
  // dilates until the planes come within a kernel cut-off of the box
  // height, and the run stops there with exit 3 and says so (measured: at
  // step 1226, the planes 31.5 apart). The dilute layer of a larger box
  // finds a gap where its rare collisions with the planes give that
  // pressure: at Pi = 0.01 the 3D scene's layer was 20.5 high and still
  // opening after 1200 steps.
  int           code   = -1;
  const Summary failed = run_particles("prm/sdpd_suspension_pressure.prm",
                                       "suspension_pressure_too_low",
                                       {{"dimension", "2"},
                                        {"particles/box", "36, 34"},
                                        {"particles/rigid body fraction", "0.5"},
                                        {"particle pressure/layer height", "24"},
                                        {"particle pressure/pressure", "1e-4"},
                                        {"particle pressure/barostat rate", "0.05"},
                                        {"contact/normal stiffness", "2e3"},
                                        {"particles/threads", "1"},
                                        {"time stepping/steps", "4000"},
                                        {"sampling/start", "1000"}},
                                       &code);
  EXPECT_EQ(code, 3);
  EXPECT_NE(failed.text("message").find("the layer could not be held"), std::string::npos)
    << failed.text("message");
}

// The rough planes of prm/sdpd_suspension_pressure_rough.prm (frozen
// spheres of the bodies' radius that push, lubricate and hold the fluid)
// drive the layer's core near the imposed shear rate 0.1, where the flat
// planes let it slip to a third of it (0.032 to 0.036 in the flat scene's
// full runs at every Pi). A short run (1200 steps, samples from 400;
// measured: Pi 1.244 +- 0.041, core 0.0678 +- 0.0036, 0.0748 in the full
// run): Pi held within 5 %, and the core shearing faster than 0.05 by two
// block errors. Without the lubrication on the frozen spheres (tried once)
// the core shears at 0.0464 +- 0.0026 and this fails.
TEST(ParticlePressure, RoughPlanesDriveTheCoreNearTheImposedRate)
{
  int           code = -1;
  const Summary r    = run_particles(
    "prm/sdpd_suspension_pressure_rough.prm",
    "suspension_pressure_rough",
    {{"particles/threads", "1"}, {"time stepping/steps", "1200"}, {"sampling/start", "400"}},
    &code);
  ASSERT_EQ(code, 0);
  const double pressure = r.measure("plane_pressure");
  EXPECT_LT(std::abs(pressure - 1.2), 0.05 * 1.2);
  const double rate  = r.measure("core_shear_rate"),
               error = r.measure("core_shear_rate_block_error");
  EXPECT_GT(error, 0.);
  EXPECT_GT(rate - 2. * error, 0.05) << rate << " +- " << error;
  EXPECT_LT(rate, 0.1 + 2. * error); // not faster than the planes' own
  EXPECT_LT(r.measure("largest_overlap_over_run"), 0.1);
}
