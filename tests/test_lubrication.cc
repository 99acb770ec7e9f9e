// The lubrication correction between rigid bodies (model.md 5): the
// resistance coefficients against the Reynolds lubrication integrals of
// the gap, the approach of two bodies against the exact stopping gap, the
// stability of the implicit pair update at time steps far above the
// explicit limit, and the conservation of momentum and angular momentum.
#include <micropolar/particles/rigid_body.h>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace micropolar::particles;

namespace
{
  /// A body of uniform density: mass from the radius, isotropic inertia.
  template <int dim>
  RigidBody<dim> ball(const std::array<double, dim> &centre, const double radius)
  {
    RigidBody<dim> b;
    b.centre             = centre;
    b.radius             = radius;
    b.mass               = dim == 3 ? 4. / 3. * M_PI * std::pow(radius, 3) : M_PI * radius * radius;
    const double inertia = (dim == 3 ? 0.4 : 0.5) * b.mass * radius * radius;
    b.inverse_inertia    = {{1. / inertia, 0., 0., 0., 1. / inertia, 0., 0., 0., 1. / inertia}};
    return b;
  }

  LubricationSettings settings(const double cutoff, const double minimum)
  {
    LubricationSettings s;
    s.enabled     = true;
    s.cutoff_gap  = cutoff;
    s.minimum_gap = minimum;
    return s;
  }

  const double viscosity = 1.; // of the fluid around the bodies

  const std::array<double, 3> big_box{{1e6, 1e6, 1e6}};

  /// The gap of two bodies along x.
  template <int dim>
  double gap(const std::vector<RigidBody<dim>> &b)
  {
    double r2 = 0.;
    for (unsigned int d = 0; d < dim; ++d)
      r2 += std::pow(b[1].centre[d] - b[0].centre[d], 2);
    return std::sqrt(r2) - b[0].radius - b[1].radius;
  }

  /// Squeeze force of the exact circular (2D) or spherical (3D) gap by the
  /// Reynolds equation, surfaces approaching at unit speed, p = 0 at |x| = X.
  template <int dim>
  double reynolds_squeeze_force(const double radius, const double h)
  {
    const double   X  = 0.5 * radius;
    const unsigned n  = 400000;
    const double   dx = X / n;
    auto H = [&](double x) { return h + 2. * (radius - std::sqrt(radius * radius - x * x)); };
    // 2D: p' = -12 x / H^3; 3D (axisymmetric): p' = -6 r / H^3; integrate
    // p from X inwards, then the force
    double p = 0., force = 0.;
    for (unsigned int k = n; k-- > 0;)
      {
        const double x  = (k + 0.5) * dx;
        const double dp = (dim == 2 ? 12. : 6.) * x / std::pow(H(x), 3) * dx;
        p += 0.5 * dp;
        force += (dim == 2 ? 2. : 2. * M_PI * x) * p * dx;
        p += 0.5 * dp;
      }
    return force;
  }
} // namespace

// The normal coefficients equal the squeeze force of the Reynolds
// lubrication integral over the exact gap of two equal bodies (h = 1e-4 R).
TEST(Lubrication, NormalResistanceMatchesReynoldsIntegral)
{
  const double radius = 4., h = 4e-4;
  const auto   s = settings(1e9, 1e-12); // cut-off far away: the bare resistance
  EXPECT_NEAR(lubrication_coefficients<3>(s, viscosity, radius, radius, h)[0] /
                reynolds_squeeze_force<3>(radius, h),
              1.,
              0.01);
  EXPECT_NEAR(lubrication_coefficients<2>(s, viscosity, radius, radius, h)[0] /
                reynolds_squeeze_force<2>(radius, h),
              1.,
              0.01);
}

// The correction vanishes at the cut-off gap, is held at the minimum gap,
// and the sphere's tangential part grows like ln(1/h).
TEST(Lubrication, CutoffsAndScaling)
{
  const auto s = settings(1., 0.01);
  for (const double h : {1., 1.5})
    {
      EXPECT_EQ(lubrication_coefficients<3>(s, viscosity, 4., 4., h)[0], 0.);
      EXPECT_EQ(lubrication_coefficients<2>(s, viscosity, 4., 4., h)[1], 0.);
    }
  EXPECT_NEAR(lubrication_coefficients<3>(s, viscosity, 4., 4., 0.999999)[0], 0., 1e-4);
  EXPECT_EQ(lubrication_coefficients<3>(s, viscosity, 4., 4., 0.001)[0],
            lubrication_coefficients<3>(s, viscosity, 4., 4., 0.01)[0]);
  EXPECT_EQ(lubrication_coefficients<2>(s, viscosity, 4., 2., -0.5)[0],
            lubrication_coefficients<2>(s, viscosity, 4., 2., 0.01)[0]);
  const auto a = lubrication_coefficients<3>(s, viscosity, 4., 4., 0.1),
             b = lubrication_coefficients<3>(s, viscosity, 4., 4., 0.01);
  EXPECT_NEAR(b[1] / a[1], std::log(100.) / std::log(10.), 1e-12);
  // equal spheres: 6 pi eta R / 6 ln(1/h) = pi eta R ln(h_c/h)
  EXPECT_NEAR(b[1], M_PI * 4. * std::log(100.), 1e-9);
}

