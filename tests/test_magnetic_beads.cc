// Paramagnetic beads in a Stokes fluid (doc/sdpd.md, Paramagnetic beads in
// a Stokes fluid): the Rotne-Prager-Yamakawa mobility, the rigid chain's
// drag torque, the order of the integrator, chains of two and three beads
// (which stay straight by symmetry) against the rigid-chain lag, breakup
// above the critical Mason number, chaining in a constant field, and the
// scene file.
#include <micropolar/particles/bead_job.h>
#include <micropolar/particles/chain_sampler.h>
#include <micropolar/particles/magnetic_beads.h>

#include <gtest/gtest.h>

#include "test_support.h"

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <vector>

using namespace micropolar::particles;
using micropolar::Summary;

namespace
{
  /// Beads of radius 1 in a fluid of viscosity 1, B0 = 1, mu0 = Delta chi =
  /// 1 (two touching beads along the field pull with 0.524), contacts of
  /// stiffness 50 (overlap 0.5 % of the diameter).
  MagneticBeadSettings bead_settings(const MagneticBeadSettings::Mobility mobility)
  {
    MagneticBeadSettings s;
    s.mobility          = mobility;
    s.contact_stiffness = 50.;
    s.time_step         = 0.09;
    s.magnetic.enabled  = true;
    return s;
  }

  /// The lag of a chain of @p n beads, straight along x at the start, in
  /// the field rotating at the w of Mason number @p mason, after half a turn:
  /// {sin 2 alpha of the end-to-end axis, the rigid chain's at the end's
  /// mean bond length}.
  std::array<double, 2> chain_lag(MagneticBeadSettings s, const unsigned int n, const double mason)
  {
    s.magnetic.angular_frequency = mason / 72.;
    MagneticBeads<2> beads(s);
    for (unsigned int k = 0; k < n; ++k)
      beads.add_bead({{2. * (k - 0.5 * (n - 1.)), 0.}});
    const unsigned int steps = std::ceil(M_PI / s.magnetic.angular_frequency / s.time_step);
    for (unsigned int k = 0; k < steps; ++k)
      beads.step();
    const auto   x     = beads.centres();
    const double angle = std::atan2(x[n - 1][1] - x[0][1], x[n - 1][0] - x[0][0]);
    const double lag   = axis_lag(s.magnetic.field_angle(beads.time()), angle);
    double       bond  = 0.;
    for (unsigned int k = 0; k + 1 < n; ++k)
      bond += std::hypot(x[k + 1][0] - x[k][0], x[k + 1][1] - x[k][1]) / (n - 1);
    return {{std::sin(2. * lag), rigid_chain_sin_twice_lag(s, n, bond)}};
  }
} // namespace

// The Rotne-Prager-Yamakawa tensor is continuous where the spheres touch
// (both forms give A = 7 / (96 pi eta a), B = 1 / (32 pi eta a) at r = 2a),
// and the mobility matrix of beads, overlapping or not, is symmetric and
// positive definite.
TEST(MagneticBeads, RotnePragerMobilityIsContinuousAndPositiveDefinite)
{
  const double a = 1.3, eta = 0.7;
  const auto   below = rotne_prager_coefficients(2. * a * (1. - 1e-12), a, eta);
  const auto   above = rotne_prager_coefficients(2. * a, a, eta);
  EXPECT_NEAR(below[0], 7. / (96. * M_PI * eta * a), 1e-12);
  EXPECT_NEAR(above[0], 7. / (96. * M_PI * eta * a), 1e-12);
  EXPECT_NEAR(below[1], 1. / (32. * M_PI * eta * a), 1e-12);
  EXPECT_NEAR(above[1], 1. / (32. * M_PI * eta * a), 1e-12);
  // far apart, the Oseen tensor (1 / (8 pi eta r)) (I + e e)
  const auto far = rotne_prager_coefficients(1e6 * a, a, eta);
  EXPECT_NEAR(far[0] * 8. * M_PI * eta * 1e6 * a, 1., 1e-9);
  EXPECT_NEAR(far[1] * 8. * M_PI * eta * 1e6 * a, 1., 1e-9);

  unsigned int seed = 7;
  auto         next = [&]() {
    seed = 1103515245u * seed + 12345u;
    return (seed >> 8) / double(1u << 24);
  };
  for (unsigned int trial = 0; trial < 20; ++trial)
    {
      constexpr unsigned int n = 6;
      std::vector<double>    x(3 * n);
      for (double &c : x)
        c = 4. * a * next(); // many pairs overlap
      Eigen::MatrixXd M = Eigen::MatrixXd::Identity(3 * n, 3 * n) / (6. * M_PI * eta * a);
      for (unsigned int i = 0; i < n; ++i)
        for (unsigned int j = 0; j < n; ++j)
          if (i != j)
            {
              double e[3], r = 0.;
              for (unsigned int d = 0; d < 3; ++d)
                e[d] = x[3 * i + d] - x[3 * j + d], r += e[d] * e[d];
              r            = std::sqrt(r);
              const auto c = rotne_prager_coefficients(r, a, eta);
              for (unsigned int p = 0; p < 3; ++p)
                for (unsigned int q = 0; q < 3; ++q)
                  M(3 * i + p, 3 * j + q) = c[0] * (p == q) + c[1] * e[p] * e[q] / (r * r);
            }
      EXPECT_LT((M - M.transpose()).norm(), 1e-14);
      const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues()(0);
      EXPECT_GT(smallest, 1e-3 / (6. * M_PI * eta * a)) << "trial " << trial;
    }
}

