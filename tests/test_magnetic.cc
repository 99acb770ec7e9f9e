// Paramagnetic bodies (doc/sdpd.md, Paramagnetic bodies): the dipole pair
// force against the formula and the energy's gradient in every
// orientation, the chain analysis, and SDPD bodies in a constant and a
// rotating field.
#include <micropolar/particles/magnetic.h>
#include <micropolar/particles/sdpd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

using namespace micropolar::particles;

namespace
{
  /// The dipole energy U = mu0 / (4 pi r^3) [m_i.m_j - 3 (m_i.e)(m_j.e)].
  double dipole_energy(const std::array<double, 3> &mi,
                       const std::array<double, 3> &mj,
                       const std::array<double, 3> &r,
                       const double                 mu0)
  {
    const double d = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    double       a = 0., b = 0., c = 0.;
    for (unsigned int k = 0; k < 3; ++k)
      a += mi[k] * mj[k], b += mi[k] * r[k] / d, c += mj[k] * r[k] / d;
    return mu0 / (4. * M_PI * d * d * d) * (a - 3. * b * c);
  }
} // namespace

// Equal moments along b at angle theta to the pair axis: the normal part is
// 3 mu0 m^2/(4 pi r^4) (1 - 3 cos^2 theta) (attraction along the field,
// repulsion across it, zero at the magic angle) and the part normal to the
// axis sin(2 theta) of it, for every theta.
TEST(DipolePairForce, EveryOrientationAgainstTheFormula)
{
  const double m = 2.5, mu0 = 1.3, r = 1.7;
  const double K = 3. * mu0 * m * m / (4. * M_PI * std::pow(r, 4));
  for (unsigned int k = 0; k <= 90; ++k)
    {
      const double                theta = k * M_PI / 180.;
      const std::array<double, 3> e{{1., 0., 0.}}, t{{0., 1., 0.}};
      const std::array<double, 3> b{{std::cos(theta), std::sin(theta), 0.}};
      const std::array<double, 3> mi{{m * b[0], m * b[1], 0.}};
      const auto                  f      = dipole_pair_force(mi, mi, {{r * e[0], 0., 0.}}, mu0);
      const double                normal = f[0] * e[0], tangential = f[1] * t[1];
      EXPECT_NEAR(normal, K * (1. - 3. * std::cos(theta) * std::cos(theta)), 1e-12 * K);
      EXPECT_NEAR(tangential, K * std::sin(2. * theta), 1e-12 * K);
      EXPECT_NEAR(f[2], 0., 1e-15);
    }
  // along the field: attraction -2K e; across: repulsion +K e
  const auto along  = dipole_pair_force({{m, 0., 0.}}, {{m, 0., 0.}}, {{r, 0., 0.}}, mu0);
  const auto across = dipole_pair_force({{0., m, 0.}}, {{0., m, 0.}}, {{r, 0., 0.}}, mu0);
  EXPECT_NEAR(along[0], -2. * K, 1e-12 * K);
  EXPECT_NEAR(across[0], K, 1e-12 * K);
  // at the magic angle arccos(1/sqrt 3) the normal part vanishes
  const double magic = std::acos(1. / std::sqrt(3.));
  const auto   f     = dipole_pair_force({{m * std::cos(magic), m * std::sin(magic), 0.}},
                                   {{m * std::cos(magic), m * std::sin(magic), 0.}},
                                   {{r, 0., 0.}},
                                   mu0);
  EXPECT_NEAR(f[0], 0., 1e-12 * K);
  EXPECT_GT(f[1], 0.9 * K);
}