// Two bodies approaching at U0 from the gap h0 < h_c: the resistance
// integrated over the gap, mu U0 = int_hs^h0 c(h) dh, fixes where they
// stop. The split integration (lubrication dt/2, drift, lubrication dt/2)
// stops them there.
template <int dim>
void approach_stops_at_predicted_gap()
{
  const double                R = 4., h0 = 0.9, target = 0.02;
  const auto                  s = settings(1., 1e-4);
  std::vector<RigidBody<dim>> bodies{ball<dim>({}, R), ball<dim>({}, R)};
  bodies[1].centre[0] = 2. * R + h0;
  const double mu     = 0.5 * bodies[0].mass;
  // the approach speed that stops them at the target gap (midpoint rule)
  double         integral = 0.;
  const unsigned n        = 200000;
  for (unsigned int k = 0; k < n; ++k)
    {
      const double h = target + (k + 0.5) * (h0 - target) / n;
      integral += lubrication_coefficients<dim>(s, viscosity, R, R, h)[0] * (h0 - target) / n;
    }
  const double U0       = integral / mu;
  bodies[0].velocity[0] = 0.5 * U0;
  bodies[1].velocity[0] = -0.5 * U0;
  const double rate     = lubrication_coefficients<dim>(s, viscosity, R, R, target)[0] / mu;
  const double dt       = 0.01 / rate;
  std::array<double, dim * dim> virial{};
  for (double t = 0.; t < 10. * h0 / U0 + 60. / rate; t += dt)
    {
      apply_lubrication<dim>(bodies, s, viscosity, big_box, 0., 0., false, 0.5 * dt, virial);
      for (auto &b : bodies)
        for (unsigned int d = 0; d < dim; ++d)
          b.centre[d] += dt * b.velocity[d];
      apply_lubrication<dim>(bodies, s, viscosity, big_box, 0., 0., false, 0.5 * dt, virial);
    }
  EXPECT_NEAR(gap(bodies) / target, 1., 0.01) << dim << "D";
  EXPECT_LT(std::abs(bodies[0].velocity[0]), 1e-6 * U0);
}

TEST(Lubrication, ApproachStopsAtPredictedGap2D)
{
  approach_stops_at_predicted_gap<2>();
}

TEST(Lubrication, ApproachStopsAtPredictedGap3D)
{
  approach_stops_at_predicted_gap<3>();
}

// Pushed together by a constant force at a time step 1e4 times the
// explicit limit m / c(h_min): the gap stays positive, the approach speed
// never reverses, and the bodies settle where the force balances the
// resistance held at h_min.
TEST(Lubrication, StableFarAboveExplicitLimit)
{
  const double              R = 4.;
  const auto                s = settings(1., 1e-3);
  std::vector<RigidBody<3>> bodies{ball<3>({}, R), ball<3>({{2. * R + 0.5, 0., 0.}}, R)};
  const double              explicit_limit =
    bodies[0].mass / lubrication_coefficients<3>(s, viscosity, R, R, 1e-3)[0];
  const double          dt = 1e4 * explicit_limit, push = 10.;
  std::array<double, 9> virial{};
  double                last_speed = 0.;
  for (unsigned int k = 0; k < 2000; ++k)
    {
      bodies[0].velocity[0] += dt * push / bodies[0].mass;
      bodies[1].velocity[0] -= dt * push / bodies[1].mass;
      apply_lubrication<3>(bodies, s, viscosity, big_box, 0., 0., false, dt, virial);
      const double speed = bodies[0].velocity[0] - bodies[1].velocity[0];
      ASSERT_TRUE(std::isfinite(speed));
      EXPECT_GE(speed, -1e-12) << "step " << k; // never pushed apart
      for (auto &b : bodies)
        b.centre[0] += dt * b.velocity[0];
      last_speed = speed;
    }
  EXPECT_GT(last_speed, 0.); // still creeping together under the push
  // the creep at h_min: the pair resistance c U balances the push
  EXPECT_NEAR(
    last_speed * lubrication_coefficients<3>(s, viscosity, R, R, 1e-3)[0] / push, 1., 0.05);
}

