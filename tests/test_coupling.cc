// The homogenization interface's coarse-graining (model.md 6) against
// exact answers: the kernel and its line integral, the mass and momentum
// of a random state integrated over the box, a lattice's density, a
// sheared lattice across the Lees-Edwards boundary, and a packing of
// grains at rest under gravity, whose coarse-grained normal stress is the
// weight of the grains above.
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>

#include <micropolar/coupling/coarse_graining.h>
#include <micropolar/coupling/field_average.h>
#include <micropolar/coupling/mesh_points.h>
#include <micropolar/coupling/particle_snapshots.h>
#include <micropolar/particles/grains.h>
#include <micropolar/particles/sdpd.h>

#include <gtest/gtest.h>

#include "sheared_disks.h"

#include <cmath>
#include <iostream>
#include <random>

using namespace micropolar;
using namespace micropolar::coupling;
using dealii::Point;
using dealii::Tensor;

namespace
{
  /// A uniform grid of n[0] x n[1] (x n[2]) points over the box, cell centred.
  template <int dim>
  std::vector<Point<dim>> grid(const std::array<double, dim>   &box,
                               const std::array<unsigned, dim> &n)
  {
    std::vector<Point<dim>>   points;
    std::array<unsigned, dim> k{};
    while (true)
      {
        Point<dim> p;
        for (unsigned int d = 0; d < dim; ++d)
          p[d] = (k[d] + 0.5) * box[d] / n[d];
        points.push_back(p);
        unsigned int d = 0;
        while (d < dim && ++k[d] == n[d])
          k[d++] = 0;
        if (d == dim)
          break;
      }
    return points;
  }

  /// Random particles in a periodic box: positions, velocities, masses.
  template <int dim>
  ParticleSnapshot<dim> random_state(const unsigned int n, const std::array<double, dim> &box)
  {
    std::mt19937_64                  random(5);
    std::uniform_real_distribution<> unit(0., 1.);
    ParticleSnapshot<dim>            s;
    s.box = box;
    s.periodic.fill(true);
    for (unsigned int i = 0; i < n; ++i)
      {
        Point<dim>     x;
        Tensor<1, dim> v;
        for (unsigned int d = 0; d < dim; ++d)
          x[d] = box[d] * unit(random), v[d] = 2. * unit(random) - 1.;
        s.position.push_back(x);
        s.velocity.push_back(v);
        s.mass.push_back(0.5 + unit(random));
      }
    return s;
  }

  /// The relative errors of the box integrals of density and momentum on an n-point grid per
  /// length.
  template <int dim>
  std::array<double, 2>
  integral_errors(const ParticleSnapshot<dim> &s, const double width, const unsigned n)
  {
    std::array<unsigned, dim> count;
    double                    cell = 1.;
    for (unsigned int d = 0; d < dim; ++d)
      count[d] = std::lround(n * s.box[d]), cell *= s.box[d] / count[d];
    const auto     points = grid<dim>(s.box, count);
    const auto     fields = CoarseGraining<dim>(width).evaluate(s, points);
    double         mass = 0., exact_mass = 0.;
    Tensor<1, dim> momentum, exact_momentum;
    for (const auto &f : fields)
      mass += f.density * cell, momentum += f.momentum * cell;
    for (std::size_t i = 0; i < s.mass.size(); ++i)
      exact_mass += s.mass[i], exact_momentum += s.mass[i] * s.velocity[i];
    return {{std::abs(mass / exact_mass - 1.),
             (momentum - exact_momentum).norm() / exact_momentum.norm()}};
  }
} // namespace

// Lucy's kernel integrates to one (radial midpoint rule, 1e5 intervals:
// error 1e-10); the line kernel of a segment equals the midpoint rule of
// int_0^1 phi(|a - s r|) ds with 1e5 points to 1e-8 relative, for segments
// inside, across and outside the support, and reduces to the kernel for a
// zero-length segment.
TEST(CoarseGraining, KernelAndLineKernel)
{
  for (const double w : {0.7, 2.})
    {
      const CoarseGraining<2> k2(w);
      const CoarseGraining<3> k3(w);
      const unsigned int      n  = 100000;
      double                  i2 = 0., i3 = 0.;
      for (unsigned int k = 0; k < n; ++k)
        {
          const double r = (k + 0.5) * w / n;
          i2 += k2.kernel(r) * 2. * M_PI * r * w / n;
          i3 += k3.kernel(r) * 4. * M_PI * r * r * w / n;
        }
      EXPECT_NEAR(i2, 1., 1e-9);
      EXPECT_NEAR(i3, 1., 1e-9);
      std::mt19937_64                  random(3);
      std::uniform_real_distribution<> unit(-1., 1.);
      for (unsigned int trial = 0; trial < 50; ++trial)
        {
          Tensor<1, 3> a, r;
          for (unsigned int d = 0; d < 3; ++d)
            a[d] = 1.5 * w * unit(random), r[d] = 2. * w * unit(random);
          const unsigned int m         = 1000000;
          double             reference = 0.;
          for (unsigned int k = 0; k < m; ++k)
            reference += k3.kernel((a - (k + 0.5) / m * r).norm()) / m;
          EXPECT_NEAR(k3.line_kernel(a, r), reference, 1e-12 * k3.kernel(0.) + 1e-12 * reference);
        }
      Tensor<1, 2> a;
      a[0] = 0.3 * w;
      EXPECT_DOUBLE_EQ(k2.line_kernel(a, Tensor<1, 2>()), k2.kernel(0.3 * w));
    }
}

