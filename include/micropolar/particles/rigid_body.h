#pragma once

#include <micropolar/particles/matrix_viscosity.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace micropolar::particles
{
  /// 3-vectors and 3 x 3 matrices (row-major) of the rigid-body algebra.
  using Vector3 = std::array<double, 3>;
  using Matrix3 = std::array<double, 9>;

  inline double dot(const Vector3 &a, const Vector3 &b)
  {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  }

  inline Vector3 cross(const Vector3 &a, const Vector3 &b)
  {
    return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
  }

  /**
   * A suspended rigid particle (a disk in 2D, a sphere in 3D): the lattice
   * particles it was cut from move with its translation and rotation. The
   * rotation is held as a matrix (body to space frame) and the rotational
   * state as the angular momentum; the angular velocity follows from the
   * body-frame inertia tensor, omega = R I^-1 R^T L. In 2D the same algebra
   * runs with z = 0 offsets, the torque and the spin then lie along z.
   */
  template <int dim>
  struct RigidBody
  {
    std::vector<unsigned int> members; ///< indices of the member particles
    std::vector<double>       offsets; ///< member offsets from the centre, body frame, dim each
    std::array<double, dim>   centre{}, velocity{};
    Vector3                   angular_momentum{}, angular_velocity{};
    Matrix3                   rotation{{1., 0., 0., 0., 1., 0., 0., 0., 1.}};
    Matrix3                   inverse_inertia{}; ///< body frame
    double                    mass = 0., radius = 0.;
    /// held at rest (an obstacle of a rough base): it neither moves nor
    /// turns, and its contacts and lubrication treat it as of infinite mass
    bool frozen = false;

    /// Sets mass, centre, offsets and inertia from the members' positions
    /// (all of mass @p particle_mass, minimum image already taken).
    void set_members(const std::vector<unsigned int> &indices,
                     const std::vector<double>       &positions,
                     double                           particle_mass);

    /// The space-frame arm R o_k of member k (z = 0 in 2D).
    Vector3 arm(unsigned int k) const;

    /// omega = R I^-1 R^T L.
    void update_angular_velocity();

    /// Sets the angular velocity (and the angular momentum that goes with it).
    void set_angular_velocity(const Vector3 &omega);

    /// Rotates by the angle |omega| dt about omega (exact for a constant spin).
    void rotate(double dt);

    /// Adds an impulse @p J applied at @p arm from the centre.
    void apply_impulse(const Vector3 &J, const Vector3 &arm);

    /// The velocity change at @p arm per unit impulse along @p t applied at
    /// @p arm, projected on @p t (1/m + t.(I^-1 (arm x t)) x arm).
    double inverse_mass_along(const Vector3 &t, const Vector3 &arm) const;

    /// The space-frame inverse inertia R I^-1 R^T.
    Matrix3 space_inverse_inertia() const;
  };

  /**
   * The lubrication correction between nearby rigid bodies: the analytic
   * near-contact resistance that the particle resolution cannot produce in
   * a gap narrower than a few lattice spacings. For a gap h below the
   * cut-off h_c the pair feels F = -c_n(h) U_n n - c_t(h) V_t, with U_n the
   * normal and V_t the tangential relative velocity of the surfaces at the
   * middle of the gap and c(h) = c_analytic(max(h, h_min)) - c_analytic(h_c)
   * (continuous at h_c, bounded at contact). Spheres (3D, Kim and Karrila
   * 1991): c_n = 6 pi eta R*^2 / h, c_t = 6 pi eta R_i 4 beta (2 + beta +
   * 2 beta^2) / (15 (1 + beta)^3) ln(1/h), R* = R_i R_j / (R_i + R_j), beta
   * = R_j / R_i. Disks (2D, per unit length, Reynolds lubrication of two
   * cylinders): c_n = 3 pi eta / 2 (2 R* / h)^(3/2), c_t = pi eta (2 R* /
   * h)^(1/2). doc/sdpd.md derives the 2D forms.
   */
  struct LubricationSettings
  {
    bool   enabled     = false;
    double cutoff_gap  = 1.;   ///< h_c: the correction acts in gaps below it
    double minimum_gap = 0.01; ///< h_min: the resistance is held at its value there
  };

  /// The resistance coefficients (normal, tangential) of a pair at gap @p h
  /// in a fluid of shear viscosity @p viscosity.
  template <int dim>
  std::array<double, 2> lubrication_coefficients(const LubricationSettings &settings,
                                                 double                     viscosity,
                                                 double                     radius_i,
                                                 double                     radius_j,
                                                 double                     gap);

  /**
   * The lubrication correction of one pair at gap @p gap over @p dt: the
   * resistances of lubrication_coefficients (with the matrix viscosity at
   * the gap's shear rate |surface velocity| / max(h, h_min) when @p matrix
   * is not Newtonian), then the normal relative velocity @p relative . @p n
   * decays by 1/(1 + c_n k dt) and the tangential part of the surfaces'
   * relative velocity (@p surface_velocity(), evaluated after the normal
   * impulse) by 1/(1 + c_t k dt), k the pair's inverse mass along each.
   * @p b is the other body, of radius @p radius_b, or nullptr for an
   * obstacle of infinite mass (a frozen sphere); @p n is the unit vector
   * from a to b and the arms reach the middle of the gap. Applies the
   * impulses and returns the one on @p a.
   */
  template <int dim, typename SurfaceVelocity>
  Vector3 lubricate_pair(RigidBody<dim>            &a,
                         RigidBody<dim>            *b,
                         const double               radius_b,
                         const double               gap,
                         const LubricationSettings &settings,
                         const double               viscosity,
                         const MatrixViscosity     *matrix,
                         const Vector3             &relative,
                         const SurfaceVelocity     &surface_velocity,
                         const Vector3             &n,
                         const Vector3             &arm_a,
                         const Vector3             &arm_b,
                         const double               dt)
  {
    double eta = viscosity;
    if (matrix && !matrix->newtonian()) // the matrix at the gap's shear rate
      {
        const Vector3 surface = surface_velocity();
        eta                   = matrix->viscosity(
          viscosity, std::sqrt(dot(surface, surface)) / std::max(gap, settings.minimum_gap));
      }
    const auto c = lubrication_coefficients<dim>(settings, eta, a.radius, radius_b, gap);
    Vector3    total{};
    auto       push = [&](const double change, const double k, const Vector3 &along) {
      Vector3 J{};
      for (unsigned int d = 0; d < 3; ++d)
        J[d] = -change / k * along[d], total[d] += J[d];
      a.apply_impulse(J, arm_a);
      if (b)
        {
          for (auto &x : J)
            x = -x;
          b->apply_impulse(J, arm_b);
        }
    };
    {
      const double U = dot(relative, n), k = 1. / a.mass + (b ? 1. / b->mass : 0.);
      push(U * (1. - 1. / (1. + c[0] * k * dt)), k, n); // U - U'
    }
    const Vector3 surface = surface_velocity();
    const double  normal  = dot(surface, n);
    Vector3       t{};
    for (unsigned int d = 0; d < 3; ++d)
      t[d] = surface[d] - normal * n[d];
    const double V = std::sqrt(dot(t, t));
    if (V > 0. && c[1] > 0.)
      {
        for (auto &x : t)
          x /= V;
        const double k =
          a.inverse_mass_along(t, arm_a) + (b ? b->inverse_mass_along(t, arm_b) : 0.);
        push(V * (1. - 1. / (1. + c[1] * k * dt)), k, t);
      }
    return total;
  }

  /**
   * The mean force of one pair of bodies over the last step (lubrication
   * or contact): on body @p a from body @p b, along the branch r = x_a -
   * x_b (minimum image), with the torques on each about its centre; what
   * the coarse-graining of an SDPD state takes from the bodies' pairs.
   */
  struct BodyPairForce
  {
    unsigned int a = 0, b = 0;
    Vector3      branch{}, force{}, torque_a{}, torque_b{};
  };

  /**
   * Applies the lubrication correction to all pairs of @p bodies over a
   * time @p dt, pair by pair (a Shardlow-type splitting): each pair's normal
   * and tangential relative velocities decay implicitly, u' = u / (1 + c k
   * dt) with k the pair's inverse mass along the direction, so a pair never
   * overshoots however large c dt / m is (the singular 1/h of spheres and
   * h^-3/2 of disks are stable for any dt). Momentum and angular momentum
   * are conserved pair by pair (equal and opposite impulses at the middle
   * of the gap). The minimum image uses @p box with a Lees-Edwards
   * @p offset and velocity @p jump (y periodic unless @p walls). Adds the
   * pair virial sum r_ij (x) J_ij / dt to @p virial (dim x dim, row-major)
   * and, with @p pairs, each pair's force J_ij / dt and torques to it;
   * returns the smallest gap met. With a shear-thinning @p matrix the
   * resistances take its viscosity at the gap's shear rate, |relative
   * surface velocity| / max(h, h_min), of the step's start (@p viscosity
   * its zero-shear value).
   */
  template <int dim>
  double apply_lubrication(std::vector<RigidBody<dim>>   &bodies,
                           const LubricationSettings     &settings,
                           double                         viscosity,
                           const std::array<double, 3>   &box,
                           double                         offset,
                           double                         jump,
                           bool                           walls,
                           double                         dt,
                           std::array<double, dim * dim> &virial,
                           std::vector<BodyPairForce>    *pairs  = nullptr,
                           const MatrixViscosity         *matrix = nullptr);
} // namespace micropolar::particles

namespace micropolar::particles
{
  /**
   * A random placement of equal bodies (disks in 2D, spheres in 3D) of
   * @p radius filling the fraction @p fraction of the box @p box (count =
   * round(fraction V / V_body)): centres uniform at random from @p seed,
   * then overlaps removed by pushing every overlapping pair apart (minimum
   * image) until all surfaces are at least @p clearance apart; with
   * @p walls, centres stay at least radius + @p wall_clearance from y = 0
   * and y = L_y. Returns (x, y, z, radius) per body, z = 0 in 2D; throws
   * std::runtime_error if 20000 sweeps do not separate them (the fraction
   * is too close to the packing limit).
   */
  std::vector<std::array<double, 4>> random_body_placement(unsigned int                 dim,
                                                           const std::array<double, 3> &box,
                                                           double                       radius,
                                                           double                       fraction,
                                                           double                       clearance,
                                                           bool                         walls,
                                                           double        wall_clearance,
                                                           std::uint64_t seed);
} // namespace micropolar::particles