// Any two moments at any separation in 3D: the force is minus the gradient
// of the dipole energy with respect to x_i (central differences), and the
// force on j is minus that on i.
TEST(DipolePairForce, IsMinusTheGradientOfTheDipoleEnergy)
{
  const double mu0  = 0.7;
  double       seed = 0.37;
  auto         next = [&]() { return seed = std::fmod(seed * 9.13 + 0.29, 1.) - 0.5; };
  for (unsigned int trial = 0; trial < 50; ++trial)
    {
      const std::array<double, 3> mi{{next(), next(), next()}}, mj{{next(), next(), next()}};
      std::array<double, 3>       r{{next() * 4., next() * 4., next() * 4.}};
      if (std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) < 0.5)
        continue;
      const auto f     = dipole_pair_force(mi, mj, r, mu0);
      const auto fj    = dipole_pair_force(mj, mi, {{-r[0], -r[1], -r[2]}}, mu0);
      double     scale = 0.;
      for (unsigned int d = 0; d < 3; ++d)
        scale = std::max(scale, std::abs(f[d]));
      for (unsigned int d = 0; d < 3; ++d)
        {
          const double h    = 1e-5;
          auto         plus = r, minus = r;
          plus[d] += h, minus[d] -= h;
          const double gradient =
            (dipole_energy(mi, mj, plus, mu0) - dipole_energy(mi, mj, minus, mu0)) / (2. * h);
          EXPECT_NEAR(f[d], -gradient, 1e-6 * scale + 1e-12) << trial << " " << d;
          EXPECT_NEAR(fj[d], -f[d], 1e-14 * scale);
        }
    }
}

// The Mason number's definition: the free-draining viscous torque on two
// touching beads turning at w, 12 pi eta a^3 w, over the largest magnetic
// torque between them, 2a x sin(2 theta) K m^2 at 45 degrees.
TEST(DipolePairForce, MasonNumberIsTheRatioOfTheTwoTorques)
{
  MagneticSettings m;
  m.field = 2.2, m.susceptibility = 0.8, m.permeability = 1.4, m.angular_frequency = 0.03;
  const double a = 1.9, eta = 3.1, moment = m.moment(a);
  const double viscous = 12. * M_PI * eta * a * a * a * m.angular_frequency;
  const double magnetic =
    2. * a * 3. * m.permeability * moment * moment / (4. * M_PI * std::pow(2. * a, 4));
  EXPECT_NEAR(m.mason_number(eta), viscous / magnetic, 1e-12 * viscous / magnetic);
}

// Bodies closer than the bond gap form one cluster (periodic images
// included); a chain's principal axis and the axis at its middle.
TEST(Chains, ClustersAndOrientation)
{
  const std::array<double, 3>        box{{40., 40., 0.}};
  std::vector<std::array<double, 3>> c;
  // a chain of four at 30 degrees starting near the x boundary, and a lone body
  const double angle = M_PI / 6.;
  for (unsigned int k = 0; k < 4; ++k)
    c.push_back(
      {{std::fmod(38. + 6.2 * k * std::cos(angle), 40.), 10. + 6.2 * k * std::sin(angle), 0.}});
  c.push_back({{20., 30., 0.}});
  const std::vector<double> radii(5, 3.);
  const auto                cluster = body_clusters(c, radii, box, 2, false, 0.5);
  EXPECT_EQ(cluster, (std::vector<unsigned int>{0, 0, 0, 0, 1}));
  const auto orientation = cluster_orientation(c, {0, 1, 2, 3}, box, 2, false);
  EXPECT_NEAR(orientation[0], angle, 1e-12);
  EXPECT_NEAR(orientation[1], angle, 1e-12);
  EXPECT_NEAR(axis_lag(angle + 0.1, orientation[0]), 0.1, 1e-12);
  EXPECT_NEAR(axis_lag(0.05, M_PI - 0.05), 0.1, 1e-12); // across the axis' wrap
  EXPECT_NEAR(axis_angle(0., M_PI - 0.2), 0.2, 1e-12);
  // a chain longer than half the box, across its boundary: still whole
  std::vector<std::array<double, 3>> long_chain;
  for (unsigned int k = 0; k < 5; ++k)
    long_chain.push_back(
      {{std::fmod(30. + 6.1 * k * std::cos(angle), 40.), 5. + 6.1 * k * std::sin(angle), 0.}});
  EXPECT_NEAR(cluster_orientation(long_chain, {0, 1, 2, 3, 4}, box, 2, false)[0], angle, 1e-12);
  // a gap of 0.6 breaks the chain at the bond gap 0.5
  EXPECT_EQ(body_clusters(c, radii, box, 2, false, 0.1)[1], 1u);
}

