// The contact law and the dry grains of the particle module against the
// exact results of model.md 7: head-on collisions (contact time and
// restitution), oblique impacts (stick and slide at the predicted angles,
// with the predicted rebound velocity and spin), the integrator's order of
// energy conservation, and the bookkeeping (skin, threads, checkpoints,
// momentum under Lees-Edwards images).
#include <micropolar/particles/grains.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

using namespace micropolar::particles;

namespace
{
  /// Settings with unit grains (d = 1, m = 1 in 3D) and the law of model.md 7.
  GrainSettings unit_grains(const double k_n, const double gamma_n, const unsigned int dim)
  {
    GrainSettings s;
    s.box_lengths              = {{20., 20., 20.}};
    s.grain_density            = dim == 3 ? 6. / M_PI : 4. / M_PI; // m = 1 at d = 1
    s.law.normal_stiffness     = k_n;
    s.law.normal_damping       = gamma_n;
    s.law.tangential_damping   = 0.;
    s.law.tangential_stiffness = 2. / 7. * k_n;
    s.law.friction             = 0.5;
    return s;
  }

  struct Collision
  {
    double duration = 0., restitution = 0.;
  };

  /**
   * Two grains approaching head-on at relative speed 1 along x; the contact
   * starts and ends where the overlap changes sign, located by linear
   * interpolation between steps.
   */
  template <int dim>
  Collision head_on(GrainSettings s, const unsigned int steps_per_contact)
  {
    const double reduced = 0.5;
    s.time_step          = s.law.contact_time(reduced) / steps_per_contact;
    GranularSystem<dim>     grains(s);
    std::array<double, dim> a{}, b{}, va{}, vb{};
    a[0] = 5.;
    b[0] = 6.01;
    a[1] = b[1] = 5.;
    va[0]       = 0.5;
    vb[0]       = -0.5;
    if constexpr (dim == 3)
      a[2] = b[2] = 5.;
    grains.add_grain(a, 0.5, va);
    grains.add_grain(b, 0.5, vb);
    grains.initialize();
    auto      overlap = [&]() { return 1. - (grains.position[dim] - grains.position[0]); };
    Collision result;
    double    before = overlap(), start = -1.;
    for (unsigned int k = 0; k < 4 * steps_per_contact; ++k)
      {
        const double t0 = grains.time();
        grains.step();
        const double now = overlap();
        if (before < 0. && now >= 0.)
          start = t0 + s.time_step * (-before) / (now - before);
        if (before >= 0. && now < 0. && start >= 0.)
          {
            result.duration    = t0 + s.time_step * before / (before - now) - start;
            result.restitution = grains.velocity[dim] - grains.velocity[0];
            break;
          }
        before = now;
      }
    return result;
  }
} // namespace

// t_c = pi / sqrt(k_n/m_eff - gamma_n^2/4) and e_n = exp(-gamma_n t_c / 2)
// to 1e-3 for three laws (model.md 7's k_n = 2e5, gamma_n = 50: t_c =
// 4.97e-3, e_n = 0.883; an elastic one; a strongly damped one), in 2D and
// 3D, at 1000 steps per contact. The error budget: velocity Verlet is of
// second order in the elastic part and evaluates the damping at the
// half-step velocity (first order in gamma_n dt, which grows with the
// damping: gamma_n t_c = 2 ln(1/e_n)); the crossing interpolation adds
// O((dt/t_c)^2). Measured relative errors of t_c and e_n: 6.3e-5 and
// 2.3e-5 for model.md 7's law, 4e-7 and 1e-9 undamped, 3.4e-4 and 7.7e-4
// for gamma_n = 200 (e_n = 0.49).
TEST(Contacts, HeadOnCollisionHasTheContactTimeAndRestitutionOfTheLinearLaw)
{
  const double laws[3][2] = {{2e5, 50.}, {1e4, 0.}, {1e5, 200.}};
  for (const auto &law : laws)
    for (const unsigned int dim : {2u, 3u})
      {
        const GrainSettings s   = unit_grains(law[0], law[1], dim);
        const Collision     c   = dim == 2 ? head_on<2>(s, 1000) : head_on<3>(s, 1000);
        const double        t_c = s.law.contact_time(0.5), e_n = s.law.restitution(0.5);
        EXPECT_NEAR(c.duration / t_c, 1., 1e-3) << "k_n " << law[0] << " gamma_n " << law[1];
        EXPECT_NEAR(c.restitution / e_n, 1., 1e-3) << "k_n " << law[0] << " gamma_n " << law[1];
      }
  // model.md 7's figures
  const GrainSettings s = unit_grains(2e5, 50., 3);
  EXPECT_NEAR(s.law.contact_time(0.5), 4.97e-3, 0.01e-3);
  EXPECT_NEAR(s.law.restitution(0.5), 0.883, 0.001);
}

