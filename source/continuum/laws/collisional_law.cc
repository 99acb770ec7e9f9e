#include <micropolar/continuum/laws/collisional_law.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/summary.h>

#include <cmath>
#include <limits>

namespace micropolar
{
  CollisionalLaw::CollisionalLaw(const Closure closure, const Constants &constants)
      : closure(closure)
      , constants(constants)
  {
  }

  std::string CollisionalLaw::name() const
  {
    return closure == Closure::local_equilibrium ? "collisional" : "collisional-fluctuation";
  }

  double CollisionalLaw::equilibrium_fluctuation_energy(const LawState &state) const
  {
    return constants.partition_constant * state.grain_radius * state.grain_radius *
           state.omega_hat_squared / 5.;
  }

  double CollisionalLaw::stress_ratio(const double density) const
  {
    return 3. * std::sqrt(10.) / 10. * constants.friction_coefficient *
           std::cbrt(density / constants.grain_density);
  }

  LawResponse CollisionalLaw::evaluate(const LawState &state) const
  {
    const double rho = state.density, rho0 = constants.close_packing;
    const double a = state.grain_radius, mu = constants.friction_coefficient;
    const double eps = state.fluctuation_energy;
    LawResponse  response;
    if (!(rho >= 0. && rho < rho0) || (closure == Closure::fluctuation_energy && !(eps >= 0.)))
      {
        // at or beyond close packing there is no state: let the assembly see it
        const double nan  = std::numeric_limits<double>::quiet_NaN();
        response.chi      = nan;
        response.pressure = nan;
        return response;
      }
    // a/r = phi^(1/3), and the factor rho0 rho/(rho0 - rho) of both closures
    const double occupation = std::cbrt(rho / constants.grain_density);
    const double crowding   = rho0 * rho / (rho0 - rho);
    // d ln(crowding)/d rho and d ln(occupation crowding)/d rho
    const double d_log_crowding = rho > 0. ? 1. / rho + 1. / (rho0 - rho) : 0.;
    const double d_log_both     = rho > 0. ? d_log_crowding + 1. / (3. * rho) : 0.;
    const double omega2         = state.omega_hat_squared + constants.delta * constants.delta;
    const double omega          = std::sqrt(omega2);
    if (closure == Closure::local_equilibrium)
      {
        const double t = constants.partition_constant;
        // chi = C omega_hat, C = 2 sqrt(6)/5 T_e mu a^2 (a/r) rho0 rho/(rho0 - rho)
        const double c = 2. * std::sqrt(6.) / 5. * t * mu * a * a * occupation * crowding;
        response.chi   = c * omega;
        response.d_chi_d_omega_hat_squared = c / (2. * omega);
        response.d_chi_d_density           = response.chi * d_log_both;
        // the pressure of a fluctuation energy floor 1/5 T_e a^2 delta^2 at rest, so that
        // the density follows from the pressure everywhere (density_at_pressure)
        const double p0                         = 2. / 5. * t * a * a * crowding;
        response.pressure                       = p0 * omega2;
        response.d_pressure_d_omega_hat_squared = p0;
        response.d_pressure_d_density           = response.pressure * d_log_crowding;
      }
    else
      {
        // p = 2 rho0 rho eps/(rho0 - rho), chi = sqrt(6) mu (a/r) p / omega_hat
        response.pressure                        = 2. * crowding * eps;
        response.d_pressure_d_density            = response.pressure * d_log_crowding;
        response.d_pressure_d_fluctuation_energy = 2. * crowding;
        const double factor                      = std::sqrt(6.) * mu * occupation / omega;
        response.chi                             = factor * response.pressure;
        response.d_chi_d_omega_hat_squared       = -response.chi / (2. * omega2);
        response.d_chi_d_density                 = response.chi * d_log_both;
        response.d_chi_d_fluctuation_energy      = factor * 2. * crowding;
      }
    return response;
  }