// The density and momentum of 300 random particles (2D) and 400 (3D)
// integrate over the periodic box to the total mass and momentum: the
// integral of each particle's kernel is one, so what is left is the grid's
// quadrature error, which falls at the fourth order of the spacing (the
// kernel's third derivative jumps at r = 0 and r = w). Bound at 8 points
// per length (w = 1): 1e-4; at 16, a sixth of that. Measured below.
TEST(CoarseGraining, MassAndMomentumIntegrateOverTheBox)
{
  const auto s2      = random_state<2>(300, {{10., 8.}});
  const auto s3      = random_state<3>(400, {{6., 5., 4.}});
  const auto coarse2 = integral_errors(s2, 1., 8), fine2 = integral_errors(s2, 1., 16);
  const auto coarse3 = integral_errors(s3, 1., 8), fine3 = integral_errors(s3, 1., 16);
  std::cout << "2D: mass " << coarse2[0] << " -> " << fine2[0] << ", momentum " << coarse2[1]
            << " -> " << fine2[1] << "; 3D: mass " << coarse3[0] << " -> " << fine3[0]
            << ", momentum " << coarse3[1] << " -> " << fine3[1] << std::endl;
  for (const auto &[coarse, fine] : {std::pair{coarse2, fine2}, std::pair{coarse3, fine3}})
    for (unsigned int k = 0; k < 2; ++k)
      {
        EXPECT_LT(coarse[k], 1e-4);
        EXPECT_LT(fine[k], coarse[k] / 6.);
      }
}

namespace
{
  /// A square (2D) lattice of spacing 1 and unit masses in an n x n
  /// periodic box, moving with v_x = rate (y - n/2), sheared by
  /// Lees-Edwards images at the given offset.
  ParticleSnapshot<2> sheared_lattice(const unsigned int n, const double rate, const double offset)
  {
    ParticleSnapshot<2> s;
    s.box = {{double(n), double(n)}};
    s.periodic.fill(true);
    s.shear_offset  = offset;
    s.velocity_jump = rate * n;
    for (unsigned int i = 0; i < n; ++i)
      for (unsigned int j = 0; j < n; ++j)
        {
          s.position.emplace_back(i + 0.5, j + 0.5);
          Tensor<1, 2> v;
          v[0] = rate * (j + 0.5 - 0.5 * n);
          s.velocity.push_back(v);
          s.mass.push_back(1.);
        }
    return s;
  }
} // namespace

// A lattice gives its density: m / a^2 = 1 at every point, to the lattice
// sum's error, which falls as the kernel covers more sites: bounds 2 % at
// w = 2a and 0.3 % at w = 3a (measured 1.4 % and 0.21 %), on and between
// sites. Sheared (v_x = rate (y - L/2)) with Lees-Edwards images at an
// offset that is no multiple of the spacing, the coarse-grained velocity
// is the linear profile at every point, across the sliding boundary too,
// to the same relative error of rate L (measured 8.9e-4 and 9.9e-5 of
// rate = 0.2, L = 12): without the images' velocity jump it would be off
// by rate L / 2 near y = 0 and y = L.
TEST(CoarseGraining, LatticeGivesItsDensityAndShearProfile)
{
  for (const double w : {2., 3.})
    {
      const auto s      = sheared_lattice(12, 0.2, 3.7);
      const auto points = grid<2>(s.box, {{48, 48}});
      const auto fields = CoarseGraining<2>(w).evaluate(s, points);
      double     worst = 0., worst_velocity = 0.;
      for (std::size_t p = 0; p < points.size(); ++p)
        {
          worst = std::max(worst, std::abs(fields[p].density - 1.));
          worst_velocity =
            std::max(worst_velocity, std::abs(fields[p].velocity[0] - 0.2 * (points[p][1] - 6.)));
        }
      std::cout << "w = " << w << ": density within " << worst << ", velocity within "
                << worst_velocity << std::endl;
      EXPECT_LT(worst, w == 2. ? 0.02 : 0.003);
      EXPECT_LT(worst_velocity, 0.2 * 12 * (w == 2. ? 0.02 : 0.003));
    }
}

// A packing at rest under gravity (model.md 6): 300 disks (diameters 0.9
// to 1.1 d) settled on a flat wall in a periodic box 20 d wide, the law
// of the grain scenes with a rolling friction that lets them stop.
// Static equilibrium makes the x-averaged balance d sigma_yy / dy = rho g
// exact for the coarse-grained fields (the line-integral contact stress),
// so sigma_yy(y) = -g int_y^top rho dy' at every height more than w + 1.1
// d above the wall (the wall's forces are external), for w = 0.5 d, 1 d
// and 2 d. Bound 1e-3 of the weight at the base: the budget is the
// packing's residual vibration (kinetic energy 2e-9 m g d per grain, but
// the contact springs' accelerations omega v are a few 1e-2 g) and the
// quadrature of the weight above (rows 0.02 d apart); measured 2.2e-4 to
// 2.3e-4. The contact stress with the line integral's direction reversed
// (a bug found so) was off by 0.16 to 0.27 of the weight, each contact
// counted twice by 0.84 to 0.91. The bulk density (4 to 10 d
// above the wall) does not depend on w over this plateau: within 2 %
// (measured 0.798 to 0.800).
TEST(CoarseGraining, PackingAtRestIsLithostatic)
{
  particles::GrainSettings settings;
  settings.box_lengths          = {{20., 40., 1.}};
  settings.periodic_y           = false;
  settings.bottom_wall          = true;
  settings.gravity              = {{0., -1., 0.}};
  settings.grain_density        = 4. / M_PI;
  settings.law.rolling_friction = 0.2;
  particles::GranularSystem<2>     system(settings);
  std::mt19937_64                  random(11);
  std::uniform_real_distribution<> unit(0., 1.);
  // on a loose lattice, 1.2 apart, with random diameters
  for (unsigned int k = 0; k < 300; ++k)
    system.add_grain({{(k % 16 + 0.5) * 1.25, 0.6 + (k / 16) * 1.2}},
                     0.5 * (0.9 + 0.2 * unit(random)));
  system.initialize();
  double kinetic = 1.;
  while (system.time() < 60. && (system.time() < 10. || kinetic > 1e-10))
    {
      for (unsigned int k = 0; k < 1000; ++k)
        system.step();
      ASSERT_TRUE(system.instability().empty()) << system.instability();
      kinetic = system.kinetic_energy() / 300.;
    }
  std::cout << "settled at t = " << system.time() << ", kinetic energy per grain " << kinetic
            << std::endl;
  const auto snapshot = snapshot_of(system);
  double     weight = 0., top = 0.;
  for (unsigned int i = 0; i < system.n_grains(); ++i)
    weight += system.mass[i] / 20., top = std::max(top, system.position[2 * i + 1] + 0.55);
  std::vector<double> bulk_densities;
  for (const double w : {0.5, 1., 2.})
    {
      // a grid of nx x ny points, 16 per w across, rows 0.02 d apart from
      // y = 0 to where the kernels of the top grains end
      const unsigned int    nx = std::lround(16 * 20. / w), ny = std::lround((top + w) / 0.02) + 1;
      std::vector<Point<2>> points;
      for (unsigned int j = 0; j < ny; ++j)
        for (unsigned int i = 0; i < nx; ++i)
          points.emplace_back((i + 0.5) * 20. / nx, (j + 0.5) * 0.02);
      const auto          fields = CoarseGraining<2>(w).evaluate(snapshot, points);
      std::vector<double> density(ny, 0.), stress(ny, 0.);
      for (unsigned int j = 0; j < ny; ++j)
        for (unsigned int i = 0; i < nx; ++i)
          {
            density[j] += fields[j * nx + i].density / nx;
            stress[j] += fields[j * nx + i].stress()[1][1] / nx;
          }
      // the weight above each row: the midpoint rule from the top down
      std::vector<double> above(ny, 0.);
      for (int j = ny - 2; j >= 0; --j)
        above[j] = above[j + 1] + 0.5 * (density[j] + density[j + 1]) * 0.02;
      double worst = 0.;
      for (unsigned int j = 0; j < ny; ++j)
        if ((j + 0.5) * 0.02 > w + 1.1)
          worst = std::max(worst, std::abs(stress[j] + above[j]) / weight);
      double       bulk = 0.;
      unsigned int rows = 0;
      for (unsigned int j = 0; j < ny; ++j)
        if ((j + 0.5) * 0.02 > 4. && (j + 0.5) * 0.02 < 10.)
          bulk += density[j], ++rows;
      bulk /= rows;
      std::cout << "w = " << w << ": sigma_yy + weight above within " << worst
                << " of the base's weight; bulk density " << bulk << std::endl;
      EXPECT_LT(worst, 1e-3) << "w = " << w;
      bulk_densities.push_back(bulk);
    }
  for (const double rho : bulk_densities)
    EXPECT_NEAR(rho / bulk_densities[1], 1., 0.02);
}