// The order of the restitution's error in the time step: the damping is
// evaluated at the half-step velocity, an error of first order in gamma_n
// dt, so halving dt halves the error (asserted: order 0.8 to 1.3 from 100
// to 400 steps per contact; measured 1.06).
TEST(Contacts, RestitutionConvergesInTheTimeStep)
{
  const GrainSettings s   = unit_grains(2e5, 50., 3);
  const double        e_n = s.law.restitution(0.5);
  double              error[3];
  for (unsigned int k = 0; k < 3; ++k)
    error[k] = std::abs(head_on<3>(s, 100u << k).restitution - e_n);
  const double order = std::log2(error[1] / error[2]);
  std::cout << "restitution error at 100, 200, 400 steps per contact: " << error[0] << " "
            << error[1] << " " << error[2] << " (order " << order << ")" << std::endl;
  EXPECT_GT(order, 0.8);
  EXPECT_LT(order, 1.3);
}

namespace
{
  struct Impact
  {
    double tangential_velocity = 0., normal_velocity = 0., spin = 0.;
    bool   slid = false;
  };

  /// A sphere of d = 1, m = 1 hitting the flat bottom wall with velocity
  /// (ratio, -1, 0) and no spin, elastic in the normal direction.
  Impact oblique_impact(const double ratio, const double friction)
  {
    GrainSettings s = unit_grains(2e5, 0., 3);
    s.law.friction  = friction;
    s.periodic_y    = false;
    s.bottom_wall   = true;
    s.time_step     = s.law.contact_time(1.) / 2000;
    GranularSystem<3> grain(s);
    grain.add_grain({{5., 0.51, 5.}}, 0.5, {{ratio, -1., 0.}});
    grain.initialize();
    Impact result;
    for (unsigned int k = 0; k < 10000; ++k)
      {
        grain.step();
        result.slid = result.slid || grain.n_sliding() > 0;
        if (grain.velocity[1] > 0. && grain.position[1] > 0.5 + 1e-3)
          break;
      }
    result.tangential_velocity = grain.velocity[0];
    result.normal_velocity     = grain.velocity[1];
    result.spin                = grain.spin[0][2];
    return result;
  }
} // namespace

// An oblique impact on a frictional wall (elastic normal law, k_t = 2/7
// k_n: the tangential oscillation of a sphere's contact point, of mass
// 2/7 m, has the normal one's period). The tangential to normal force
// ratio is then k_t v_t / (k_n v_n) throughout a sticking contact, so
// - below v_t/v_n = 3.5 mu_p (the predicted angle of slip, atan(3.5 mu_p))
//   the contact sticks in every step and the contact point's tangential
//   velocity reverses: v_t' = v_t - 4/7 v_t, w' = -10/7 v_t / R;
// - above it, it slips;
// - above 7 mu_p it slides throughout: the tangential impulse is mu_p times
//   the normal one, 2 m v_n, so v_t' = v_t - 2 mu_p v_n, w' = -5 mu_p v_n / R.
// Tolerance 1e-3 of the impact speed (2000 steps per contact; measured
// errors below 1e-5). Without the partial first step of the spring
// (contact.h), the sticking impact at 3.4 mu_p slid in its first step.
TEST(Contacts, ObliqueImpactSticksOrSlidesAtThePredictedAngle)
{
  const double mu = 0.3, R = 0.5;
  {
    const Impact stick = oblique_impact(3.4 * mu, mu);
    const double v_t   = 3.4 * mu;
    EXPECT_FALSE(stick.slid);
    EXPECT_NEAR(stick.normal_velocity, 1., 1e-3);
    EXPECT_NEAR(stick.tangential_velocity, 3. / 7. * v_t, 1e-3);
    EXPECT_NEAR(stick.spin * R, -10. / 7. * v_t, 1e-3);
    // the contact point leaves at minus the velocity it came with
    EXPECT_NEAR(stick.tangential_velocity + stick.spin * R, -v_t, 1e-3);
  }
  EXPECT_TRUE(oblique_impact(3.6 * mu, mu).slid);
  {
    const double v_t   = 10. * mu;
    const Impact slide = oblique_impact(v_t, mu);
    EXPECT_TRUE(slide.slid);
    EXPECT_NEAR(slide.normal_velocity, 1., 1e-3);
    EXPECT_NEAR(slide.tangential_velocity, v_t - 2. * mu, 1e-3);
    EXPECT_NEAR(slide.spin * R, -5. * mu, 1e-3);
  }
}

