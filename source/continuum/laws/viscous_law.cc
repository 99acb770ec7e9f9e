#include <micropolar/continuum/laws/rate_dependent_friction.h>
#include <micropolar/continuum/laws/viscous_law.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/summary.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace micropolar
{
  using rate_dependent_friction::law_per_stress_ratio;
  using rate_dependent_friction::shear_rate_per_omega_hat;

  ViscousLaw::ViscousLaw(const Constants &constants)
      : constants(constants)
  {
  }

  double ViscousLaw::stress_ratio(const double J) const
  {
    const Constants &k = constants;
    return k.static_friction +
           (k.limiting_friction - k.static_friction) * J / (J + k.reference_viscous_number) + J +
           2.5 * k.critical_solid_fraction * std::sqrt(J);
  }

  double ViscousLaw::solid_fraction(const double J) const
  {
    return constants.critical_solid_fraction / (1. + std::sqrt(J));
  }

  double ViscousLaw::viscous_number(const LawState &state) const
  {
    const double w =
      std::sqrt(std::max(state.omega_hat_squared, 0.) + constants.delta * constants.delta);
    const double p = std::max(state.pressure, 0.);
    if (p == 0.)
      return std::numeric_limits<double>::infinity();
    return constants.fluid_viscosity * shear_rate_per_omega_hat * w / p;
  }

  LawResponse ViscousLaw::evaluate(const LawState &state) const
  {
    // chi = c F / w with F = mu(J) p_+ written with Y = eta_f sqrt(20/3) w
    // (J = Y / p): F = mu_1 p + (mu_2 - mu_1) Y p / (Y + J_0 p) + Y
    // + 5/2 phi_c sqrt(Y p), finite and continuous down to p = 0.
    const Constants &k    = constants;
    const double     c    = std::sqrt(6.) * law_per_stress_ratio;
    const double     s    = std::max(state.omega_hat_squared, 0.);
    const double     w    = std::sqrt(s + k.delta * k.delta);
    const double     p    = std::max(state.pressure, 0.);
    const double     Y    = k.fluid_viscosity * shear_rate_per_omega_hat * w;
    const double     rise = k.limiting_friction - k.static_friction;
    const double     J0   = k.reference_viscous_number;
    const double     D    = Y + J0 * p;
    const double     root = std::sqrt(Y * p);
    const double     F =
      k.static_friction * p + rise * Y * p / D + Y + 2.5 * k.critical_solid_fraction * root;
    // dF/dY and dF/dp (the root's derivatives only where p > 0)
    const double F_Y = rise * J0 * p * p / (D * D) + 1. +
                       (p > 0. ? 1.25 * k.critical_solid_fraction * std::sqrt(p / Y) : 0.);
    const double F_p = k.static_friction + rise * Y * Y / (D * D) +
                       (p > 0. ? 1.25 * k.critical_solid_fraction * std::sqrt(Y / p) : 0.);

    LawResponse response;
    response.chi = c * F / w;
    // dY/dw = Y / w; dchi/dw = c (F_Y Y - F) / w^2; dw/ds = 1 / (2 w)
    response.d_chi_d_omega_hat_squared = c * (F_Y * Y - F) / (2. * w * w * w);
    response.d_chi_d_pressure          = state.pressure > 0. ? c * F_p / w : 0.;

    if (is_dilatant())
      {
        // rho = rho_f + (rho_p - rho_f) phi(J); at p <= 0, J is infinite and phi = 0
        const double contrast = k.particle_density - k.fluid_density;
        if (p > 0.)
          {
            const double J = Y / p, r = std::sqrt(J);
            response.density = k.fluid_density + contrast * solid_fraction(J);
            // dphi/dJ = -phi_c / (2 r (1 + r)^2); dJ/ds = J / (2 w^2), dJ/dp = -J / p
            const double slope =
              -contrast * k.critical_solid_fraction / (2. * r * (1. + r) * (1. + r));
            response.d_density_d_omega_hat_squared = slope * J / (2. * w * w);
            response.d_density_d_pressure          = -slope * J / p;
          }
        else
          response.density = k.fluid_density;
      }
    return response;
  }

  double ViscousLaw::plastic_dissipation(const LawState &state) const
  {
    return rate_dependent_friction::plastic_dissipation(constants.static_friction, state);
  }

  std::optional<double> ViscousLaw::repose_angle_tangent() const
  {
    return constants.static_friction;
  }

  void ViscousLaw::report(Summary &summary) const
  {
    summary.set("regularization", "bercovier-engelman");
    summary.set("regularization_delta", constants.delta);
    summary.set("law_static_friction", constants.static_friction);
    summary.set("law_limiting_friction", constants.limiting_friction);
    summary.set("law_reference_viscous_number", constants.reference_viscous_number);
    summary.set("law_critical_solid_fraction", constants.critical_solid_fraction);
    summary.set("law_fluid_viscosity", constants.fluid_viscosity);
  }

  LawDescription viscous_law_description()
  {
    LawDescription d;
    d.name        = "viscous";
    d.description = "the mu(J) rheology of dense suspensions in Kanatani's structure (model.md "
                    "3b; Boyer, Guazzelli and Pouliquen 2011): the stress ratio of simple shear "
                    "mu_1 + (mu_2 - mu_1)/(1 + J_0/J) + J + 5/2 phi_c J^(1/2) at the viscous "
                    "number J = eta_f gamma_dot / p, the solid fraction phi_c / (1 + J^(1/2)), "
                    "and the bulk density rho_f + (rho_p - rho_f) phi(J)";
    d.declare_parameters = [](ParameterHandler &prm) {
      prm.declare_entry("static friction",
                        "0.32",
                        Patterns::Anything(),
                        "mu_1, the contact part of the stress ratio as J -> 0 (> 0).");
      prm.declare_entry("limiting friction",
                        "0.7",
                        Patterns::Anything(),
                        "mu_2, the contact part as J -> infinity (>= static friction).");
      prm.declare_entry("reference viscous number",
                        "0.005",
                        Patterns::Anything(),
                        "J_0, where the contact part is halfway between mu_1 and mu_2 (> 0).");
      prm.declare_entry("critical solid fraction",
                        "0.585",
                        Patterns::Anything(),
                        "phi_c, the solid fraction as J -> 0 (0 < phi_c < 1).");
      prm.declare_entry("fluid viscosity", "1", Patterns::Anything(), "eta_f (> 0).");
      prm.declare_entry("fluid density", "1", Patterns::Anything(), "rho_f (> 0).");
      prm.declare_entry("particle density",
                        "",
                        Patterns::Anything(),
                        "rho_p (> 0); empty: the fluid density (neutrally buoyant: "
                        "material/density is the bulk density). Otherwise the bulk density is "
                        "rho_f + (rho_p - rho_f) phi(J), in place of material/density.");
      prm.declare_entry("delta",
                        "1e-3",
                        Patterns::Anything(),
                        "Bercovier-Engelman regularization rate: omega_hat -> sqrt(omega_hat^2 "
                        "+ delta^2) (> 0).");
    };
    d.create = [](ParameterHandler &prm, const std::string &path) {
      ViscousLaw::Constants k;
      k.static_friction          = get_positive(prm, path, "static friction");
      k.limiting_friction        = get_positive(prm, path, "limiting friction");
      k.reference_viscous_number = get_positive(prm, path, "reference viscous number");
      k.critical_solid_fraction  = get_positive(prm, path, "critical solid fraction");
      k.fluid_viscosity          = get_positive(prm, path, "fluid viscosity");
      k.delta                    = get_positive(prm, path, "delta");
      // equal: a rate-independent contact part (what a calibration gives
      // from states far above J_0)
      require(k.limiting_friction >= k.static_friction,
              path + "limiting friction",
              to_text(k.limiting_friction),
              ">= static friction = " + to_text(k.static_friction));
      require(k.critical_solid_fraction < 1.,
              path + "critical solid fraction",
              to_text(k.critical_solid_fraction),
              "0 < phi_c < 1");
      k.fluid_density    = get_positive(prm, path, "fluid density");
      k.particle_density = trim(prm.get("particle density")).empty()
                             ? k.fluid_density
                             : get_positive(prm, path, "particle density");
      return std::unique_ptr<ConstitutiveLaw>(std::make_unique<ViscousLaw>(k));
    };
    return d;
  }
} // namespace micropolar