// The coarse-grained contact stress integrates over the box to the
// system's contact virial -(1/V) sum f_ij (x) r_ij exactly (each contact's
// psi integrates to one), its antisymmetric part included (the grain
// system's stress() is the transpose, -(1/V) sum r (x) f): 144 disks of a
// periodic box in Lees-Edwards shear (gamma_dot = 0.5, solid fraction
// 0.68, a contact across the sliding boundary included), at w = 1 d on a
// grid of 16 points per d. Bound 1e-4 of the largest component: the grid
// quadrature of each kernel, as for the mass (4th order); measured 5.8e-9
// (6 contacts, one across the boundary). Binning that contact's middle
// without the Lees-Edwards shift (a bug this test found) missed part of
// its kernel: off by 0.22.
TEST(CoarseGraining, ShearedContactStressIntegratesToTheVirial)
{
  particles::GrainSettings settings;
  settings.box_lengths   = {{12., 12., 1.}};
  settings.shear_rate    = 0.5;
  settings.grain_density = 4. / M_PI;
  particles::GranularSystem<2>     system(settings);
  std::mt19937_64                  random(2);
  std::uniform_real_distribution<> unit(-1., 1.);
  for (unsigned int k = 0; k < 144; ++k)
    {
      const double y = (k / 12 + 0.5) * 1.;
      system.add_grain({{(k % 12 + 0.5) + 0.02 * unit(random), y}},
                       0.5 * (0.93 + 0.03 * unit(random)),
                       {{0.5 * (y - 6.) + 0.3 * unit(random), 0.3 * unit(random)}});
    }
  system.initialize();
  unsigned int crossing = 0;
  for (unsigned int step = 0;
       step < 40000 && (step < 20000 || crossing == 0 || system.n_contacts() < 6);
       ++step)
    {
      system.step();
      crossing = 0;
      system.for_each_contact(
        [&](
          unsigned int i, unsigned int j, const particles::Vector3 &, const particles::Vector3 &) {
          if (std::abs(system.position[2 * i + 1] - system.position[2 * j + 1]) > 6.)
            ++crossing;
        });
    }
  ASSERT_TRUE(system.instability().empty());
  EXPECT_GT(system.n_contacts(), 5u);
  EXPECT_GT(crossing, 0u) << "no contact across the sliding boundary";
  const auto   snapshot = snapshot_of(system);
  const auto   points   = grid<2>(snapshot.box, {{224, 224}});
  const auto   fields   = CoarseGraining<2>(1.).evaluate(snapshot, points);
  Tensor<2, 2> integral;
  for (const auto &f : fields)
    integral += f.contact_stress / double(points.size()); // the box average
  const auto total = system.stress(), kinetic = system.stress(true);
  double     largest = 0., worst = 0.;
  for (unsigned int a = 0; a < 2; ++a)
    for (unsigned int b = 0; b < 2; ++b)
      largest = std::max(largest, std::abs(total[a][b] - kinetic[a][b]));
  for (unsigned int a = 0; a < 2; ++a)
    for (unsigned int b = 0; b < 2; ++b)
      // GranularSystem::stress is -(1/V) sum r (x) f, the transpose of f (x) r
      worst = std::max(worst, std::abs(integral[b][a] - (total[a][b] - kinetic[a][b])) / largest);
  std::cout << system.n_contacts() << " contacts, " << crossing
            << " across the boundary; box average "
            << "of the contact stress within " << worst << " of the virial" << std::endl;
  EXPECT_LT(worst, 1e-4);

  // the couple stress likewise integrates to -(1/V) sum (1/2)(t_i - t_j) r_ij
  // (the frictional contacts' torques, about z in 2D)
  Tensor<1, 2> couple, couple_sum;
  for (const auto &f : fields)
    for (unsigned int b = 0; b < 2; ++b)
      couple[b] += f.couple_stress[2][b] / double(points.size());
  double largest_torque = 0.;
  system.for_each_contact_force(
    [&](unsigned int, unsigned int, const particles::Vector3 &r, const particles::ContactForce &c) {
      const double transfer = 0.5 * (c.torque_i[2] - c.torque_j[2]);
      for (unsigned int b = 0; b < 2; ++b)
        couple_sum[b] -= transfer * r[b] / (12. * 12.);
      largest_torque = std::max(largest_torque, std::abs(transfer));
    });
  EXPECT_GT(largest_torque, 0.) << "no frictional torque to carry";
  std::cout << "box average of the couple stress " << couple << " against " << couple_sum
            << std::endl;
  EXPECT_LT((couple - couple_sum).norm(), 1e-4 * couple_sum.norm());
  for (const auto &f : fields)
    for (unsigned int a = 0; a < 2; ++a)
      EXPECT_EQ(f.couple_stress[a].norm(), 0.); // in-plane torques: none in 2D
}