namespace
{
  /**
   * The rms over 32 phases (the position of the contact's start within a
   * step) of the relative energy error of one oblique, frictionless,
   * undamped collision of two grains, at @p steps steps per (linear) contact
   * time.
   */
  template <int dim>
  double collision_energy_error(const unsigned int steps, const ContactLaw::Type type)
  {
    double sum = 0.;
    for (unsigned int phase = 0; phase < 32; ++phase)
      {
        GrainSettings s = unit_grains(1e4, 0., dim);
        s.law.type      = type;
        s.law.friction  = 0.;
        // a time step not commensurate with the contact: the entry and exit
        // phases differ (with t_c / dt an integer their errors cancel)
        s.time_step = 0.0222 / steps;
        GranularSystem<dim>     grains(s);
        std::array<double, dim> a{}, b{}, va{}, vb{};
        a.fill(5.);
        b.fill(5.);
        b[0]  = 6.01 + 0.0007 * phase;
        b[1]  = 5.2;
        va[0] = 0.5, va[1] = 0.1;
        vb[0] = -0.5, vb[1] = -0.1;
        grains.add_grain(a, 0.5, va);
        grains.add_grain(b, 0.5, vb);
        grains.initialize();
        const double start = grains.kinetic_energy() + grains.elastic_energy();
        const auto   n     = static_cast<unsigned int>(std::lround(0.3 / s.time_step));
        for (unsigned int k = 0; k < n; ++k)
          grains.step();
        const double e = (grains.kinetic_energy() + grains.elastic_energy() - start) / start;
        sum += e * e;
      }
    return std::sqrt(sum / 32.);
  }
} // namespace

// Without damping and friction the energy of a collision is conserved to
// the integrator's order, which the force's smoothness sets: velocity
// Verlet is of second order for a smooth force, but the linear law's
// force k_n max(delta, 0) has a kink at delta = 0, and the step that
// straddles it makes an error of first order in dt (rms over the phase of
// the kink within the step; the same in a one-dimensional leapfrog with
// that force). Hertz's force ~ delta^(3/2) has a continuous derivative:
// the error falls faster. Asserted from 40 to 320 steps per contact:
// linear order 0.8 to 1.3 (measured 0.87), Hertz above 2 (measured 2.2),
// in 2D and 3D.
TEST(Contacts, EnergyIsConservedToTheIntegratorsOrderWithoutDamping)
{
  for (const auto type : {ContactLaw::Type::linear, ContactLaw::Type::hertz})
    for (const unsigned int dim : {2u, 3u})
      {
        double error[2];
        for (unsigned int k = 0; k < 2; ++k)
          error[k] = dim == 2 ? collision_energy_error<2>(40u << (3 * k), type)
                              : collision_energy_error<3>(40u << (3 * k), type);
        const double order = std::log2(error[0] / error[1]) / 3.;
        std::cout << (type == ContactLaw::Type::linear ? "linear" : "hertz") << ", " << dim
                  << "D: energy error " << error[0] << " at 40 and " << error[1]
                  << " at 320 steps per contact, order " << order << std::endl;
        if (type == ContactLaw::Type::linear)
          {
            EXPECT_GT(order, 0.8);
            EXPECT_LT(order, 1.3);
          }
        else
          EXPECT_GT(order, 2.);
        EXPECT_LT(error[1], 1e-4);
      }
}

namespace
{
  /// Grains of diameter 0.9..1.1 on a lattice of spacing 1.05 with random
  /// velocities in a box of @p per_axis spacings, frictional and damped.
  template <int dim>
  GranularSystem<dim> lattice_of_grains(GrainSettings s, const unsigned int per_axis)
  {
    const double spacing = 1.05;
    for (unsigned int d = 0; d < 3; ++d)
      s.box_lengths[d] = per_axis * spacing;
    GranularSystem<dim>                    grains(s);
    std::mt19937                           random(11);
    std::uniform_real_distribution<double> u(-1., 1.);
    for (unsigned int k = 0; k < std::pow(per_axis, dim); ++k)
      {
        std::array<double, dim> x, v;
        unsigned int            rest = k;
        for (unsigned int d = 0; d < dim; ++d)
          {
            x[d] = (rest % per_axis + 0.5) * spacing;
            v[d] = u(random);
            rest /= per_axis;
          }
        grains.add_grain(x, 0.5 + 0.05 * u(random), v, {{0., 0., u(random)}});
      }
    // no net momentum: under Lees-Edwards shear the momentum relative to
    // the profile changes at shear_rate P_y
    for (unsigned int d = 0; d < dim; ++d)
      {
        double p = 0., m = 0.;
        for (unsigned int i = 0; i < grains.n_grains(); ++i)
          p += grains.mass[i] * grains.velocity[dim * i + d], m += grains.mass[i];
        for (unsigned int i = 0; i < grains.n_grains(); ++i)
          grains.velocity[dim * i + d] -= p / m;
      }
    grains.initialize();
    return grains;
  }

