#include <micropolar/particles/contact.h>

#include <cmath>
#include <limits>

namespace micropolar::particles
{
  namespace
  {
    double dot(const Vector3 &a, const Vector3 &b)
    {
      return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    }

    Vector3 cross(const Vector3 &a, const Vector3 &b)
    {
      return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
    }
  } // namespace

  double ContactLaw::contact_time(const double reduced_mass) const
  {
    const double w2 = normal_stiffness / reduced_mass - 0.25 * normal_damping * normal_damping;
    return w2 > 0. ? M_PI / std::sqrt(w2) : std::numeric_limits<double>::infinity();
  }

  double ContactLaw::restitution(const double reduced_mass) const
  {
    return std::exp(-0.5 * normal_damping * contact_time(reduced_mass));
  }

  ContactForce contact_force(const ContactLaw &law,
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
