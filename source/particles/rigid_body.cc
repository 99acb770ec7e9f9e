#include <micropolar/particles/rigid_body.h>
#include <micropolar/particles/sdpd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace micropolar::particles
{
  namespace
  {
    Vector3 times(const Matrix3 &A, const Vector3 &x)
    {
      Vector3 y{};
      for (unsigned int p = 0; p < 3; ++p)
        for (unsigned int q = 0; q < 3; ++q)
          y[p] += A[3 * p + q] * x[q];
      return y;
    }

    Matrix3 transpose(const Matrix3 &A)
    {
      Matrix3 T{};
      for (unsigned int p = 0; p < 3; ++p)
        for (unsigned int q = 0; q < 3; ++q)
          T[3 * p + q] = A[3 * q + p];
      return T;
    }

    Vector3 transpose_times(const Matrix3 &A, const Vector3 &x)
    {
      return times(transpose(A), x);
    }

    Matrix3 product(const Matrix3 &A, const Matrix3 &B)
    {
      Matrix3 C{};
      for (unsigned int p = 0; p < 3; ++p)
        for (unsigned int q = 0; q < 3; ++q)
          for (unsigned int k = 0; k < 3; ++k)
            C[3 * p + q] += A[3 * p + k] * B[3 * k + q];
      return C;
    }

    Matrix3 inverse(const Matrix3 &A)
    {
      const double det = A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
                         A[2] * (A[3] * A[7] - A[4] * A[6]);
      if (!(std::abs(det) > 0.))
        throw std::invalid_argument("a rigid body has a singular inertia tensor (too few members)");
      const Matrix3 C{{A[4] * A[8] - A[5] * A[7],
                       A[2] * A[7] - A[1] * A[8],
                       A[1] * A[5] - A[2] * A[4],
                       A[5] * A[6] - A[3] * A[8],
                       A[0] * A[8] - A[2] * A[6],
                       A[2] * A[3] - A[0] * A[5],
                       A[3] * A[7] - A[4] * A[6],
                       A[1] * A[6] - A[0] * A[7],
                       A[0] * A[4] - A[1] * A[3]}};
      Matrix3       inv{};
      for (unsigned int k = 0; k < 9; ++k)
        inv[k] = C[k] / det;
      return inv;
    }
  } // namespace

  template <int dim>
  void RigidBody<dim>::set_members(const std::vector<unsigned int> &indices,
                                   const std::vector<double>       &positions,
                                   const double                     particle_mass)
  {
    members = indices;
    mass    = particle_mass * members.size();
    centre  = {};
    for (std::size_t k = 0; k < members.size(); ++k)
      for (unsigned int d = 0; d < dim; ++d)
        centre[d] += positions[dim * k + d] / members.size();
    offsets.assign(dim * members.size(), 0.);
    Matrix3 inertia{};
    for (std::size_t k = 0; k < members.size(); ++k)
      {
        Vector3 o{};
        for (unsigned int d = 0; d < dim; ++d)
          o[d] = offsets[dim * k + d] = positions[dim * k + d] - centre[d];
        const double o2 = dot(o, o);
        for (unsigned int p = 0; p < 3; ++p)
          for (unsigned int q = 0; q < 3; ++q)
            inertia[3 * p + q] += particle_mass * ((p == q ? o2 : 0.) - o[p] * o[q]);
      }
    if (dim == 2) // the in-plane entries of a flat body do not enter its rotation
      inertia[0] = inertia[4] = inertia[8];
    inverse_inertia = inverse(inertia);
    rotation        = {{1., 0., 0., 0., 1., 0., 0., 0., 1.}};
    update_angular_velocity();
  }

  template <int dim>
  Vector3 RigidBody<dim>::arm(const unsigned int k) const
  {
    Vector3 o{};
    for (unsigned int d = 0; d < dim; ++d)
      o[d] = offsets[dim * k + d];
    return times(rotation, o);
  }

  template <int dim>
  Matrix3 RigidBody<dim>::space_inverse_inertia() const
  {
    return product(rotation, product(inverse_inertia, transpose(rotation)));
  }

  template <int dim>
  void RigidBody<dim>::update_angular_velocity()
  {
    angular_velocity =
      times(rotation, times(inverse_inertia, transpose_times(rotation, angular_momentum)));
    if (dim == 2)
      angular_velocity[0] = angular_velocity[1] = 0.;
  }

  template <int dim>
  void RigidBody<dim>::set_angular_velocity(const Vector3 &omega)
  {
    // L = R I R^T omega
    const Matrix3 inertia = inverse(inverse_inertia);
    angular_momentum      = times(rotation, times(inertia, transpose_times(rotation, omega)));
    update_angular_velocity();
  }

  template <int dim>
  void RigidBody<dim>::rotate(const double dt)
  {
    const double speed = std::sqrt(dot(angular_velocity, angular_velocity));
    const double angle = speed * dt;
    if (angle == 0.)
      return;
    Vector3 k{};
    for (unsigned int d = 0; d < 3; ++d)
      k[d] = angular_velocity[d] / speed;
    const double c = std::cos(angle), s = std::sin(angle);
    // Rodrigues: Q = c I + s [k]x + (1 - c) k k^T
    const Matrix3 Q{{c + (1 - c) * k[0] * k[0],
                     -s * k[2] + (1 - c) * k[0] * k[1],
                     s * k[1] + (1 - c) * k[0] * k[2],
                     s * k[2] + (1 - c) * k[1] * k[0],
                     c + (1 - c) * k[1] * k[1],
                     -s * k[0] + (1 - c) * k[1] * k[2],
                     -s * k[1] + (1 - c) * k[2] * k[0],
                     s * k[0] + (1 - c) * k[2] * k[1],
                     c + (1 - c) * k[2] * k[2]}};
    rotation = product(Q, rotation);
    update_angular_velocity();
  }

  template <int dim>
  void RigidBody<dim>::apply_impulse(const Vector3 &J, const Vector3 &at)
  {
    for (unsigned int d = 0; d < dim; ++d)
      velocity[d] += J[d] / mass;
    const Vector3 torque = cross(at, J);
    for (unsigned int d = 0; d < 3; ++d)
      angular_momentum[d] += torque[d];
    update_angular_velocity();
  }

  template <int dim>
  double RigidBody<dim>::inverse_mass_along(const Vector3 &t, const Vector3 &at) const
  {
    const Vector3 spin_change = times(space_inverse_inertia(), cross(at, t));
    return 1. / mass + dot(t, cross(spin_change, at));
  }

  template <int dim>
  std::array<double, 2> lubrication_coefficients(const LubricationSettings &s,
                                                 const double               viscosity,
                                                 const double               radius_i,
                                                 const double               radius_j,
                                                 const double               gap)
  {
    if (!s.enabled || gap >= s.cutoff_gap)
      return {{0., 0.}};
    const double h       = std::max(gap, s.minimum_gap);
    const double reduced = radius_i * radius_j / (radius_i + radius_j);
    const double eta     = viscosity;
    const double pi      = M_PI;
    if constexpr (dim == 3)
      {
        const double beta       = radius_j / radius_i;
        const double tangential = 6. * pi * eta * radius_i * 4. * beta *
                                  (2. + beta + 2. * beta * beta) / (15. * std::pow(1. + beta, 3));
        return {{6. * pi * eta * reduced * reduced * (1. / h - 1. / s.cutoff_gap),
                 tangential * std::log(s.cutoff_gap / h)}};
      }
    else
      {
        const double l = 2. * reduced;
        return {{1.5 * pi * eta * (std::pow(l / h, 1.5) - std::pow(l / s.cutoff_gap, 1.5)),
                 pi * eta * (std::sqrt(l / h) - std::sqrt(l / s.cutoff_gap))}};
      }
  }

  template <int dim>
  double apply_lubrication(std::vector<RigidBody<dim>>   &bodies,
                           const LubricationSettings     &settings,
                           const double                   viscosity,
                           const std::array<double, 3>   &box,
                           const double                   offset,
                           const double                   jump,
                           const bool                     walls,
                           const double                   dt,
                           std::array<double, dim * dim> &virial,
                           std::vector<BodyPairForce>    *pairs,
                           const MatrixViscosity         *matrix)
  {
    double smallest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < bodies.size(); ++i)
      for (std::size_t j = i + 1; j < bodies.size(); ++j)
        {
          auto  &a = bodies[i];
          auto  &b = bodies[j];
          double r[dim], v[dim];
          internal::separation<dim>(a.centre.data(),
                                    b.centre.data(),
                                    a.velocity.data(),
                                    b.velocity.data(),
                                    box,
                                    offset,
                                    jump,
                                    r,
                                    v,
                                    !walls);
          double distance = 0.;
          for (unsigned int d = 0; d < dim; ++d)
            distance += r[d] * r[d];
          distance         = std::sqrt(distance);
          const double gap = distance - a.radius - b.radius;
          if (a.frozen && b.frozen)
            continue; // the base's own bodies
          if (a.frozen)
            throw std::logic_error("apply_lubrication: a frozen body before a moving one");
          smallest = std::min(smallest, gap);
          if (!settings.enabled || gap >= settings.cutoff_gap)
            continue;
          // n from a to b; the arms reach the middle of the gap
          Vector3 n{}, relative{};
          for (unsigned int d = 0; d < dim; ++d)
            n[d] = -r[d] / distance, relative[d] = v[d];
          Vector3 arm_a{}, arm_b{};
          for (unsigned int d = 0; d < 3; ++d)
            {
              arm_a[d] = (a.radius + 0.5 * gap) * n[d];
              arm_b[d] = -(b.radius + 0.5 * gap) * n[d];
            }
          Vector3 image{}; // the Lees-Edwards velocity jump between the images
          for (unsigned int d = 0; d < dim; ++d)
            image[d] = v[d] - (a.velocity[d] - b.velocity[d]);
          // the surfaces' relative velocity at the middle of the gap
          // (translation, spin, image), now
          auto surface_velocity = [&]() {
            const Vector3 spin_a = cross(a.angular_velocity, arm_a),
                          spin_b = cross(b.angular_velocity, arm_b);
            Vector3 surface{};
            for (unsigned int d = 0; d < dim; ++d)
              surface[d] = a.velocity[d] - b.velocity[d] + image[d];
            for (unsigned int d = 0; d < 3; ++d)
              surface[d] += spin_a[d] - spin_b[d];
            return surface;
          };
          // a frozen body is an obstacle of infinite mass
          const Vector3 total = lubricate_pair<dim>(a,
                                                    b.frozen ? nullptr : &b,
                                                    b.radius,
                                                    gap,
                                                    settings,
                                                    viscosity,
                                                    matrix,
                                                    relative,
                                                    surface_velocity,
                                                    n,
                                                    arm_a,
                                                    arm_b,
                                                    dt);
          // the pair virial r_ab (x) F_a, F_a = J_a / dt
          for (unsigned int p = 0; p < dim; ++p)
            for (unsigned int q = 0; q < dim; ++q)
              virial[p * dim + q] += r[p] * total[q] / dt;
          if (pairs)
            {
              // every impulse acts at the middle of the gap
              BodyPairForce f;
              f.a = i, f.b = j;
              for (unsigned int d = 0; d < dim; ++d)
                f.branch[d] = r[d];
              for (unsigned int d = 0; d < 3; ++d)
                f.force[d] = total[d] / dt;
              f.torque_a = cross(arm_a, f.force);
              f.torque_b = cross(arm_b, f.force);
              for (auto &x : f.torque_b)
                x = -x;
              pairs->push_back(f);
            }
        }
    return smallest;
  }

  std::vector<std::array<double, 4>> random_body_placement(const unsigned int           dim,
                                                           const std::array<double, 3> &box,
                                                           const double                 radius,
                                                           const double                 fraction,
                                                           const double                 clearance,
                                                           const bool                   walls,
                                                           const double        wall_clearance,
                                                           const std::uint64_t seed)
  {
    double volume = 1.;
    for (unsigned int d = 0; d < dim; ++d)
      volume *= box[d];
    const double body_volume =
      dim == 2 ? M_PI * radius * radius : 4. / 3. * M_PI * radius * radius * radius;
    const unsigned int                 count = std::lround(fraction * volume / body_volume);
    std::mt19937_64                    generator(seed);
    std::uniform_real_distribution<>   uniform(0., 1.);
    std::vector<std::array<double, 4>> bodies(count);
    const double                       lowest = walls ? radius + wall_clearance : 0.,
                 highest                      = walls ? box[1] - lowest : box[1];
    for (auto &b : bodies)
      {
        for (unsigned int d = 0; d < dim; ++d)
          b[d] =
            d == 1 ? lowest + (highest - lowest) * uniform(generator) : box[d] * uniform(generator);
        b[3] = radius;
      }
    const double reach = 2. * radius + clearance;
    auto         put   = [&](std::array<double, 4> &b) {
      for (unsigned int d = 0; d < dim; ++d)
        if (d == 1 && walls)
          b[d] = std::clamp(b[d], lowest, highest);
        else
          b[d] -= box[d] * std::floor(b[d] / box[d]);
    };
    for (unsigned int sweep = 0; sweep < 20000; ++sweep)
      {
        bool separated = true;
        for (unsigned int i = 0; i < count; ++i)
          for (unsigned int j = i + 1; j < count; ++j)
            {
              double r[3] = {}, r2 = 0.;
              for (unsigned int d = 0; d < dim; ++d)
                {
                  r[d] = bodies[i][d] - bodies[j][d];
                  if (!(d == 1 && walls))
                    r[d] -= box[d] * std::round(r[d] / box[d]);
                  r2 += r[d] * r[d];
                }
              if (r2 >= reach * reach)
                continue;
              separated             = false;
              const double distance = std::sqrt(r2);
              // apart to a little beyond the reach, so the deficits do not shrink
              // geometrically into round-off
              const double push = 0.5 * (1.001 * reach - distance) / std::max(distance, 1e-12);
              const double along_x[3] = {1., 0., 0.}; // coincident centres: apart along x
              for (unsigned int d = 0; d < dim; ++d)
                {
                  const double step = distance > 1e-12 ? push * r[d] : 0.5 * reach * along_x[d];
                  bodies[i][d] += step;
                  bodies[j][d] -= step;
                }
              put(bodies[i]);
              put(bodies[j]);
            }
        if (separated)
          return bodies;
      }
    throw std::runtime_error("could not place " + std::to_string(count) + " bodies of radius " +
                             std::to_string(radius) + " without overlaps in 20000 sweeps");
  }

  template struct RigidBody<2>;
  template struct RigidBody<3>;
  template std::array<double, 2>
  lubrication_coefficients<2>(const LubricationSettings &, double, double, double, double);
  template std::array<double, 2>
  lubrication_coefficients<3>(const LubricationSettings &, double, double, double, double);
  template double apply_lubrication<2>(std::vector<RigidBody<2>> &,
                                       const LubricationSettings &,
                                       double,
                                       const std::array<double, 3> &,
                                       double,
                                       double,
                                       bool,
                                       double,
                                       std::array<double, 4> &,
                                       std::vector<BodyPairForce> *,
                                       const MatrixViscosity *);
  template double apply_lubrication<3>(std::vector<RigidBody<3>> &,
                                       const LubricationSettings &,
                                       double,
                                       const std::array<double, 3> &,
                                       double,
                                       double,
                                       bool,
                                       double,
                                       std::array<double, 9> &,
                                       std::vector<BodyPairForce> *,
                                       const MatrixViscosity *);
} // namespace micropolar::particles