  GrainSettings sheared_grains(const unsigned int dim)
  {
    GrainSettings s          = unit_grains(2e5, 50., dim);
    s.law.tangential_damping = 25.;
    s.shear_rate             = 1.;
    s.time_step              = s.law.contact_time(0.5) / 50.;
    // blocks of 8 grains: most pairs join two blocks, and each thread takes
    // several, so the blocks' order of the sums is what the tests exercise
    s.summation_block = 8;
    // renumbered every 100 steps: the skin, threads, momentum and checkpoint
    // tests hold across the renumbering too
    s.sort_interval = 100;
    return s;
  }
} // namespace

// The neighbour list's skin and the thread count change how pairs are
// found and summed, not the result: the same trajectory bit for bit after
// 2000 steps of a sheared, frictional, damped packing (Lees-Edwards), in
// 2D and 3D. The pairs are listed in (i, j) order and summed block by block
// of grains (a pair whose grains lie in two blocks after the blocks), each
// grain in the list's order, so a pair listed but not touching adds exact
// zeros and the threads, which take whole blocks, do not change the order.
TEST(Contacts, SkinAndThreadsDoNotChangeTheTrajectory)
{
  auto check = [](auto reference, auto other, const unsigned int steps) {
    for (unsigned int k = 0; k < steps; ++k)
      {
        reference.step();
        other.step();
      }
    EXPECT_GT(reference.n_contacts(), 0u);
    unsigned int different = 0;
    for (std::size_t k = 0; k < reference.position.size(); ++k)
      different += reference.position[k] != other.position[k];
    for (std::size_t k = 0; k < reference.spin.size(); ++k)
      different += reference.spin[k][2] != other.spin[k][2];
    EXPECT_EQ(different, 0u);
    return std::make_pair(reference.n_builds(), other.n_builds());
  };
  for (const unsigned int dim : {2u, 3u})
    {
      GrainSettings wide = sheared_grains(dim), two = sheared_grains(dim);
      wide.skin              = 1.;
      two.threads            = 2;
      two.parallel_threshold = 0; // two threads even on these few grains

      const unsigned int n = dim == 2 ? 12 : 6;
      const auto         builds =
        dim == 2
                  ? check(lattice_of_grains<2>(sheared_grains(2), n), lattice_of_grains<2>(wide, n), 2000)
                  : check(lattice_of_grains<3>(sheared_grains(3), n), lattice_of_grains<3>(wide, n), 2000);
      EXPECT_GT(builds.first, builds.second); // the thin skin rebuilds more often
      if (dim == 2)
        check(lattice_of_grains<2>(sheared_grains(2), n), lattice_of_grains<2>(two, n), 2000);
      else
        check(lattice_of_grains<3>(sheared_grains(3), n), lattice_of_grains<3>(two, n), 2000);
    }
}

// Renumbering the grains in the cells' order changes only the order of the
// sums: after 300 steps of the sheared packing (renumbered at steps 100, 200
// and 300), every grain, found by the number it was added with, is where the
// run that never renumbers has it, with the same velocity and spin, to 1e-12
// (measured 2.1e-14: round-off, as the two runs' sums differ in their order
// only). The pairs that the renumbering turns round
// keep their springs with the sign flipped; without the flip the grains
// are 0.10 apart.
TEST(Contacts, RenumberingTheGrainsKeepsEveryTrajectory)
{
  GrainSettings sorted = sheared_grains(3), plain = sheared_grains(3);
  plain.sort_interval = 0;
  GranularSystem<3> a = lattice_of_grains<3>(sorted, 6);
  GranularSystem<3> b = lattice_of_grains<3>(plain, 6);
  for (unsigned int k = 0; k < 300; ++k)
    {
      a.step();
      b.step();
    }
  EXPECT_GT(a.n_contacts(), 0u);
  unsigned int moved = 0;
  double       worst = 0.;
  for (unsigned int p = 0; p < a.n_grains(); ++p)
    {
      const unsigned int q = a.id[p];
      moved += q != p;
      EXPECT_EQ(b.id[q], q);
      for (unsigned int d = 0; d < 3; ++d)
        {
          worst = std::max(worst, std::abs(a.position[3 * p + d] - b.position[3 * q + d]));
          worst = std::max(worst, std::abs(a.velocity[3 * p + d] - b.velocity[3 * q + d]));
          worst = std::max(worst, std::abs(a.spin[p][d] - b.spin[q][d]));
        }
    }
  EXPECT_GT(moved, a.n_grains() / 2); // the sheared lattice was renumbered
  EXPECT_LT(worst, 1e-12);
}