// Two beads at 3 radii in a constant field at angles 0 to 90 degrees to
// their axis: equal and opposite dipole forces F (on bead 1), so the beads
// move with u_1 = -u_2 = (1/(6 pi eta a) - A) F - B e (e.F), A and B of the
// Rotne-Prager tensor (0 free draining), in 2D and 3D.
TEST(MagneticBeads, TwoBeadVelocitiesFollowTheMobility)
{
  for (const auto mobility : {MagneticBeadSettings::Mobility::free_draining,
                              MagneticBeadSettings::Mobility::rotne_prager})
    for (unsigned int degrees = 0; degrees <= 90; degrees += 15)
      {
        const double     theta = degrees * M_PI / 180., r = 3.;
        auto             s = bead_settings(mobility);
        MagneticBeads<3> beads(s);
        beads.add_bead({{r * std::cos(theta), r * std::sin(theta), 0.}});
        beads.add_bead({{0., 0., 0.}});
        const auto                  u = beads.velocities();
        const std::array<double, 3> m{{s.magnetic.moment(1.), 0., 0.}},
          e{{std::cos(theta), std::sin(theta), 0.}};
        const auto   F  = dipole_pair_force(m, m, {{r * e[0], r * e[1], 0.}}, 1.);
        const auto   c  = mobility == MagneticBeadSettings::Mobility::rotne_prager
                            ? rotne_prager_coefficients(r, 1., 1.)
                            : std::array<double, 2>{{0., 0.}};
        const double eF = e[0] * F[0] + e[1] * F[1];
        for (unsigned int d = 0; d < 3; ++d)
          {
            const double expected = (1. / (6. * M_PI) - c[0]) * F[d] - c[1] * e[d] * eF;
            EXPECT_NEAR(u[d], expected, 1e-14) << degrees << " degrees, component " << d;
            EXPECT_NEAR(u[3 + d], -expected, 1e-14) << degrees << " degrees, component " << d;
          }
      }
}

// The rigid chain's drag torque: free draining 6 pi eta a l^2 n (n^2 - 1) /
// 12; two beads with hydrodynamic interactions, moving apart at +-l/2
// each: F (1/(6 pi eta a) - A_perp(l)) = l/2, torque l F.
TEST(MagneticBeads, RigidChainDragTorque)
{
  for (const auto mobility : {MagneticBeadSettings::Mobility::free_draining})
    for (unsigned int n = 2; n <= 20; ++n)
      {
        const auto   s = bead_settings(mobility);
        const double l = 2.1;
        EXPECT_NEAR(rigid_chain_drag_torque(s, n, l) / (6. * M_PI * l * l * n * (n * n - 1.) / 12.),
                    1.,
                    1e-12)
          << n;
      }
  const auto   s = bead_settings(MagneticBeadSettings::Mobility::rotne_prager);
  const double l = 2.;
  const double A = (1. + 2. / (3. * l * l)) / (8. * M_PI * l);
  const double F = 0.5 * l / (1. / (6. * M_PI) - A);
  EXPECT_NEAR(rigid_chain_drag_torque(s, 2, l) / (l * F), 1., 1e-12);
  // long chains: the hydrodynamic interactions shield the beads, the drag
  // falls below free draining's
  EXPECT_LT(
    rigid_chain_drag_torque(s, 20, l),
    rigid_chain_drag_torque(bead_settings(MagneticBeadSettings::Mobility::free_draining), 20, l));
}

