#pragma once

#include <micropolar/continuum/laws/collisional_law.h>

#include <limits>

namespace micropolar
{
  /**
   * The thermally dilated layer of model.md 4.4 (seed (55)-(57),
   * corrected): uniform shear gamma_dot of the local-equilibrium
   * collisional law on an incline, the density set by dp/dy = -rho g cos
   * theta and int_0^inf rho dy = rho0 h0. With s = rho/(rho0 - rho),
   *   y/h0 = 1 - alpha ln(alpha s) - alpha s,
   *   alpha = 3 T_e a^2 gamma_dot^2 / (50 g h0 cos theta),
   * so s = 1/alpha at the base and rho decays as exp(-y/(alpha h0)) far
   * above it. The verification target of the dilatation scene.
   *
   * Under a lid at y = L > h0 (the fixed tall domain of the dilatation
   * scene) the same hydrostatic balance holds with the mass int_0^L rho dy
   * = rho0 h0: y/h0 = c - alpha ln(alpha s) - alpha s with c = alpha u0 +
   * e^u0, e^u0 = 1 / (1 - exp(-(L/h0 - 1)/alpha)) (c = 1 as L -> infinity).
   */
  class DilatedLayer
  {
  public:
    /// @p lid_height L (> h0), infinity for the unbounded layer.
    DilatedLayer(double alpha,
                 double close_packing,
                 double initial_depth,
                 double lid_height = std::numeric_limits<double>::infinity());

    /// alpha of the formula from the scene's constants.
    static double alpha(double partition_constant,
                        double grain_radius,
                        double shear_rate,
                        double gravity,
                        double initial_depth,
                        double slope_angle);

    /// rho(y) for y >= 0, by Newton's method on u = ln(alpha s) (monotone, to round-off).
    double density(double y) const;

    /// y(rho) for 0 < rho <= rho(0), the formula itself.
    double height(double density) const;

  private:
    double alpha_value, close_packing, initial_depth;
    double base_log;      ///< u0 = ln(alpha s(0))
    double height_offset; ///< c = alpha u0 + e^u0
  };

  /**
   * The steady fast chute of model.md 4.6: the local-equilibrium collisional
   * law on a layer of mass M per unit base area inclined at theta, away from
   * the no-spin base layer. Uniform solid fraction phi = (10 tan theta /
   * (3 sqrt(10) mu))^3, depth h = M / rho, p = rho g cos theta (h - y),
   * Bagnold's shear rate gamma_dot = B sqrt(h - y) with B = sqrt(50 g cos
   * theta (rho0 - rho) / (3 T_e a^2 rho0)), u = 2/3 B (h^(3/2) - (h -
   * y)^(3/2)), and eps = eps_eq = T_e a^2 omega_hat^2/5, linear in h - y.
   */
  class FastChute
  {
  public:
    struct Constants
    {
      double slope_angle          = 0.2; ///< theta, radians
      double gravity              = 1.;
      double friction_coefficient = 0.5;
      double partition_constant   = 1.;
      double grain_radius         = 0.01;
      double grain_density        = 1.;
      double close_packing        = 0.64;
      double mass_per_area        = 1.; ///< M = int rho dy
    };

    /// The constants of the chute of the collisional law @p law, grains of
    /// radius @p grain_radius, on a slope @p slope_angle (radians) under
    /// gravity @p gravity, with the mass @p mass_per_area per base area.
    static Constants of_law(const CollisionalLaw::Constants &law,
                            double                           grain_radius,
                            double                           slope_angle,
                            double                           gravity,
                            double                           mass_per_area);

    /// Throws std::domain_error if the slope needs a density at or beyond close packing.
    explicit FastChute(const Constants &constants);

    double density() const { return rho; }
    double depth() const { return h; }
    double pressure(double y) const;
    double shear_rate(double y) const;
    double velocity(double y) const;
    double fluctuation_energy(double y) const;

  private:
    Constants constants;
    double    rho, h, b;
  };
} // namespace micropolar