// Contacts are equal and opposite and the Lees-Edwards images carry the
// velocity jump, so the momentum relative to the shear profile (which
// changes at shear_rate P_y: P_y = 0 here) is conserved to round-off in a sheared periodic packing
// (no gravity, no walls): |P(t) - P(0)| below 1e-12 of sum m |v| after 2000 steps.
TEST(Contacts, MomentumIsConservedUnderLeesEdwardsShear)
{
  GranularSystem<3> grains   = lattice_of_grains<3>(sheared_grains(3), 6);
  auto              momentum = [&]() {
    std::array<double, 4> p{}; // x, y, z, scale
    for (unsigned int i = 0; i < grains.n_grains(); ++i)
      for (unsigned int d = 0; d < 3; ++d)
        {
          double v = grains.velocity[3 * i + d];
          if (d == 0) // relative to the shear profile
            v -= grains.get_settings().shear_rate *
                 (grains.position[3 * i + 1] - 0.5 * grains.get_settings().box_lengths[1]);
          p[d] += grains.mass[i] * v;
          p[3] += grains.mass[i] * std::abs(v);
        }
    return p;
  };
  const auto   start = momentum();
  unsigned int most  = 0;
  for (unsigned int k = 0; k < 2000; ++k)
    {
      grains.step();
      most = std::max(most, grains.n_contacts());
    }
  const auto end = momentum();
  EXPECT_GT(most, 10u);
  for (unsigned int d = 0; d < 3; ++d)
    EXPECT_LT(std::abs(end[d] - start[d]), 1e-12 * start[3]) << "component " << d;
}

// A state saved and loaded into a fresh system continues bit for bit,
// tangential histories included.
TEST(Contacts, CheckpointContinuesBitForBit)
{
  GranularSystem<2> grains = lattice_of_grains<2>(sheared_grains(2), 12);
  for (unsigned int k = 0; k < 500; ++k)
    grains.step();
  std::stringstream saved;
  grains.save(saved);
  GranularSystem<2> copy = lattice_of_grains<2>(sheared_grains(2), 12);
  copy.load(saved);
  for (unsigned int k = 0; k < 1000; ++k)
    {
      grains.step();
      copy.step();
    }
  EXPECT_GT(grains.n_contacts(), 0u);
  for (std::size_t k = 0; k < grains.position.size(); ++k)
    ASSERT_EQ(grains.position[k], copy.position[k]) << k;
}

// Contacts far too soft for the impact speed: the overlap passes half a
// diameter and instability() names the grain and its position.
TEST(Contacts, ABlownUpContactIsReported)
{
  GrainSettings s = unit_grains(10., 0., 3);
  s.time_step     = 1e-3;
  GranularSystem<3> grains(s);
  grains.add_grain({{5., 5., 5.}}, 0.5, {{5., 0., 0.}});
  grains.add_grain({{6.01, 5., 5.}}, 0.5, {{-5., 0., 0.}});
  grains.initialize();
  std::string where;
  for (unsigned int k = 0; k < 1000 && where.empty(); ++k)
    {
      grains.step();
      where = grains.instability();
    }
  EXPECT_NE(where.find("the contact force blew up: grain 0 at ("), std::string::npos) << where;
  EXPECT_GT(grains.largest_overlap(), 0.5);
}

// A velocity or spin that is not finite is found in the kick that ends the
// step, and instability() names the grain by the index it was added with.
TEST(Contacts, AValueThatIsNotFiniteIsReported)
{
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()})
    for (const bool in_spin : {false, true})
      {
        GranularSystem<3> grains(unit_grains(10., 0., 3));
        for (unsigned int k = 0; k < 4; ++k)
          grains.add_grain({{1. + 2. * k, 5., 5.}}, 0.5);
        grains.initialize();
        grains.step();
        EXPECT_EQ(grains.instability(), "");
        if (in_spin)
          grains.spin[2][0] = bad;
        else
          grains.velocity[3 * 2 + 1] = bad;
        grains.step();
        const std::string where = grains.instability();
        EXPECT_NE(where.find("grain 2 has a value that is not finite"), std::string::npos)
          << bad << (in_spin ? " in the spin: " : " in the velocity: ") << where;
      }
}