// Heun's method is second order: two beads along a constant field attract
// from 5 radii apart (no contact yet); the position at t = 40 converges as
// dt^2 (with and without hydrodynamic interactions).
TEST(MagneticBeads, HeunIsSecondOrder)
{
  for (const auto mobility : {MagneticBeadSettings::Mobility::free_draining,
                              MagneticBeadSettings::Mobility::rotne_prager})
    {
      auto end_of = [&](const double dt) {
        auto s           = bead_settings(mobility);
        s.time_step      = dt;
        s.magnetic.field = 2.;
        MagneticBeads<3> beads(s);
        beads.add_bead({{0., 0., 0.}});
        beads.add_bead({{4.2, 1.5, 0.7}});
        const unsigned int steps = std::lround(40. / dt);
        for (unsigned int k = 0; k < steps; ++k)
          beads.step();
        return beads.position;
      };
      const auto reference = end_of(0.005);
      auto       error     = [&](const double dt) {
        const auto x = end_of(dt);
        double     e = 0.;
        for (std::size_t q = 0; q < x.size(); ++q)
          e = std::max(e, std::abs(x[q] - reference[q]));
        return e;
      };
      const double e1 = error(0.8), e2 = error(0.4), e3 = error(0.2);
      EXPECT_GT(e1, 1e-8); // the beads moved by more than the error resolves
      const double order1 = std::log2(e1 / e2), order2 = std::log2(e2 / e3);
      EXPECT_NEAR(order1, 2., 0.25);
      EXPECT_NEAR(order2, 2., 0.25);
    }
}

// Chains of two and three beads stay straight (three by point symmetry), so
// they turn as the rigid chain does: sin 2 alpha is the rigid chain's at
// their bond length, free draining and with hydrodynamic interactions.
// The error budget: Heun's O(dt^2) at w dt = 1e-4 and the bond length's
// change with the angle (the normal force (1 - 3 cos^2 alpha) at
// stiffness 50): measured within 7e-5, asserted 5e-4.
TEST(MagneticBeads, TwoAndThreeBeadChainsLagAsTheRigidChain)
{
  for (const auto mobility : {MagneticBeadSettings::Mobility::free_draining,
                              MagneticBeadSettings::Mobility::rotne_prager})
    for (const unsigned int n : {2u, 3u})
      {
        const auto s = bead_settings(mobility);
        const auto r = chain_lag(s, n, 0.3 * rigid_chain_critical_mason_number(s, n, 2.));
        EXPECT_NEAR(r[0] / r[1], 1., 5e-4) << n;
        EXPECT_GT(r[0], 0.2);
      }
}