// The couple stress of the contact torques has, as its divergence, the
// torque the contacts transfer: div M (x) = sum (1/2)(t_i - t_j)(phi(x -
// x_i) - phi(x - x_j)) at any point, since phi(x - x_i) - phi(x - x_j) =
// -div(r_ij psi_ij). Random contacts (forces and torques) between the
// particles of a periodic box (70 in 6 x 5.5, 250 in 6 x 5.5 x 5), 2D
// (torques about z) and 3D (all three components), at 40 random points and
// w = 1.3: the central difference of
// M (step 1e-4 w) against the sum. Bound 1e-6 of the sum's scale, sum
// |t_i - t_j| / 2 phi(0): the difference's h^2 error (1e-8) and the
// derivative of the line quadrature's error (1e-8 relative per w).
// Transferring (t_i + t_j)/2 instead fails it at order one.
template <int dim>
void check_couple_stress_divergence()
{
  std::array<double, dim> box; // at least 2 w + the longest branch: one image each
  for (unsigned int d = 0; d < dim; ++d)
    box[d] = 6. - 0.5 * d; // 6 x 5.5 (x 5)
  auto                             s = random_state<dim>(dim == 2 ? 70 : 250, box);
  std::mt19937_64                  random(11);
  std::uniform_real_distribution<> unit(-1., 1.);
  for (unsigned int i = 0; i < s.position.size(); ++i)
    for (unsigned int j = i + 1; j < s.position.size(); ++j)
      {
        Tensor<1, dim> r = s.position[i] - s.position[j];
        for (unsigned int d = 0; d < dim; ++d)
          r[d] -= s.box[d] * std::round(r[d] / s.box[d]);
        if (r.norm() > 1.)
          continue;
        typename ParticleSnapshot<dim>::Contact c;
        c.i = i, c.j = j, c.branch = r;
        for (unsigned int d = 0; d < dim; ++d)
          c.force[d] = unit(random);
        for (unsigned int d = 0; d < 3; ++d)
          if (dim == 3 || d == 2)
            c.torque_i[d] = unit(random), c.torque_j[d] = unit(random);
        s.contacts.push_back(c);
      }
  ASSERT_GT(s.contacts.size(), 20u);
  const CoarseGraining<dim> cg(1.3);
  const double              h     = 1e-4 * cg.width();
  double                    scale = 0.;
  for (const auto &c : s.contacts)
    scale += 0.5 * (c.torque_i - c.torque_j).norm() * cg.kernel(0.);
  double worst = 0.;
  for (unsigned int p = 0; p < 40; ++p)
    {
      Point<dim> x;
      for (unsigned int d = 0; d < dim; ++d)
        x[d] = 0.5 * (1. + unit(random)) * s.box[d];
      std::vector<Point<dim>> points;
      for (unsigned int b = 0; b < dim; ++b)
        {
          Tensor<1, dim> step;
          step[b] = h;
          points.push_back(x + step);
          points.push_back(x - step);
        }
      const auto   fields = cg.evaluate(s, points);
      Tensor<1, 3> divergence, transferred;
      for (unsigned int a = 0; a < 3; ++a)
        for (unsigned int b = 0; b < dim; ++b)
          divergence[a] +=
            (fields[2 * b].couple_stress[a][b] - fields[2 * b + 1].couple_stress[a][b]) / (2. * h);
      const auto periodic_kernel = [&](const Point<dim> &y) {
        Tensor<1, dim> d = x - y;
        for (unsigned int k = 0; k < dim; ++k)
          d[k] -= s.box[k] * std::round(d[k] / s.box[k]);
        return cg.kernel(d.norm());
      };
      for (const auto &c : s.contacts)
        transferred += 0.5 * (c.torque_i - c.torque_j) *
                       (periodic_kernel(s.position[c.i]) - periodic_kernel(s.position[c.j]));
      worst = std::max(worst, (divergence - transferred).norm() / scale);
    }
  std::cout << dim << "D: " << s.contacts.size() << " contacts, div M against the transferred "
            << "torque within " << worst << " of the scale" << std::endl;
  EXPECT_LT(worst, 1e-6);
}

namespace
{
  /// The box average of the coarse-grained pair stress of @p part and of
  /// the density, on a grid of 10 points per kernel width 2.
  std::pair<Tensor<2, 2>, double> box_average(const particles::SdpdSystem<2> &system,
                                              const SdpdStressPart            part)
  {
    const auto   snapshot = snapshot_of(system, part);
    const auto   points   = grid<2>(snapshot.box, {{150, 150}});
    const auto   fields   = CoarseGraining<2>(2.).evaluate(snapshot, points);
    Tensor<2, 2> stress;
    double       density = 0.;
    for (const auto &f : fields)
      {
        stress += f.contact_stress / double(points.size());
        density += f.density / double(points.size());
      }
    return {stress, density};
  }
} // namespace

