#include <micropolar/core/binary_io.h>
#include <micropolar/particles/magnetic_beads.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace micropolar::particles
{
  std::array<double, 2> rotne_prager_coefficients(const double r, const double a, const double eta)
  {
    if (r >= 2. * a)
      {
        const double c = 1. / (8. * M_PI * eta * r), q = a * a / (r * r);
        return {{c * (1. + 2. / 3. * q), c * (1. - 2. * q)}};
      }
    const double c = 1. / (6. * M_PI * eta * a);
    return {{c * (1. - 9. * r / (32. * a)), c * 3. * r / (32. * a)}};
  }

  template <int dim>
  MagneticBeads<dim>::MagneticBeads(const MagneticBeadSettings &settings)
      : settings(settings)
  {
  }

  template <int dim>
  unsigned int MagneticBeads<dim>::add_bead(const std::array<double, dim> &x)
  {
    position.insert(position.end(), x.begin(), x.end());
    return n_beads() - 1;
  }

  template <int dim>
  std::vector<double> MagneticBeads<dim>::forces(const std::vector<double> &x, const double t) const
  {
    const unsigned int    n = x.size() / dim;
    std::vector<double>   f(x.size(), 0.);
    const double          a = settings.radius, k = settings.contact_stiffness;
    const auto           &magnetic = settings.magnetic;
    const auto            b        = magnetic.direction(t);
    const double          m        = magnetic.moment(a);
    std::array<double, 3> moment{{m * b[0], m * b[1], m * b[2]}};
    const double          cutoff2 =
      magnetic.cutoff > 0. ? magnetic.cutoff * magnetic.cutoff : std::numeric_limits<double>::max();
    for (unsigned int i = 0; i < n; ++i)
      for (unsigned int j = i + 1; j < n; ++j)
        {
          std::array<double, 3> r{};
          double                r2 = 0.;
          for (unsigned int d = 0; d < dim; ++d)
            r[d] = x[dim * i + d] - x[dim * j + d], r2 += r[d] * r[d];
          std::array<double, 3> pair{};
          if (r2 <= cutoff2)
            pair = dipole_pair_force(moment, moment, r, magnetic.permeability);
          const double distance = std::sqrt(r2);
          if (distance < 2. * a)
            for (unsigned int d = 0; d < dim; ++d)
              pair[d] += k * (2. * a - distance) * r[d] / distance;
          for (unsigned int d = 0; d < dim; ++d)
            f[dim * i + d] += pair[d], f[dim * j + d] -= pair[d];
        }
    return f;
  }

  template <int dim>
  std::vector<double> MagneticBeads<dim>::mobility_times(const std::vector<double> &x,
                                                         const std::vector<double> &f) const
  {
    const unsigned int  n    = x.size() / dim;
    const double        self = 1. / settings.drag();
    std::vector<double> u(f.size());
    for (std::size_t q = 0; q < f.size(); ++q)
      u[q] = self * f[q];
    if (settings.mobility == MagneticBeadSettings::Mobility::free_draining)
      return u;
    for (unsigned int i = 0; i < n; ++i)
      for (unsigned int j = i + 1; j < n; ++j)
        {
          std::array<double, dim> e{};
          double                  r2 = 0.;
          for (unsigned int d = 0; d < dim; ++d)
            e[d] = x[dim * i + d] - x[dim * j + d], r2 += e[d] * e[d];
          const double r = std::sqrt(r2);
          for (unsigned int d = 0; d < dim; ++d)
            e[d] /= r;
          const auto [A, B] = rotne_prager_coefficients(r, settings.radius, settings.viscosity);
          double ef_j = 0., ef_i = 0.;
          for (unsigned int d = 0; d < dim; ++d)
            ef_j += e[d] * f[dim * j + d], ef_i += e[d] * f[dim * i + d];
          for (unsigned int d = 0; d < dim; ++d)
            {
              u[dim * i + d] += A * f[dim * j + d] + B * e[d] * ef_j;
              u[dim * j + d] += A * f[dim * i + d] + B * e[d] * ef_i;
            }
        }
    return u;
  }

  template <int dim>
  void MagneticBeads<dim>::step()
  {
    const double dt = settings.time_step, t = time();
    const auto   u0        = mobility_times(position, forces(position, t));
    auto         predicted = position;
    for (std::size_t q = 0; q < position.size(); ++q)
      predicted[q] += dt * u0[q];
    const auto u1 = mobility_times(predicted, forces(predicted, t + dt));
    for (std::size_t q = 0; q < position.size(); ++q)
      position[q] += 0.5 * dt * (u0[q] + u1[q]);
    ++step_count;
  }

  template <int dim>
  std::vector<std::array<double, 3>> MagneticBeads<dim>::centres() const
  {
    std::vector<std::array<double, 3>> c(n_beads(), std::array<double, 3>{});
    for (unsigned int i = 0; i < n_beads(); ++i)
      for (unsigned int d = 0; d < dim; ++d)
        c[i][d] = position[dim * i + d];
    return c;
  }

  template <int dim>
  std::vector<double> MagneticBeads<dim>::velocities() const
  {
    return mobility_times(position, forces(position, time()));
  }

  template <int dim>
  double MagneticBeads<dim>::largest_overlap() const
  {
    double       largest = 0.;
    const double a       = settings.radius;
    for (unsigned int i = 0; i < n_beads(); ++i)
      for (unsigned int j = i + 1; j < n_beads(); ++j)
        {
          double r2 = 0.;
          for (unsigned int d = 0; d < dim; ++d)
            r2 += std::pow(position[dim * i + d] - position[dim * j + d], 2);
          largest = std::max(largest, (2. * a - std::sqrt(r2)) / (2. * a));
        }
    return largest;
  }

  template <int dim>
  std::string MagneticBeads<dim>::instability() const
  {
    auto where = [&](const unsigned int i, const std::string &what) {
      std::ostringstream out;
      out << what << " at step " << step_count << " (t = " << time() << "), bead " << i << " at (";
      for (unsigned int d = 0; d < dim; ++d)
        out << (d ? ", " : "") << position[dim * i + d];
      out << ")";
      return out.str();
    };
    for (unsigned int i = 0; i < n_beads(); ++i)
      for (unsigned int d = 0; d < dim; ++d)
        if (!std::isfinite(position[dim * i + d]))
          return where(i, "a position that is not finite");
    const double a = settings.radius;
    for (unsigned int i = 0; i < n_beads(); ++i)
      for (unsigned int j = i + 1; j < n_beads(); ++j)
        {
          double r2 = 0.;
          for (unsigned int d = 0; d < dim; ++d)
            r2 += std::pow(position[dim * i + d] - position[dim * j + d], 2);
          if (std::sqrt(r2) < 1.5 * a)
            return where(
              i, "an overlap beyond a quarter of the diameter with bead " + std::to_string(j));
        }
    return {};
  }

  template <int dim>
  void MagneticBeads<dim>::save(std::ostream &out) const
  {
    binary::Writer{out}(step_count, position);
  }

  template <int dim>
  void MagneticBeads<dim>::load(std::istream &in)
  {
    binary::Reader{in}(step_count, position);
  }

  double rigid_chain_drag_torque(const MagneticBeadSettings &settings,
                                 const unsigned int          n,
                                 const double                spacing)
  {
    // beads on the x axis, velocity (0, x, 0) at unit angular velocity; the
    // forces that move them so solve M F = U (3D, the chain in the plane)
    std::vector<double> x(n);
    for (unsigned int k = 0; k < n; ++k)
      x[k] = spacing * (k - 0.5 * (n - 1.));
    Eigen::MatrixXd M = Eigen::MatrixXd::Identity(3 * n, 3 * n) / settings.drag();
    Eigen::VectorXd U = Eigen::VectorXd::Zero(3 * n);
    for (unsigned int i = 0; i < n; ++i)
      {
        U(3 * i + 1) = x[i];
        if (settings.mobility == MagneticBeadSettings::Mobility::free_draining)
          continue;
        for (unsigned int j = 0; j < n; ++j)
          if (j != i)
            {
              const double r    = std::abs(x[i] - x[j]);
              const auto [A, B] = rotne_prager_coefficients(r, settings.radius, settings.viscosity);
              for (unsigned int d = 0; d < 3; ++d)
                M(3 * i + d, 3 * j + d) = A + (d == 0 ? B : 0.); // e along x
            }
      }
    const Eigen::VectorXd F      = M.ldlt().solve(U);
    double                torque = 0.;
    for (unsigned int i = 0; i < n; ++i)
      torque += x[i] * F(3 * i + 1);
    return torque;
  }

  namespace
  {
    /// sum_{k=1}^{n-1} (n - k) / k^3.
    double pair_sum(const unsigned int n)
    {
      double s = 0.;
      for (unsigned int k = 1; k < n; ++k)
        s += (n - k) / std::pow(double(k), 3);
      return s;
    }

    /// The magnetic torque of the rigid chain at sin 2 alpha = 1.
    double largest_magnetic_torque(const MagneticBeadSettings &settings,
                                   const unsigned int          n,
                                   const double                spacing)
    {
      const double m = settings.magnetic.moment(settings.radius);
      return 3. * settings.magnetic.permeability * m * m * pair_sum(n) /
             (4. * M_PI * std::pow(spacing, 3));
    }
  } // namespace

  double rigid_chain_sin_twice_lag(const MagneticBeadSettings &settings,
                                   const unsigned int          n,
                                   const double                spacing)
  {
    if (n < 2)
      throw std::invalid_argument("rigid_chain_sin_twice_lag: a chain has at least two beads");
    return settings.magnetic.angular_frequency * rigid_chain_drag_torque(settings, n, spacing) /
           largest_magnetic_torque(settings, n, spacing);
  }

  double rigid_chain_critical_mason_number(const MagneticBeadSettings &settings,
                                           const unsigned int          n,
                                           const double                spacing)
  {
    if (n < 2)
      throw std::invalid_argument(
        "rigid_chain_critical_mason_number: a chain has at least two beads");
    // Mn at w divided by sin 2 alpha at w: independent of w, so taken at w = 1
    MagneticSettings unit_frequency  = settings.magnetic;
    unit_frequency.angular_frequency = 1.;
    return unit_frequency.mason_number(settings.viscosity) *
           largest_magnetic_torque(settings, n, spacing) /
           rigid_chain_drag_torque(settings, n, spacing);
  }

  template class MagneticBeads<2>;
  template class MagneticBeads<3>;
} // namespace micropolar::particles