  DensityResponse CollisionalLaw::density_at_pressure(const LawState &state) const
  {
    const double    rho0 = constants.close_packing, p = state.pressure, a = state.grain_radius;
    DensityResponse response;
    // p = K rho/(rho0 - rho) for the factor K of the closure
    double K = 0., d_K_d_omega2 = 0., d_K_d_eps = 0.;
    if (closure == Closure::local_equilibrium)
      {
        d_K_d_omega2 = 2. / 5. * constants.partition_constant * a * a * rho0;
        K            = d_K_d_omega2 * (state.omega_hat_squared + constants.delta * constants.delta);
      }
    else
      {
        d_K_d_eps = 2. * rho0;
        K         = d_K_d_eps * state.fluctuation_energy;
      }
    if (!(p >= 0.) || !(K > 0.))
      {
        response.density = std::numeric_limits<double>::quiet_NaN();
        return response;
      }
    const double denominator                = (p + K) * (p + K);
    response.density                        = rho0 * p / (p + K);
    response.d_density_d_pressure           = rho0 * K / denominator;
    const double d_rho_d_K                  = -rho0 * p / denominator;
    response.d_density_d_omega_hat_squared  = d_rho_d_K * d_K_d_omega2;
    response.d_density_d_fluctuation_energy = d_rho_d_K * d_K_d_eps;
    return response;
  }

  void CollisionalLaw::report(Summary &summary) const
  {
    summary.set("regularization", "omega_hat -> sqrt(omega_hat^2 + delta^2)");
    summary.set("regularization_delta", constants.delta);
    summary.set("close_packing_density", constants.close_packing);
  }

  namespace
  {
    void declare_constants(ParameterHandler &prm)
    {
      prm.declare_entry("friction coefficient",
                        "0.5",
                        Patterns::Anything(),
                        "Kinetic friction coefficient mu between grains (> 0).");
      prm.declare_entry("partition constant",
                        "1",
                        Patterns::Anything(),
                        "T_e of local equilibrium, eq. (44) (> 0): eps_eq = T_e a^2 "
                        "omega_hat^2 / 5.");
      prm.declare_entry("close packing density",
                        "0.64",
                        Patterns::Anything(),
                        "rho0, the bulk density of random close packing (> 0, at most the "
                        "grain density).");
      prm.declare_entry("grain density",
                        "1",
                        Patterns::Anything(),
                        "rho_s, the density of the grain material (> 0).");
      prm.declare_entry("delta",
                        "1e-6",
                        Patterns::Anything(),
                        "Regularization rate (> 0): omega_hat -> sqrt(omega_hat^2 + delta^2).");
    }

    CollisionalLaw::Constants read_constants(ParameterHandler &prm, const std::string &path)
    {
      CollisionalLaw::Constants c;
      c.friction_coefficient = get_positive(prm, path, "friction coefficient");
      c.partition_constant   = get_positive(prm, path, "partition constant");
      c.close_packing        = get_positive(prm, path, "close packing density");
      c.grain_density        = get_positive(prm, path, "grain density");
      c.delta                = get_positive(prm, path, "delta");
      require(c.close_packing <= c.grain_density,
              path + "close packing density",
              to_text(c.close_packing),
              "at most the grain density " + to_text(c.grain_density) +
                " (a packing is denser than its grains)");
      return c;
    }
  } // namespace

  LawDescription collisional_law_description()
  {
    LawDescription d;
    d.name        = "collisional";
    d.description = "collisional law of fast flow in local equilibrium, chi = C(rho) omega_hat, "
                    "p = 2/5 T_e a^2 rho0 rho/(rho0 - rho) omega_hat^2 (needs the density field "
                    "of the fast regime)";
    d.declare_parameters = declare_constants;
    d.create             = [](ParameterHandler &prm, const std::string &path) {
      return std::unique_ptr<ConstitutiveLaw>(std::make_unique<CollisionalLaw>(
        CollisionalLaw::Closure::local_equilibrium, read_constants(prm, path)));
    };
    return d;
  }

  LawDescription collisional_fluctuation_law_description()
  {
    LawDescription d;
    d.name               = "collisional-fluctuation";
    d.description        = "collisional law of fast flow with fluctuation energy, chi = sqrt(6) mu "
                           "(a/r) p/omega_hat, p = 2 rho0 rho eps/(rho0 - rho) (needs the density and "
                           "fluctuation-energy fields of the fast regime)";
    d.declare_parameters = declare_constants;
    d.create             = [](ParameterHandler &prm, const std::string &path) {
      return std::unique_ptr<ConstitutiveLaw>(std::make_unique<CollisionalLaw>(
        CollisionalLaw::Closure::fluctuation_energy, read_constants(prm, path)));
    };
    return d;
  }
} // namespace micropolar