// The coarse-graining of an SDPD state with rigid bodies (model.md 6): the
// free fluid particles and the bodies at their centres, the pair forces in
// three parts. Each part's coarse-grained stress, averaged over the box,
// is minus its share of the pressure tensor (the transpose convention as
// for the grains): the SDPD pairs (the pressure tensor's virial less the
// lubrication and contact parts), the lubrication between the two sheared
// disks (while their gap is below the cut-off gap) and, without
// lubrication, their contact; the density averages to the total mass over
// the box. Bound 1e-4 of the largest component: the grid quadrature of the
// kernels (4th order, as for the grains); measured 1.4e-8 to 3.4e-7.
// Carrying a body's pairs at its members instead of its centre misses the
// SDPD part by 17 to 19 % of its largest component. The SDPD pairs'
// torques on each body (about its centre, the couple stress's source) sum
// to those of its particles' forces, to 1e-12 (a wrong sign on the
// partner's torque fails it).
TEST(CoarseGraining, SdpdStressPartsIntegrateToThePressureTensor)
{
  const auto check = [](const Tensor<2, 2>                         &average,
                        const std::array<std::array<double, 2>, 2> &pressure,
                        const char                                 *what) {
    double largest = 0., worst = 0.;
    for (unsigned int a = 0; a < 2; ++a)
      for (unsigned int b = 0; b < 2; ++b)
        largest = std::max(largest, std::abs(pressure[a][b]));
    ASSERT_GT(largest, 0.) << what;
    for (unsigned int a = 0; a < 2; ++a)
      for (unsigned int b = 0; b < 2; ++b)
        worst = std::max(worst, std::abs(average[b][a] + pressure[a][b]) / largest);
    std::cout << what << ": box average within " << worst << " of the pressure tensor's part"
              << std::endl;
    EXPECT_LT(worst, 1e-4) << what;
  };
  for (const bool lubrication : {true, false})
    {
      particles::SdpdSystem<2> system(
        micropolar::testing::sheared_disks(!lubrication, 2e4, lubrication));
      system.initialize_lattice();
      for (unsigned int step = 0; step < 6000; ++step)
        {
          system.step();
          ASSERT_TRUE(system.instability().empty()) << system.instability();
          if (lubrication ? system.lubrication_pair_forces().size() > 0 && step > 50
                          : system.n_contacts() > 0)
            break;
        }
      ASSERT_GT(lubrication ? system.lubrication_pair_forces().size() : system.n_contacts(), 0u);
      const auto P = system.pressure_tensor(), K = system.pressure_tensor(true);
      const auto L = system.lubrication_pressure(), C = system.contact_pressure();
      std::array<std::array<double, 2>, 2> fluid{};
      for (unsigned int a = 0; a < 2; ++a)
        for (unsigned int b = 0; b < 2; ++b)
          fluid[a][b] = P[a][b] - K[a][b] - L[a][b] - C[a][b];
      const auto [fluid_stress, density] = box_average(system, SdpdStressPart::fluid);
      check(fluid_stress, fluid, "SDPD pairs");
      // the torques of the SDPD pairs on each body (about its centre) are
      // those of its particles' forces: sum_k arm_k x f_k
      {
        const auto         snapshot = snapshot_of(system, SdpdStressPart::fluid);
        const unsigned int free     = snapshot.mass.size() - system.n_bodies();
        for (unsigned int b = 0; b < system.n_bodies(); ++b)
          {
            double torque = 0., expected = 0., scale = 0.;
            for (const auto &c : snapshot.contacts)
              torque +=
                (c.i == free + b ? c.torque_i[2] : 0.) + (c.j == free + b ? c.torque_j[2] : 0.);
            const auto &body = system.body(b);
            for (unsigned int k = 0; k < body.members.size(); ++k)
              {
                const auto         arm = body.arm(k);
                const unsigned int m   = body.members[k];
                const double t = arm[0] * system.force[2 * m + 1] - arm[1] * system.force[2 * m];
                expected += t;
                scale += std::abs(t);
              }
            EXPECT_NEAR(torque, expected, 1e-12 * scale) << "body " << b;
          }
      }
      EXPECT_NEAR(density, system.n_particles() * system.particle_mass() / 900., 1e-6);
      if (lubrication)
        check(box_average(system, SdpdStressPart::lubrication).first, L, "lubrication");
      else
        check(box_average(system, SdpdStressPart::contacts).first, C, "contacts");
      // the parts add up
      const auto                           all = box_average(system, SdpdStressPart::all).first;
      std::array<std::array<double, 2>, 2> pairs{};
      for (unsigned int a = 0; a < 2; ++a)
        for (unsigned int b = 0; b < 2; ++b)
          pairs[a][b] = P[a][b] - K[a][b];
      check(all, pairs, "all pairs");
    }
}

TEST(CoarseGraining, CoupleStressDivergenceIsTheTransferredTorque)
{
  check_couple_stress_divergence<2>();
  check_couple_stress_divergence<3>();
}

// A particle field on a continuum mesh: the density of 300 random
// particles coarse-grained at the Gauss points of a deal.II mesh of the
// periodic box (a refined rectangle, its cells distorted at random) and
// integrated with the mesh's JxW is the total mass, to the quadrature's
// error (bound 1e-4 at 40 x 32 cells of 4 x 4 points with w = 1; measured
// 3.1e-8). The mesh is where a continuum solution lives, so the field can
// be compared with it point by point.
TEST(CoarseGraining, FieldOnTheQuadraturePointsOfAMesh)
{
  const auto               s = random_state<2>(300, {{10., 8.}});
  dealii::Triangulation<2> mesh;
  dealii::GridGenerator::subdivided_hyper_rectangle(
    mesh, {40, 32}, Point<2>(0., 0.), Point<2>(10., 8.));
  dealii::GridTools::distort_random(0.2, mesh, true, 4);
  const auto where  = mesh_points(mesh, dealii::QGauss<2>(4));
  const auto fields = CoarseGraining<2>(1.).evaluate(s, where.points);
  double     mass = 0., exact = 0., volume = 0.;
  for (std::size_t q = 0; q < where.points.size(); ++q)
    mass += fields[q].density * where.weights[q], volume += where.weights[q];
  for (const double m : s.mass)
    exact += m;
  std::cout << where.points.size() << " points, mesh volume " << volume << ", mass error "
            << mass / exact - 1. << std::endl;
  EXPECT_NEAR(volume, 80., 1e-9);
  EXPECT_NEAR(mass / exact, 1., 1e-4);
}

