#pragma once

#include <micropolar/particles/rigid_body.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace micropolar::particles
{
  /**
   * The soft-sphere contact law between two solid particles (model.md 7;
   * Cundall and Strack 1979, Silbert et al. 2001), the same algebra as
   * LAMMPS's gran/hooke/history and gran/hertz/history so that the two codes
   * can be run on identical work:
   * - normal: f_n = (k_n delta - gamma_n m_eff v_n) n, delta the overlap,
   *   m_eff = m_i m_j / (m_i + m_j), v_n = (v_i - v_j) . n, n from j to i;
   * - tangential: the spring k_t xi on the history xi of the tangential
   *   displacement at the contact point plus the damping gamma_t m_eff v_t,
   *   capped by Coulomb's |f_t| <= mu_p |f_n| (the spring is then reset to
   *   the cap, so that it does not store more than the cap);
   * - Hertz-Mindlin: the same with k_n, k_t, gamma_n, gamma_t multiplied
   *   by sqrt(delta R_eff), R_eff = R_i R_j / (R_i + R_j);
   * - rolling resistance (optional): a torque -mu_r R_eff |f_n| w_r / |w_r|
   *   against the relative rolling w_r = w_i - w_j, regularized below the
   *   rolling rate w_0 (the torque grows linearly there): a Coulomb-like
   *   cap on rolling.
   * A wall is a particle of infinite mass and radius: m_eff = m_i, R_eff =
   * R_i.
   * In the step in which a contact begins, the spring is stretched only
   * over the part of the step spent in contact, delta / |v_n| (LAMMPS
   * stretches it over the whole step): otherwise the first step's
   * tangential force is k_t v_t dt against a normal force k_n delta with
   * delta anywhere in (0, v_n dt), and a contact that sticks slides in its
   * first step.
   */
  struct ContactLaw
  {
    enum class Type
    {
      linear, ///< linear spring-dashpot (Hooke)
      hertz   ///< Hertz-Mindlin: stiffness and damping times sqrt(delta R_eff)
    };
    Type   type                 = Type::linear;
    double normal_stiffness     = 2e5; ///< k_n
    double normal_damping       = 50.; ///< gamma_n (a rate: damping per unit reduced mass)
    double tangential_stiffness = 2e5 * 2. / 7.; ///< k_t
    double tangential_damping   = 25.;           ///< gamma_t
    double friction             = 0.5;           ///< mu_p
    double rolling_friction     = 0.;            ///< mu_r (0: no rolling resistance)
    double rolling_rate         = 1e-3;          ///< w_0 of the regularized rolling torque

    /// The law's name (linear or hertz).
    std::string name() const { return type == Type::linear ? "linear" : "hertz"; }

    /**
     * The duration of a head-on collision of the linear law with reduced
     * mass @p reduced_mass: pi / sqrt(k_n/m_eff - gamma_n^2/4) (infinite if
     * overdamped).
     */
    double contact_time(double reduced_mass) const;

    /// The normal restitution of the linear law, exp(-gamma_n t_c / 2).
    double restitution(double reduced_mass) const;
  };

  /// What a contact pair carries from step to step: the tangential spring.
  struct ContactHistory
  {
    Vector3 displacement{}; ///< xi, in the tangent plane of the contact
    bool    active = false; ///< the contact existed at the end of the last step
  };

  /// The force and torques of one contact.
  struct ContactForce
  {
    Vector3 force{};          ///< on i (the opposite acts on j)
    Vector3 torque_i{};       ///< on i about its centre
    Vector3 torque_j{};       ///< on j about its centre
    double  normal_force = 0; ///< |f_n| (>= 0: a repulsive contact; the law lets damping pull)
    double  overlap      = 0; ///< R_i + R_j - |x_i - x_j| (R_i - distance for a wall)
    bool    sliding      = false;
  };

  /**
   * The contact force between particle i (radius @p radius_i, velocity
   * @p velocity_i, angular velocity @p spin_i) and j, with @p separation =
   * x_i - x_j (minimum image) of length below R_i + R_j; advances the
   * tangential history over @p dt. A wall is j with @p radius_j infinite
   * (separation the distance to the wall along its normal) and
   * @p reduced_mass = m_i.
   */
  [[gnu::always_inline]] inline ContactForce contact_force(const ContactLaw &law,
                                                           const Vector3    &separation,
                                                           const double      radius_i,
                                                           const double      radius_j,
                                                           const Vector3    &velocity_i,
                                                           const Vector3    &velocity_j,
                                                           const Vector3    &spin_i,
                                                           const Vector3    &spin_j,
                                                           const double      reduced_mass,
                                                           const double      dt,
                                                           ContactHistory   &history)
  {
    ContactForce  result;
    const double  distance = std::sqrt(dot(separation, separation));
    const bool    wall     = std::isinf(radius_j);
    const double  overlap  = wall ? radius_i - distance : radius_i + radius_j - distance;
    const double  inverse  = 1. / distance;
    const Vector3 normal{
      {separation[0] * inverse, separation[1] * inverse, separation[2] * inverse}};
    const double effective_radius = wall ? radius_i : radius_i * radius_j / (radius_i + radius_j);
    const double hertz            = law.type == ContactLaw::Type::hertz
                                      ? std::sqrt(std::max(overlap, 0.) * effective_radius)
                                      : 1.;

    // relative velocity of the contact point of i with respect to that of j
    Vector3      relative{{velocity_i[0] - velocity_j[0],
                           velocity_i[1] - velocity_j[1],
                           velocity_i[2] - velocity_j[2]}};
    const double normal_velocity = dot(relative, normal);
    Vector3      arms{{radius_i * spin_i[0], radius_i * spin_i[1], radius_i * spin_i[2]}};
    if (!wall)
      for (unsigned int d = 0; d < 3; ++d)
        arms[d] += radius_j * spin_j[d];
    const Vector3 rolling = cross(arms, normal);
    Vector3       tangential_velocity;
    for (unsigned int d = 0; d < 3; ++d)
      tangential_velocity[d] = relative[d] - normal_velocity * normal[d] - rolling[d];

    // normal force
    const double normal_magnitude = hertz * (law.normal_stiffness * overlap -
                                             law.normal_damping * reduced_mass * normal_velocity);
    for (unsigned int d = 0; d < 3; ++d)
      result.force[d] = normal_magnitude * normal[d];
    result.normal_force = std::abs(normal_magnitude);
    result.overlap      = overlap;

    // tangential spring: advance the history, keep it in the tangent plane
    // with its length (the contact frame turns with the pair)
    Vector3 &xi = history.displacement;
    {
      const double length2 = dot(xi, xi);
      const double along   = dot(xi, normal);
      for (unsigned int d = 0; d < 3; ++d)
        xi[d] -= along * normal[d];
      const double projected2 = dot(xi, xi);
      if (projected2 > 0.)
        {
          const double scale = std::sqrt(length2 / projected2);
          for (unsigned int d = 0; d < 3; ++d)
            xi[d] *= scale;
        }
      // a new contact began within the step, delta / |v_n| before its end
      const double in_contact =
        history.active || normal_velocity >= 0. ? dt : std::min(dt, overlap / -normal_velocity);
      for (unsigned int d = 0; d < 3; ++d)
        xi[d] += tangential_velocity[d] * in_contact;
      history.active = true;
    }
    const double k_t = hertz * law.tangential_stiffness;
    const double c_t = hertz * law.tangential_damping * reduced_mass;
    Vector3      tangential;
    for (unsigned int d = 0; d < 3; ++d)
      tangential[d] = -k_t * xi[d] - c_t * tangential_velocity[d];
    const double magnitude = std::sqrt(dot(tangential, tangential));
    const double cap       = law.friction * result.normal_force;
    if (magnitude > cap)
      {
        // Coulomb: the force at the cap, the spring holding what the cap allows
        const double scale = magnitude > 0. ? cap / magnitude : 0.;
        for (unsigned int d = 0; d < 3; ++d)
          {
            tangential[d] *= scale;
            xi[d] = k_t > 0. ? -(tangential[d] + c_t * tangential_velocity[d]) / k_t : 0.;
          }
        result.sliding = true;
      }
    for (unsigned int d = 0; d < 3; ++d)
      result.force[d] += tangential[d];

    // torques of the tangential force at the contact point: i's contact
    // point is at -R_i n from its centre, j's at +R_j n
    const Vector3 moment = cross(normal, tangential); // n x f_t
    for (unsigned int d = 0; d < 3; ++d)
      {
        result.torque_i[d] = -radius_i * moment[d];
        result.torque_j[d] = wall ? 0. : -radius_j * moment[d];
      }

    // rolling resistance against the relative rolling w_i - w_j
    if (law.rolling_friction > 0.)
      {
        Vector3 roll = spin_i;
        if (!wall)
          for (unsigned int d = 0; d < 3; ++d)
            roll[d] -= spin_j[d];
        const double rate  = std::sqrt(dot(roll, roll));
        const double limit = law.rolling_friction * effective_radius * result.normal_force;
        const double scale = limit / std::max(rate, law.rolling_rate);
        for (unsigned int d = 0; d < 3; ++d)
          {
            result.torque_i[d] -= scale * roll[d];
            if (!wall)
              result.torque_j[d] += scale * roll[d];
          }
      }
    return result;
  }
} // namespace micropolar::particles