namespace
{
  unsigned int test_threads()
  {
    const char *threads = std::getenv("MICROPOLAR_TEST_THREADS");
    return threads ? std::max(1, std::atoi(threads)) : 2;
  }

  /// An SDPD box of disks of radius 3 in a field (no noise), contacts on.
  SdpdSettings magnetic_disks(const std::array<double, 3>              &box,
                              const std::vector<std::array<double, 4>> &bodies,
                              const double                              field,
                              const double                              omega)
  {
    SdpdSettings s;
    s.box_lengths                      = box;
    s.viscosity                        = 1.;
    s.temperature                      = 0.;
    s.time_step                        = 0.01;
    s.central_viscous_force            = true;
    s.bodies                           = bodies;
    s.body_contacts                    = true;
    s.contact_law.normal_stiffness     = 5e3;
    s.contact_law.normal_damping       = 20.;
    s.contact_law.tangential_stiffness = 2. / 7. * 5e3;
    s.contact_law.friction             = 0.;
    s.magnetic.enabled                 = true;
    s.magnetic.field                   = field;
    s.magnetic.angular_frequency       = omega;
    s.threads                          = test_threads();
    return s;
  }
} // namespace

// In a constant field along x two disks at 45 degrees to it turn towards
// the field and close up: the pair ends bonded along x.
TEST(MagneticBodies, APairTurnsIntoTheConstantFieldAndCloses)
{
  const double d = 8. / std::sqrt(2.);
  const auto   s = magnetic_disks(
    {{36., 36., 0.}},
    {{{13.5 - 0.5 * d, 13.5 - 0.5 * d, 0., 3.}}, {{13.5 + 0.5 * d, 13.5 + 0.5 * d, 0., 3.}}},
    2.68,
    0.);
  SdpdSystem<2> system(s);
  system.initialize_lattice();
  for (unsigned int n = 0; n < 3000; ++n)
    {
      system.step(false);
      ASSERT_TRUE(system.instability().empty()) << system.instability();
    }
  std::vector<std::array<double, 3>> c;
  for (unsigned int b = 0; b < 2; ++b)
    c.push_back({{system.body(b).centre[0], system.body(b).centre[1], 0.}});
  const auto   orientation = cluster_orientation(c, {0, 1}, s.box_lengths, 2, false);
  const double gap         = std::hypot(c[1][0] - c[0][0], c[1][1] - c[0][1]) - 6.;
  std::cout << "pair axis at " << orientation[0] * 180. / M_PI << " deg to the field, gap " << gap
            << std::endl;
  EXPECT_LT(axis_angle(orientation[0], 0.), 5. * M_PI / 180.);
  EXPECT_LT(gap, 0.5);
}