// The averages of known samples: sample s has density s at every point and
// momentum -2 s: the mean over 12 samples is 5.5, the block means of 4
// blocks are 1, 4, 7, 10, and the standard error of the mean is their
// standard deviation over sqrt(4): sqrt(15) / 2 (a hand computation).
TEST(FieldAverage, MeansBlocksAndStandardErrorsOfKnownSamples)
{
  FieldAverage<2> average(3);
  for (unsigned int s = 0; s < 12; ++s)
    {
      std::vector<CoarseGrainedFields<2>> fields(3);
      for (auto &f : fields)
        {
          f.density              = s;
          f.momentum[0]          = -2. * s;
          f.contact_stress[0][1] = 0.5 * s;
        }
      average.add(fields);
    }
  EXPECT_EQ(average.n_samples(), 12u);
  for (unsigned int k = 0; k < 3; ++k)
    {
      EXPECT_DOUBLE_EQ(average.mean(k).density, 5.5);
      EXPECT_DOUBLE_EQ(average.mean(k).momentum[0], -11.);
      EXPECT_DOUBLE_EQ(average.block_mean(k, 2, 4).density, 7.);
      EXPECT_NEAR(average.standard_error(k, 4).density, std::sqrt(15.) / 2., 1e-12);
      EXPECT_NEAR(average.standard_error(k, 4).momentum[0], std::sqrt(15.), 1e-12);
      EXPECT_NEAR(average.standard_error(k, 4).contact_stress[0][1], std::sqrt(15.) / 4., 1e-12);
      EXPECT_EQ(average.standard_error(k, 4).momentum[1], 0.);
    }
  EXPECT_THROW(average.standard_error(0, 1), std::invalid_argument);
  EXPECT_THROW(average.add(std::vector<CoarseGrainedFields<2>>(2)), std::invalid_argument);
}

namespace
{
  /**
   * The coarse-grained momentum balance of component a of a 2D grain layer
   * across the planes y = const, rows averaged along x, from snapshots of a
   * running system: with V = j / rho, d<j_a>/dt = d<sigma_ay - rho V_a
   * V_y>/dy + <rho> g_a (the momentum flux of the coarse-grained velocity is
   * not in the kinetic stress, whose fluctuations are about V), so in each
   * block of snapshots
   *   R_b(y) = sigma_ay - rho V_a V_y - int_y^top (rho g_a - (J_a(end) -
   *   J_a(start)) / T_b) dy' = 0,
   * the block's means from FieldAverage and J_a the momentum rows at the
   * block's ends. Kept per block and row: R, R with the kinetic stress left
   * out and R with half the contact stress (what a broken stress would
   * give), and the rows' sigma_ay over the whole window.
   */
  struct MomentumBalanceRows
  {
    std::vector<std::vector<double>> residual, without_kinetic, half_contact; // [block][row]
    std::vector<double>              stress, kinetic_stress;                  // [row]
  };

  /// The settings of momentum_balance_rows: the rows y_j = (j + 1/2) dy,
  /// each of nx points across the box, the snapshots @p interval apart.
  struct BalanceSampling
  {
    unsigned int component = 0;  ///< a
    double       width     = 1.; ///< w of the kernel
    unsigned int nx = 160, ny = 64;
    double       dy     = 0.25;
    unsigned int blocks = 10, per_block = 50;
    double       interval = 0.1;
  };

  MomentumBalanceRows momentum_balance_rows(particles::GranularSystem<2> &system,
                                            const BalanceSampling        &sampling)
  {
    const unsigned int    a = sampling.component, nx = sampling.nx, ny = sampling.ny;
    const unsigned int    blocks = sampling.blocks, per_block = sampling.per_block;
    const double          length = system.box()[0], g_a = system.get_settings().gravity[a];
    const double          start = system.time();
    std::vector<Point<2>> points;
    for (unsigned int j = 0; j < ny; ++j)
      for (unsigned int i = 0; i < nx; ++i)
        points.emplace_back((i + 0.5) * length / nx, (j + 0.5) * sampling.dy);
    const CoarseGraining<2>          graining(sampling.width);
    FieldAverage<2>                  average(points.size());
    std::vector<std::vector<double>> momentum_rows; // J_a(y) at the block ends
    // the x-averaged rows of rho V_a V_y = j_a j_y / rho, summed over the
    // samples of each block
    std::vector<std::vector<double>> flux_rows(blocks, std::vector<double>(ny, 0.));
    for (unsigned int s = 0; s <= blocks * per_block; ++s)
      {
        const auto fields = graining.evaluate(snapshot_of(system), points);
        if (s % per_block == 0)
          {
            std::vector<double> J(ny, 0.);
            for (unsigned int j = 0; j < ny; ++j)
              for (unsigned int i = 0; i < nx; ++i)
                J[j] += fields[j * nx + i].momentum[a] / nx;
            momentum_rows.push_back(J);
          }
        if (s < blocks * per_block)
          {
            average.add(fields);
            for (unsigned int j = 0; j < ny; ++j)
              for (unsigned int i = 0; i < nx; ++i)
                {
                  const auto &f = fields[j * nx + i];
                  if (f.density > 0.)
                    flux_rows[s / per_block][j] +=
                      f.momentum[a] * f.momentum[1] / f.density / (nx * per_block);
                }
          }
        while (system.time() <
               start + (s + 1) * sampling.interval - 0.5 * system.get_settings().time_step)
          {
            system.step();
            if (!system.instability().empty())
              {
                ADD_FAILURE() << system.instability();
                return {};
              }
          }
      }

    MomentumBalanceRows balance;
    balance.stress.assign(ny, 0.);
    balance.kinetic_stress.assign(ny, 0.);
    for (unsigned int b = 0; b < blocks; ++b)
      {
        std::vector<double> sigma(ny, 0.), kinetic(ny, 0.), contact(ny, 0.), rho(ny, 0.);
        for (unsigned int j = 0; j < ny; ++j)
          for (unsigned int i = 0; i < nx; ++i)
            {
              const auto f = average.block_mean(j * nx + i, b, blocks);
              sigma[j] += f.stress()[a][1] / nx;
              kinetic[j] += f.kinetic_stress[a][1] / nx;
              contact[j] += f.contact_stress[a][1] / nx;
              rho[j] += f.density / nx;
            }
        const double T    = per_block * sampling.interval;
        const auto   load = [&](const unsigned int j) {
          return rho[j] * g_a - (momentum_rows[b + 1][j] - momentum_rows[b][j]) / T;
        };
        std::vector<double> residual(ny), without_kinetic(ny), half_contact(ny);
        double              integral = 0.; // from the top row down (trapezoidal)
        for (int j = ny - 1; j >= 0; --j)
          {
            if (j < int(ny) - 1)
              integral += 0.5 * (load(j) + load(j + 1)) * sampling.dy;
            residual[j]        = sigma[j] - flux_rows[b][j] - integral;
            without_kinetic[j] = residual[j] - kinetic[j];
            half_contact[j]    = residual[j] - 0.5 * contact[j];
            balance.stress[j] += sigma[j] / blocks;
            balance.kinetic_stress[j] += kinetic[j] / blocks;
          }
        balance.residual.push_back(residual);
        balance.without_kinetic.push_back(without_kinetic);
        balance.half_contact.push_back(half_contact);
      }
    return balance;
  }