// A chain of six beads (free draining) follows the field at 0.7 of the
// rigid chain's critical Mason number: whole, lagging below 45 degrees,
// and S-shaped (the angle at its centre above its axis's lag). At 1.5 of it
// the chain falls behind; the angle at its centre passes the magic angle
// arccos(1/sqrt 3), the middle pair repels and the chain breaks.
TEST(MagneticBeads, ASixBeadChainBreaksAboveTheCriticalMasonNumber)
{
  const auto   s0       = bead_settings(MagneticBeadSettings::Mobility::free_draining);
  const double critical = rigid_chain_critical_mason_number(s0, 6, 2.);
  for (const double fraction : {0.7, 1.5})
    {
      auto s                       = s0;
      s.magnetic.angular_frequency = fraction * critical / 72.;
      MagneticBeads<2> beads(s);
      for (unsigned int k = 0; k < 6; ++k)
        beads.add_bead({{2. * (k - 2.5), 0.}});
      ChainSampler<2>           chains(s.magnetic, {{0., 0., 0.}}, false, 0.5);
      const std::vector<double> radii(6, 1.);
      const unsigned int steps = std::ceil(M_PI / s.magnetic.angular_frequency / s.time_step);
      double             centre_before_break = 0.;
      for (unsigned int k = 1; k <= steps; ++k)
        {
          beads.step();
          if (k % 50 == 0)
            {
              chains.record(beads.time(), beads.centres(), radii);
              if (chains.last_cluster_sizes()[5] == 1)
                centre_before_break =
                  std::max(centre_before_break,
                           axis_angle(s.magnetic.field_angle(beads.time()),
                                      cluster_orientation(
                                        beads.centres(), {0, 1, 2, 3, 4, 5}, {}, 2, false)[1]));
            }
        }
      Summary summary;
      chains.report(0.5 * beads.time(), summary);
      const auto &m = summary.all_measures();
      if (fraction < 1.)
        {
          EXPECT_EQ(m.at("clusters_end"), 1.);
          EXPECT_GT(m.at("lag_angle"), 0.);
          EXPECT_LT(m.at("lag_angle"), 0.25 * M_PI);
          EXPECT_GT(m.at("centre_angle"), m.at("lag_angle"));
          EXPECT_EQ(m.count("first_break_time"), 0u);
        }
      else
        {
          EXPECT_GT(m.at("clusters_end"), 1.);
          EXPECT_EQ(m.count("first_break_time"), 1u);
          EXPECT_GT(centre_before_break, std::acos(1. / std::sqrt(3.)));
        }
    }
}

namespace
{
  /// Runs the bead scene of @p file (one of prm/) into test_output/@p name,
  /// @p steps steps (0: the file's).
  Summary run_bead_scene(const std::string &file, const std::string &name, unsigned int steps = 0)
  {
    dealii::ParameterHandler handler;
    auto prm             = read_bead_parameters(handler, micropolar::testing::source_path(file));
    prm.output_directory = "test_output/" + name;
    prm.progress         = false;
    if (steps > 0)
      prm.steps = steps, prm.sample_start = steps / 2, prm.snapshot_interval = 0;
    std::filesystem::remove_all(prm.output_directory);
    Summary summary;
    EXPECT_EQ(run_bead_job(prm, handler, MPI_COMM_SELF, &summary), 0);
    return summary;
  }
} // namespace

// The chaining scene, shortened to t = 600: forty beads placed at random
// (3D, volume fraction 0.029) in a constant field chain up along it. The
// clusters fall to half or fewer (15 measured), the bonds point along the
// field, and the chain-length distribution of every sample counts every
// bead once.
TEST(MagneticBeads, DiluteBeadsChainUpAlongAConstantField)
{
  const Summary summary = run_bead_scene("prm/beads_chaining.prm", "beads_chaining", 30000);
  const auto   &m       = summary.all_measures();
  EXPECT_EQ(m.at("clusters_start"), 40.);
  EXPECT_LE(m.at("clusters_end"), 20.);
  EXPECT_GT(m.at("bond_order_end"), 0.99);
  const auto table =
    micropolar::testing::read_profile("test_output/beads_chaining/chain_lengths.csv");
  ASSERT_GT(table.rows.size(), 10u);
  for (const auto &row : table.rows)
    {
      double beads = 0.;
      for (std::size_t k = 1; k < row.size(); ++k)
        beads += k * row[k];
      EXPECT_EQ(beads, 40.);
    }
}

// The scene file runs (a chain of ten beads at half the critical Mason
// number): it follows the field, S-shaped, lagging at least as much as the
// rigid chain of the same beads; the overlap stays as the stiffness sets it.
TEST(MagneticBeads, RotatingChainScene)
{
  const Summary summary = run_bead_scene("prm/beads_chain_rotating.prm", "beads_chain_rotating");
  const auto   &m       = summary.all_measures();
  EXPECT_EQ(m.at("follows_field"), 1.);
  EXPECT_GT(m.at("centre_angle"), m.at("lag_angle"));
  EXPECT_GE(m.at("sin_twice_lag"), m.at("free_draining_sin_twice_lag"));
  EXPECT_LT(m.at("sin_twice_lag"), 1.);
  EXPECT_LT(m.at("largest_overlap_over_diameter"),
            2. * m.at("contact_overlap_of_a_pair_along_the_field"));
}