namespace
{
  /// A chain of four touching disks along x in a field rotating at w,
  /// run for @p steps; returns (clusters, lag of the largest, centre angle)
  /// at the end, and in @p whole the largest angle between the field and
  /// the chain at its centre while the chain was whole (every 50 steps).
  std::array<double, 3> rotating_chain(const double       field,
                                       const double       omega,
                                       const unsigned int steps,
                                       double            *whole = nullptr)
  {
    std::vector<std::array<double, 4>> chain;
    for (unsigned int k = 0; k < 4; ++k)
      chain.push_back({{8.7 + 6.2 * k, 18., 0., 3.}});
    const auto    s = magnetic_disks({{36., 36., 0.}}, chain, field, omega);
    SdpdSystem<2> system(s);
    system.initialize_lattice();
    std::vector<double> radii(4, 3.);
    auto                measure = [&]() -> std::array<double, 3> {
      std::vector<std::array<double, 3>> c;
      for (unsigned int b = 0; b < 4; ++b)
        c.push_back({{system.body(b).centre[0], system.body(b).centre[1], 0.}});
      const auto   cluster = body_clusters(c, radii, s.box_lengths, 2, false, 0.5);
      const auto   angle = cluster_orientation(c, {0, 1, 2, 3}, s.box_lengths, 2, false);
      const double B     = s.magnetic.field_angle(system.time());
      return {{double(*std::max_element(cluster.begin(), cluster.end()) + 1),
               axis_lag(B, angle[0]),
               axis_angle(B, angle[1])}};
    };
    bool broken = false;
    for (unsigned int n = 1; n <= steps; ++n)
      {
        system.step(false);
        if (!system.instability().empty())
          {
            ADD_FAILURE() << system.instability();
            return {{0., 0., 0.}};
          }
        if (whole && !broken && n % 50 == 0)
          {
            const auto m = measure();
            broken       = m[0] > 1.;
            if (!broken)
              *whole = std::max(*whole, m[2]);
          }
      }
    return measure();
  }
} // namespace

// At Mn = 0.05 (w = 0.02, B0 = 5.37) the chain turns with the field a
// quarter turn, whole, behind it by a small positive lag (0.5 degrees in
// prm/sdpd_magnetic_chain.prm: the 2D fluid drags far less than the 3D
// free-draining estimate's 4.4 degrees, doc/sdpd.md).
TEST(MagneticBodies, AChainFollowsASlowlyRotatingField)
{
  const auto r = rotating_chain(5.37, 0.02, 7850);
  std::cout << "clusters " << r[0] << ", lag " << r[1] * 180. / M_PI << " deg, centre angle "
            << r[2] * 180. / M_PI << " deg" << std::endl;
  EXPECT_EQ(r[0], 1.);
  EXPECT_GT(r[1], 0.);
  EXPECT_LT(r[1], 5. * M_PI / 180.);
}

// At Mn = 5 (B0 = 0.537) the field turns faster than the chain can follow:
// its lag grows until the angle between the field and the chain at its
// centre passes the magic angle arccos(1/sqrt 3), where the middle pair's
// normal force turns repulsive, and the chain breaks (at t = 111 in
// prm/sdpd_magnetic_chain.prm with field = 0.537).
TEST(MagneticBodies, AChainBreaksInAFastRotatingFieldPastTheMagicAngle)
{
  double     whole = 0.;
  const auto r     = rotating_chain(0.537, 0.02, 12000, &whole);
  std::cout << "clusters " << r[0] << " at t = 120; largest centre angle while whole "
            << whole * 180. / M_PI << " deg" << std::endl;
  EXPECT_GT(r[0], 1.);
  EXPECT_GT(whole, std::acos(1. / std::sqrt(3.)));
}

// A dilute random suspension (area fraction 0.1) in a constant field along
// x chains up: after t = 30 the clusters are at most half as many (7 -> 3
// measured) and the bonded pairs lie along the field: bond order <cos 2
// theta> 0.952 measured, asserted above 0.9 (within 13 degrees on average;
// random bonds give 0, bonds across the field -1).
TEST(MagneticBodies, ADiluteSuspensionChainsUpAlongAConstantField)
{
  const std::array<double, 3> box{{48., 48., 0.}};
  const auto                  placement = random_body_placement(2, box, 3., 0.1, 0.1, false, 0., 3);
  const auto                  s         = magnetic_disks(box, placement, 5.37, 0.);
  SdpdSystem<2>               system(s);
  system.initialize_lattice();
  auto clusters = [&](double &order) {
    std::vector<std::array<double, 3>> c;
    std::vector<double>                radii;
    for (unsigned int b = 0; b < system.n_bodies(); ++b)
      c.push_back({{system.body(b).centre[0], system.body(b).centre[1], 0.}}),
        radii.push_back(system.body(b).radius);
    const auto   cluster = body_clusters(c, radii, box, 2, false, 0.5);
    unsigned int bonds   = 0;
    order                = 0.;
    for (unsigned int a = 0; a < c.size(); ++a)
      for (unsigned int b = a + 1; b < c.size(); ++b)
        {
          double r[2];
          for (unsigned int d = 0; d < 2; ++d)
            r[d] = c[a][d] - c[b][d] - box[d] * std::round((c[a][d] - c[b][d]) / box[d]);
          if (std::hypot(r[0], r[1]) - 6. < 0.5)
            order += std::cos(2. * std::atan2(r[1], r[0])), ++bonds;
        }
    order = bonds ? order / bonds : 0.;
    return *std::max_element(cluster.begin(), cluster.end()) + 1;
  };
  double     order = 0.;
  const auto start = clusters(order);
  for (unsigned int n = 0; n < 3000; ++n)
    {
      system.step(false);
      ASSERT_TRUE(system.instability().empty()) << system.instability();
    }
  const auto end = clusters(order);
  std::cout << system.n_bodies() << " disks: clusters " << start << " -> " << end << ", bond order "
            << order << std::endl;
  EXPECT_LE(2 * end, start);
  EXPECT_GT(order, 0.9);
}