// Three spheres near contact with random velocities and spins: the pair
// updates keep the total momentum and angular momentum (about the origin)
// to round-off and never raise the kinetic energy.
TEST(Lubrication, ConservesMomentumAndAngularMomentum)
{
  const auto                s = settings(1., 0.01);
  std::vector<RigidBody<3>> bodies{
    ball<3>({{0., 0., 0.}}, 2.), ball<3>({{4.3, 0.4, 0.}}, 2.), ball<3>({{2., 3.6, 0.7}}, 1.5)};
  double seed = 0.3;
  auto   next = [&]() { return seed = std::fmod(seed * 7.31 + 0.17, 1.) - 0.5; };
  for (auto &b : bodies)
    {
      Vector3 w{};
      for (unsigned int d = 0; d < 3; ++d)
        b.velocity[d] = next(), w[d] = next();
      b.set_angular_velocity(w);
    }
  auto totals = [&](Vector3 &p, Vector3 &L, double &energy) {
    p = {}, L = {}, energy = 0.;
    for (const auto &b : bodies)
      {
        const auto &c = b.centre, &v = b.velocity;
        for (unsigned int d = 0; d < 3; ++d)
          {
            p[d] += b.mass * v[d];
            L[d] += b.angular_momentum[d];
            energy +=
              0.5 * b.mass * v[d] * v[d] + 0.5 * b.angular_velocity[d] * b.angular_momentum[d];
          }
        L[0] += b.mass * (c[1] * v[2] - c[2] * v[1]);
        L[1] += b.mass * (c[2] * v[0] - c[0] * v[2]);
        L[2] += b.mass * (c[0] * v[1] - c[1] * v[0]);
      }
  };
  Vector3 p0, L0, p1, L1;
  double  e0, e1;
  totals(p0, L0, e0);
  std::array<double, 9> virial{};
  const double          smallest =
    apply_lubrication<3>(bodies, s, viscosity, big_box, 0., 0., false, 0.1, virial);
  totals(p1, L1, e1);
  EXPECT_LT(smallest, 0.5);
  for (unsigned int d = 0; d < 3; ++d)
    {
      EXPECT_NEAR(p1[d], p0[d], 1e-12 * bodies[0].mass);
      EXPECT_NEAR(L1[d], L0[d], 1e-11 * bodies[0].mass);
    }
  EXPECT_LT(e1, e0);
  EXPECT_GT(e0 - e1, 1e-3 * e0); // the correction did act
}

// In a shear-thinning matrix the resistance takes the matrix's viscosity
// at the gap's shear rate |relative surface velocity| / h: two spheres
// approaching head-on at U across a gap h get exactly the Newtonian impulse
// of a fluid of viscosity eta(U / h), not eta0's.
TEST(Lubrication, ThinningMatrixActsAtTheGapsShearRate)
{
  const auto      s = settings(1., 0.01);
  MatrixViscosity carreau;
  carreau.type          = MatrixViscosity::Type::carreau;
  carreau.time_constant = 20.;
  carreau.exponent      = 0.3;
  const double h = 0.2, U = 0.5, eta0 = 2.;
  auto         pair = [&]() {
    std::vector<RigidBody<3>> b{ball<3>({{0., 0., 0.}}, 2.), ball<3>({{4. + h, 0., 0.}}, 2.)};
    b[0].velocity[0] = U;
    return b;
  };
  std::array<double, 9> virial{};
  auto                  thinned = pair(), newtonian = pair(), zero_shear = pair();
  apply_lubrication<3>(thinned, s, eta0, big_box, 0., 0., false, 0.01, virial, nullptr, &carreau);
  const double eta_gap = carreau.viscosity(eta0, U / h);
  apply_lubrication<3>(newtonian, s, eta_gap, big_box, 0., 0., false, 0.01, virial);
  apply_lubrication<3>(zero_shear, s, eta0, big_box, 0., 0., false, 0.01, virial);
  EXPECT_LT(eta_gap, 0.2 * eta0); // lambda U / h = 50: strongly thinned
  EXPECT_DOUBLE_EQ(thinned[0].velocity[0], newtonian[0].velocity[0]);
  EXPECT_LT(U - thinned[0].velocity[0], 0.5 * (U - zero_shear[0].velocity[0]));
}