  /// The mean over the blocks of row @p j of @p rows and its standard error.
  std::pair<double, double> block_statistics(const std::vector<std::vector<double>> &rows,
                                             const unsigned int                      j)
  {
    const double n    = rows.size();
    double       mean = 0., spread = 0.;
    for (const auto &block : rows)
      mean += block[j] / n;
    for (const auto &block : rows)
      spread += (block[j] - mean) * (block[j] - mean);
    return {mean, std::sqrt(spread / (n - 1.) / n)};
  }

  /// Expects the balance at every row from @p lowest up: |mean of R| below
  /// 4 standard errors plus 2e-3 of @p scale (the quadrature of the rows).
  /// Returns the rows tested and the largest |mean| / scale.
  std::pair<std::vector<unsigned int>, double> expect_balance(const MomentumBalanceRows &balance,
                                                              const BalanceSampling     &sampling,
                                                              const double               lowest,
                                                              const double               scale)
  {
    std::vector<unsigned int> tested;
    double                    worst = 0.;
    for (unsigned int j = 0; j < sampling.ny; ++j)
      {
        const double y = (j + 0.5) * sampling.dy;
        if (y < lowest)
          continue;
        tested.push_back(j);
        const auto [mean, error] = block_statistics(balance.residual, j);
        EXPECT_LT(std::abs(mean), 4. * error + 2e-3 * scale) << "y = " << y;
        worst = std::max(worst, std::abs(mean) / scale);
      }
    return {tested, worst};
  }

  /// Rows where @p broken differs from the balance by more than @p relevance, and how many of
  /// them fail the test (|mean| below 4 standard errors plus @p floor).
  std::pair<unsigned int, unsigned int> detections(const MomentumBalanceRows              &balance,
                                                   const std::vector<std::vector<double>> &broken,
                                                   const std::vector<unsigned int>        &rows,
                                                   const double relevance,
                                                   const double floor)
  {
    unsigned int relevant = 0, detected = 0;
    for (const unsigned int j : rows)
      {
        const auto [mean, error]               = block_statistics(balance.residual, j);
        const auto [broken_mean, broken_error] = block_statistics(broken, j);
        if (std::abs(broken_mean - mean) > relevance)
          {
            ++relevant;
            detected += std::abs(broken_mean) > 4. * broken_error + floor ? 1 : 0;
          }
      }
    return {relevant, detected};
  }
} // namespace

// A flowing 2D chute (428 disks, 28 of them a frozen base, at 22 deg)
// obeys the coarse-grained momentum balance along the slope
// (momentum_balance_rows, component x), averaged over the window t = 50 to
// 100 (500 snapshots, 0.1 apart, in 10 blocks). R must vanish within 4
// standard errors of its block mean (about 50 rows are tested: 4 keeps the
// chance of a false alarm among them below 1 %; the noise is the contact
// forces' intermittency between snapshots) plus 2e-3 of the base's shear
// stress (the quadrature of the rows), at every row more than w + 1.5 d
// above the base. The test has the power to see an error: with half the
// contact stress it fails at most rows of the layer. (The kinetic stress,
// 0.1 % of the total here, is below what it resolves: the elastic gas
// column below tests it.)
TEST(FieldAverage, FlowingChuteObeysTheAveragedMomentumBalance)
{
  const double             theta = 22. * M_PI / 180.;
  particles::GrainSettings settings;
  settings.box_lengths   = {{40., 60., 1.}};
  settings.periodic_y    = false;
  settings.bottom_wall   = true;
  settings.gravity       = {{std::sin(theta), -std::cos(theta), 0.}};
  settings.grain_density = 4. / M_PI; // m = 1 at d = 1
  particles::GranularSystem<2>     system(settings);
  std::mt19937_64                  random(3);
  std::uniform_real_distribution<> unit(0., 1.);
  for (unsigned int k = 0; k < 28; ++k)
    system.add_grain({{(k + 0.5) * 40. / 28., 0.5}}, 0.5, {}, {}, true);
  for (unsigned int k = 0; k < 400; ++k)
    system.add_grain({{(k % 33 + 0.5) * 40. / 33., 1.7 + (k / 33) * 1.2}},
                     0.5 * (0.9 + 0.2 * unit(random)));
  system.initialize();
  while (system.time() < 50. - 0.5 * settings.time_step)
    {
      system.step();
      ASSERT_TRUE(system.instability().empty()) << system.instability();
    }

  BalanceSampling sampling; // component x, rows from y = 0.125 to 15.875, w / 4 apart
  const auto      balance = momentum_balance_rows(system, sampling);
  ASSERT_EQ(balance.residual.size(), sampling.blocks);
  const double base_shear = balance.stress[std::lround(2.5 / sampling.dy)];
  const auto [tested, worst] =
    expect_balance(balance, sampling, 1. + sampling.width + 1.5, base_shear);
  // the same test with half the contact stress: where the layer is (the
  // weight above more than a tenth of the base's), it must fail
  const auto [rows, detected] =
    detections(balance, balance.half_contact, tested, 0.1 * base_shear, 2e-3 * base_shear);
  std::cout << "base shear stress " << base_shear << "; the balance's residual at most " << worst
            << " of it; half the contact stress detected at " << detected << " of " << rows
            << " rows" << std::endl;
  EXPECT_GT(rows, 10u);
  EXPECT_GT(detected, rows / 2);
  EXPECT_GT(base_shear, 1.);
}