namespace
{
  /// A 2D SDPD box without noise (spacing 1, Lucy cut-off 3) in a field,
  /// contacts on for paramagnetic single particles of radius 0.5 (the
  /// contact law of prm/sdpd_magnetic_particles.prm).
  SdpdSettings magnetic_fluid(const double size, const double field, const double omega)
  {
    SdpdSettings s                     = magnetic_disks({{size, size, 0.}}, {}, field, omega);
    s.contact_law.normal_stiffness     = 250.;
    s.contact_law.normal_damping       = 5.;
    s.contact_law.tangential_stiffness = 2. / 7. * 250.;
    return s;
  }

  /// The fluid particle nearest each point (no periodic image needed: the
  /// points are inside the box, away from its faces).
  std::vector<unsigned int> nearest_particles(const SdpdSystem<2>                      &system,
                                              const std::vector<std::array<double, 2>> &points)
  {
    std::vector<unsigned int> chosen;
    for (const auto &p : points)
      {
        unsigned int best = 0;
        double       d2   = std::numeric_limits<double>::infinity();
        for (unsigned int i = 0; i < system.n_particles(); ++i)
          {
            const double dx = system.position[2 * i] - p[0], dy = system.position[2 * i + 1] - p[1];
            if (dx * dx + dy * dy < d2)
              d2 = dx * dx + dy * dy, best = i;
          }
        chosen.push_back(best);
      }
    return chosen;
  }

  /// The centres of the paramagnetic particles of @p system.
  std::vector<std::array<double, 3>> magnetic_centres(const SdpdSystem<2> &system)
  {
    std::vector<std::array<double, 3>> c;
    for (const unsigned int i : system.magnetic_particles())
      c.push_back({{system.position[2 * i], system.position[2 * i + 1], 0.}});
    return c;
  }
} // namespace

// Paramagnetic single particles (magnetic/particles): the dipole and
// contact forces act in equal and opposite pairs, so a resting periodic box
// keeps zero momentum to round-off while a chain of six forms in the field.
TEST(MagneticParticles, PairForcesKeepTheMomentum)
{
  SdpdSystem<2> system(magnetic_fluid(20., 4., 0.));
  system.initialize_lattice();
  // a loose line at 30 degrees to the field: the dipoles pull it together
  system.set_magnetic_particles(
    nearest_particles(
      system,
      {{{6.5, 6.5}}, {{8.5, 7.5}}, {{10.5, 8.5}}, {{12.5, 9.5}}, {{13.5, 11.5}}, {{14.5, 12.5}}}),
    0.5);
  ASSERT_EQ(system.magnetic_particles().size(), 6u);
  double largest = 0.;
  for (unsigned int n = 0; n < 1000; ++n)
    {
      system.step(false);
      ASSERT_TRUE(system.instability().empty()) << system.instability();
      const auto P = system.total_momentum();
      largest      = std::max(largest, std::hypot(P[0], P[1]));
    }
  // the particles moved: the dipoles did work
  const auto   c = magnetic_centres(system);
  const double moved =
    std::hypot(c[1][0] - c[0][0], c[1][1] - c[0][1]) - std::hypot(8.5 - 6.5, 7.5 - 6.5);
  std::cout << "largest |momentum| " << largest << ", first pair closer by " << -moved << std::endl;
  EXPECT_LT(largest, 1e-10);
  EXPECT_LT(moved, -0.1);
}

