#include <micropolar/continuum/fast_flow_solutions.h>

#include <cmath>
#include <stdexcept>

namespace micropolar
{
  DilatedLayer::DilatedLayer(const double alpha,
                             const double close_packing,
                             const double initial_depth,
                             const double lid_height)
      : alpha_value(alpha)
      , close_packing(close_packing)
      , initial_depth(initial_depth)
  {
    if (!(alpha > 0. && close_packing > 0. && initial_depth > 0.))
      throw std::domain_error("DilatedLayer: alpha, rho0 and h0 must be > 0");
    if (!(lid_height > initial_depth))
      throw std::domain_error("DilatedLayer: the lid must be above the dense depth h0");
    // the mass int_0^L rho dy = rho0 alpha h0 (s(0) - s(L)) = rho0 h0
    base_log      = std::isinf(lid_height)
                      ? 0.
                      : -std::log1p(-std::exp(-(lid_height / initial_depth - 1.) / alpha));
    height_offset = alpha * base_log + std::exp(base_log);
  }

  double DilatedLayer::alpha(const double partition_constant,
                             const double grain_radius,
                             const double shear_rate,
                             const double gravity,
                             const double initial_depth,
                             const double slope_angle)
  {
    return 3. * partition_constant * grain_radius * grain_radius * shear_rate * shear_rate /
           (50. * gravity * initial_depth * std::cos(slope_angle));
  }

  double DilatedLayer::height(const double density) const
  {
    const double s = density / (close_packing - density);
    return initial_depth *
           (height_offset - alpha_value * std::log(alpha_value * s) - alpha_value * s);
  }

  double DilatedLayer::density(const double y) const
  {
    // g(u) = c - alpha u - e^u - y/h0 is decreasing and concave, g(u0) <= 0
    // for y >= 0: Newton's method from u0 decreases monotonically to the root
    const double target = y / initial_depth;
    double       u      = base_log;
    for (unsigned int k = 0; k < 200; ++k)
      {
        const double g  = height_offset - alpha_value * u - std::exp(u) - target;
        const double dg = -alpha_value - std::exp(u);
        const double du = -g / dg;
        u += du;
        if (std::abs(du) <= 1e-15 * std::max(1., std::abs(u)))
          break;
      }
    const double s = std::exp(u) / alpha_value;
    return close_packing * s / (1. + s);
  }

  FastChute::Constants FastChute::of_law(const CollisionalLaw::Constants &law,
                                         const double                     grain_radius,
                                         const double                     slope_angle,
                                         const double                     gravity,
                                         const double                     mass_per_area)
  {
    Constants c;
    c.slope_angle          = slope_angle;
    c.gravity              = gravity;
    c.friction_coefficient = law.friction_coefficient;
    c.partition_constant   = law.partition_constant;
    c.grain_radius         = grain_radius;
    c.grain_density        = law.grain_density;
    c.close_packing        = law.close_packing;
    c.mass_per_area        = mass_per_area;
    return c;
  }

  FastChute::FastChute(const Constants &c)
      : constants(c)
  {
    const double ratio =
      10. * std::tan(c.slope_angle) / (3. * std::sqrt(10.) * c.friction_coefficient);
    rho = ratio * ratio * ratio * c.grain_density;
    if (!(rho > 0. && rho < c.close_packing))
      throw std::domain_error(
        "FastChute: the slope needs a solid fraction at or beyond close packing");
    h = c.mass_per_area / rho;
    b = std::sqrt(50. * c.gravity * std::cos(c.slope_angle) * (c.close_packing - rho) /
                  (3. * c.partition_constant * c.grain_radius * c.grain_radius * c.close_packing));
  }

  double FastChute::pressure(const double y) const
  {
    return rho * constants.gravity * std::cos(constants.slope_angle) * (h - y);
  }

  double FastChute::shear_rate(const double y) const
  {
    return b * std::sqrt(h - y);
  }

  double FastChute::velocity(const double y) const
  {
    return 2. / 3. * b * (std::pow(h, 1.5) - std::pow(h - y, 1.5));
  }

  double FastChute::fluctuation_energy(const double y) const
  {
    // eps_eq = T_e a^2 omega_hat^2 / 5 with omega_hat^2 = 3/20 gamma_dot^2
    const double a = constants.grain_radius;
    return constants.partition_constant * a * a * 3. / 20. * b * b * (h - y) / 5.;
  }
} // namespace micropolar