// An elastic gas column: 160 frictionless disks (restitution 1) in a box
// 40 d wide (periodic along x) on a flat elastic wall under gravity g = 1
// along -y, started with about 27 m g d of kinetic energy per disk, so that
// no energy is lost and the column stays a gas (13 m g d of kinetic energy
// per disk at t = 100, a scale height T / (m g) of about 13 d): dense near
// the wall, where the contacts carry half the weight, dilute above, where
// the kinetic stress carries it. It must obey the coarse-grained momentum
// balance across the planes y = const (momentum_balance_rows, component y:
// R = sigma_yy - rho V_y V_y - int_y^top (-rho g - dJ_y/dt) dy'), averaged
// over t = 50 to 100 (2000 snapshots, 0.025 apart, a few contact times
// t_c = 0.005, in 10 blocks), w = 2 d so that the local V averages several
// disks, within 4 standard errors of the block mean plus 2e-3 of the
// weight (the quadrature of the rows), at every row from w + 1.5 d above
// the disks on the wall to y = 120 (the weight above it is e^-9 of the
// total). Its power: with the kinetic stress left out, and with half the
// contact stress, it must fail at most rows where the part left out is
// more than 5 % of the weight. (Measured: at most 3.2 % of the weight;
// 25 of 28 and 16 of 16 rows detected; the kinetic stress taken about zero
// instead of the local V, tried once, fails at 141 rows.)
TEST(FieldAverage, ElasticGasColumnCarriesItsWeightWithTheKineticStress)
{
  particles::GrainSettings settings;
  settings.box_lengths            = {{40., 200., 1.}};
  settings.periodic_y             = false;
  settings.bottom_wall            = true;
  settings.top_wall               = true; // out of reach: the lid of the box
  settings.gravity                = {{0., -1., 0.}};
  settings.grain_density          = 4. / M_PI; // m = 1 at d = 1
  settings.law.normal_damping     = 0.;
  settings.law.tangential_damping = 0.;
  settings.law.friction           = 0.;
  particles::GranularSystem<2>     system(settings);
  std::mt19937_64                  random(7);
  std::uniform_real_distribution<> unit(0., 1.);
  for (unsigned int k = 0; k < 160; ++k)
    system.add_grain({{(k % 32 + 0.5) * 40. / 32., 0.7 + (k / 32) * 1.3}},
                     0.5 * (0.9 + 0.2 * unit(random)),
                     {{9. * (2. * unit(random) - 1.), 9. * (2. * unit(random) - 1.)}});
  system.initialize();
  const double energy =
    system.kinetic_energy() + system.gravitational_energy() + system.elastic_energy();
  while (system.time() < 50. - 0.5 * settings.time_step)
    {
      system.step();
      ASSERT_TRUE(system.instability().empty()) << system.instability();
    }

  BalanceSampling sampling;
  sampling.component = 1;
  sampling.width     = 2.;
  sampling.nx        = 40;  // w / 2 apart along x
  sampling.dy        = 0.5; // w / 4
  sampling.ny        = 240; // rows from y = 0.25 to 119.75
  sampling.per_block = 200;
  sampling.interval  = 0.025;
  const auto balance = momentum_balance_rows(system, sampling);
  ASSERT_EQ(balance.residual.size(), sampling.blocks);
  const double drift =
    (system.kinetic_energy() + system.gravitational_energy() + system.elastic_energy()) / energy -
    1.;
  // the weight per unit width, 160 disks of mass pi d^2 / 4 rho_s
  double weight = 0.;
  for (unsigned int i = 0; i < system.n_grains(); ++i)
    weight += system.mass[i] / 40.;
  // from w + 1.5 d above the top of the largest disks on the wall
  const auto [tested, worst] =
    expect_balance(balance, sampling, 0.55 + sampling.width + 1.5, weight);
  const double kinetic_share_at_base =
    balance.kinetic_stress[tested.front()] / balance.stress[tested.front()];
  const auto [kinetic_rows, kinetic_detected] =
    detections(balance, balance.without_kinetic, tested, 0.05 * weight, 2e-3 * weight);
  const auto [contact_rows, contact_detected] =
    detections(balance, balance.half_contact, tested, 0.05 * weight, 2e-3 * weight);
  std::cout << "weight " << weight << "; the balance's residual at most " << worst
            << " of it; kinetic share of sigma_yy at the first tested row " << kinetic_share_at_base
            << "; without the kinetic stress detected at " << kinetic_detected << " of "
            << kinetic_rows << " rows, with half the contact stress at " << contact_detected
            << " of " << contact_rows << "; energy drift " << drift << std::endl;
  EXPECT_LT(std::abs(drift), 1e-3);
  EXPECT_GT(kinetic_rows, 20u);
  EXPECT_GT(kinetic_detected, kinetic_rows / 2);
  EXPECT_GT(contact_rows, 8u);
  EXPECT_GT(contact_detected, contact_rows / 2);
}