namespace
{
  /// A chain of six touching paramagnetic particles along x in a 24 x 24
  /// box, the field turning a quarter turn at w = 0.02: the mean and the
  /// largest lag of the chain's axis behind the field over the turn, and
  /// the clusters at its end.
  std::array<double, 3> rotating_particle_chain(const double field)
  {
    SdpdSystem<2> system(magnetic_fluid(24., field, 0.02));
    system.initialize_lattice();
    std::vector<std::array<double, 2>> chain;
    for (unsigned int k = 0; k < 6; ++k)
      chain.push_back({{9.5 + k, 12.5}});
    system.set_magnetic_particles(nearest_particles(system, chain), 0.5);
    const std::vector<unsigned int> members = {0, 1, 2, 3, 4, 5};
    const std::vector<double>       radii(6, 0.5);
    const auto                     &box = system.get_settings().box_lengths;
    double                          sum = 0., largest = 0.;
    unsigned int                    samples = 0, clusters = 0;
    for (unsigned int n = 1; n <= 7850; ++n)
      {
        system.step(false);
        if (!system.instability().empty())
          {
            ADD_FAILURE() << system.instability();
            return {{0., 0., 0.}};
          }
        if (n % 50 == 0)
          {
            const auto   c   = magnetic_centres(system);
            const double lag = axis_lag(system.get_settings().magnetic.field_angle(system.time()),
                                        cluster_orientation(c, members, box, 2, false)[0]);
            sum += lag, ++samples;
            largest            = std::max(largest, lag);
            const auto cluster = body_clusters(c, radii, box, 2, false, 0.3);
            clusters           = *std::max_element(cluster.begin(), cluster.end()) + 1;
          }
      }
    return {{sum / samples, largest, double(clusters)}};
  }
} // namespace

// The chain of single particles turns with a slow field, whole, its lag
// growing in proportion to Mn = 72 mu0 eta w / (Delta_chi B0)^2 (the
// rigid-rod regime: sin 2 alpha = Mn times a constant of the chain); at Mn
// = 4 the magnetic torque, at most at 45 degrees of lag, cannot keep up:
// the lag passes 45 degrees and the chain slips behind the field.
TEST(MagneticParticles, AChainFollowsASlowFieldAndSlipsBehindAFastOne)
{
  const auto slow   = rotating_particle_chain(4. * std::sqrt(2.)); // Mn = 0.045
  const auto faster = rotating_particle_chain(4.);                 // Mn = 0.09
  const auto fast   = rotating_particle_chain(0.6);                // Mn = 4
  std::cout << "Mn 0.045: lag " << slow[0] << " (largest " << slow[1] << ", " << slow[2]
            << " clusters); Mn 0.09: " << faster[0] << " (" << faster[1] << ", " << faster[2]
            << "); Mn 4: " << fast[0] << " (" << fast[1] << ")" << std::endl;
  EXPECT_EQ(slow[2], 1.);
  EXPECT_EQ(faster[2], 1.);
  EXPECT_GT(slow[0], 0.);
  EXPECT_LT(faster[1], 0.25 * M_PI);
  // rigid rod: sin 2 alpha doubles with Mn, within the lag's spin-up
  // (the window starts at the field's start: the chain starts aligned)
  const double ratio = std::sin(2. * faster[0]) / std::sin(2. * slow[0]);
  EXPECT_NEAR(ratio, 2., 0.3);
  EXPECT_GT(fast[1], 0.25 * M_PI);
}