// Two spheres side by side sliding past each other at a fixed gap: the
// relative velocity of the surfaces decays at the rate c_t k, k = sum
// (1/m + a^2 / I) with the arm a to the middle of the gap (the rotation
// takes part of every tangential impulse).
TEST(Lubrication, TangentialSlidingDecaysWithRigidBodyInverseMass)
{
  const double              R = 3., h = 0.05;
  const auto                s = settings(1., 1e-3);
  std::vector<RigidBody<3>> bodies{ball<3>({}, R), ball<3>({{0., 2. * R + h, 0.}}, R)};
  bodies[0].velocity[0]     = 1.;
  const double          arm = R + 0.5 * h;
  const double          k   = 2. * (1. / bodies[0].mass + arm * arm * bodies[0].inverse_inertia[0]);
  const double          c   = lubrication_coefficients<3>(s, viscosity, R, R, h)[1];
  const double          dt  = 1e-3 / (c * k);
  const unsigned int    steps = 2000;
  std::array<double, 9> virial{};
  for (unsigned int n = 0; n < steps; ++n)
    apply_lubrication<3>(bodies, s, viscosity, big_box, 0., 0., false, dt, virial);
  // the surfaces at the middle of the gap: v_x + (omega x arm)_x
  const double surface_a = bodies[0].velocity[0] - bodies[0].angular_velocity[2] * arm;
  const double surface_b = bodies[1].velocity[0] + bodies[1].angular_velocity[2] * arm;
  EXPECT_NEAR((surface_a - surface_b) / std::exp(-c * k * steps * dt), 1., 2e-3);
}

// The random placement of a suspension's bodies: the count that fills the
// fraction, no two surfaces closer than the clearance (minimum image),
// every centre in the box (and clear of walls), the same placement for the
// same seed and another for another seed, up to the largest fraction the
// parameter file accepts (0.55, spheres: 28 in an 18^3 box; 0.3 with
// walls, where 0.55 does not fit); a placement
// that cannot exist (two disks of radius 4, fraction 1, in a 10 x 10 periodic box need
// 8.1 between centres, the box has at most 7.07) is refused.
TEST(BodyPlacement, FillsTheFractionWithoutOverlaps)
{
  for (const unsigned int dim : {2u, 3u})
    for (const bool walls : {false, true})
      for (const double fraction : {0.1, 0.3, 0.55})
        {
          if (walls && fraction > 0.5)
            continue; // walls leave less room: 28 spheres do not fit between them
          const std::array<double, 3> box{{18., 18., dim == 3 ? 18. : 0.}};
          const auto   bodies = random_body_placement(dim, box, 3., fraction, 0.1, walls, 0.1, 7);
          const double volume = dim == 2 ? 18. * 18. : 18. * 18. * 18.;
          const double body   = dim == 2 ? M_PI * 9. : 4. / 3. * M_PI * 27.;
          EXPECT_EQ(bodies.size(), std::lround(fraction * volume / body));
          for (std::size_t i = 0; i < bodies.size(); ++i)
            {
              for (unsigned int d = 0; d < dim; ++d)
                {
                  EXPECT_GE(bodies[i][d], 0.);
                  EXPECT_LT(bodies[i][d], box[d]);
                }
              if (walls)
                {
                  EXPECT_GE(bodies[i][1], 3.1 - 1e-12);
                  EXPECT_LE(bodies[i][1], 18. - 3.1 + 1e-12);
                }
              for (std::size_t j = i + 1; j < bodies.size(); ++j)
                {
                  double r2 = 0.;
                  for (unsigned int d = 0; d < dim; ++d)
                    {
                      double r = bodies[i][d] - bodies[j][d];
                      if (!(walls && d == 1))
                        r -= box[d] * std::round(r / box[d]);
                      r2 += r * r;
                    }
                  EXPECT_GE(std::sqrt(r2), 6.1) << dim << "D, fraction " << fraction;
                }
            }
          EXPECT_EQ(bodies, random_body_placement(dim, box, 3., fraction, 0.1, walls, 0.1, 7));
          EXPECT_NE(bodies, random_body_placement(dim, box, 3., fraction, 0.1, walls, 0.1, 8));
        }
  EXPECT_THROW(random_body_placement(2, {{10., 10., 0.}}, 4., 1., 0.1, false, 0.1, 1),
               std::runtime_error);
}
