#include <micropolar/continuum/laws/inertial_law.h>
#include <micropolar/continuum/laws/rate_dependent_friction.h>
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

  InertialLaw::InertialLaw(const Constants &constants)
      : constants(constants)
  {
  }

  double InertialLaw::stress_ratio(const double I) const
  {
    const double mu_s = constants.static_friction, mu_2 = constants.limiting_friction;
    return mu_s + (mu_2 - mu_s) * I / (I + constants.reference_inertial_number);
  }

  double InertialLaw::solid_fraction(const double I) const
  {
    const double phi_max = constants.solid_fraction_at_rest;
    const double phi_min = constants.solid_fraction_at_unit_inertial_number;
    return I < 1. ? phi_max - (phi_max - phi_min) * std::pow(I, constants.dilatancy_exponent)
                  : phi_min;
  }

  double InertialLaw::inertial_number(const LawState &state) const
  {
    const double w =
      std::sqrt(std::max(state.omega_hat_squared, 0.) + constants.delta * constants.delta);
    const double p = std::max(state.pressure, 0.);
    if (p == 0.)
      return std::numeric_limits<double>::infinity();
    return 2. * state.grain_radius * shear_rate_per_omega_hat * w *
           std::sqrt(constants.grain_density / p);
  }

  LawResponse InertialLaw::evaluate(const LawState &state) const
  {
    // chi = c mu(I) p_+ / w, w = sqrt(s + delta^2), I = X / q with
    // X = d sqrt(20/3) w sqrt(rho_s) and q = sqrt(p_+); written with X and q,
    // mu = mu_s + (mu_2 - mu_s) X / (X + I_0 q) is smooth down to p = 0.
    const double c = std::sqrt(6.) * law_per_stress_ratio;
    const double s = std::max(state.omega_hat_squared, 0.);
    const double w = std::sqrt(s + constants.delta * constants.delta);
    const double p = std::max(state.pressure, 0.);
    const double q = std::sqrt(p);
    const double X =
      2. * state.grain_radius * shear_rate_per_omega_hat * w * std::sqrt(constants.grain_density);
    const double I0   = constants.reference_inertial_number;
    const double rise = constants.limiting_friction - constants.static_friction;
    const double D    = X + I0 * q;
    const double mu =
      D > 0. ? constants.static_friction + rise * X / D : constants.limiting_friction;
    const double dmu_dw = D > 0. ? rise * I0 * q * (X / w) / (D * D) : 0.;

    LawResponse response;
    response.chi                       = c * mu * p / w;
    response.d_chi_d_omega_hat_squared = c * p * (dmu_dw / w - mu / (w * w)) / (2. * w);
    // p dmu/dp = -(mu_2 - mu_s) X I_0 q / (2 D^2): finite as p -> 0
    response.d_chi_d_pressure =
      state.pressure > 0. ? c / w * (mu - rise * X * I0 * q / (2. * D * D)) : 0.;

    if (constants.dilatancy)
      {
        const double I   = q > 0. ? X / q : std::numeric_limits<double>::infinity();
        response.density = constants.grain_density * solid_fraction(I);
        if (I < 1.)
          {
            // rho_s dphi/dI = -rho_s (phi_max - phi_min) alpha I^(alpha - 1)
            const double alpha = constants.dilatancy_exponent;
            const double slope = -constants.grain_density *
                                 (constants.solid_fraction_at_rest -
                                  constants.solid_fraction_at_unit_inertial_number) *
                                 alpha * std::pow(I, alpha - 1.);
            response.d_density_d_omega_hat_squared = slope * I / (2. * w * w);
            response.d_density_d_pressure          = -slope * I / (2. * p);
          }
      }
    return response;
  }

  double InertialLaw::plastic_dissipation(const LawState &state) const
  {
    return rate_dependent_friction::plastic_dissipation(constants.static_friction, state);
  }

  std::optional<double> InertialLaw::repose_angle_tangent() const
  {
    return constants.static_friction;
  }

  void InertialLaw::report(Summary &summary) const
  {
    summary.set("regularization", "bercovier-engelman");
    summary.set("regularization_delta", constants.delta);
    summary.set("law_static_friction", constants.static_friction);
    summary.set("law_limiting_friction", constants.limiting_friction);
    summary.set("law_reference_inertial_number", constants.reference_inertial_number);
    summary.set("law_dilatancy",
                !constants.dilatancy                 ? "none"
                : constants.dilatancy_exponent == 1. ? "linear"
                                                     : "power");
    if (constants.dilatancy)
      summary.set("law_dilatancy_exponent", constants.dilatancy_exponent);
  }

  LawDescription inertial_law_description()
  {
    LawDescription d;
    d.name        = "inertial";
    d.description = "the mu(I) rheology of dry grains in Kanatani's structure (model.md 3b): "
                    "the stress ratio of simple shear mu_s + (mu_2 - mu_s)/(1 + I_0/I) at the "
                    "inertial number I = 2a gamma_dot / sqrt(p/rho_s), optionally with the "
                    "dilatancy phi(I) in the density of body force and inertia";
    d.declare_parameters = [](ParameterHandler &prm) {
      prm.declare_entry("static friction",
                        "0.38",
                        Patterns::Anything(),
                        "mu_s, the stress ratio of simple shear as I -> 0 (> 0); the layer "
                        "stops at tan theta = mu_s.");
      prm.declare_entry("limiting friction",
                        "0.64",
                        Patterns::Anything(),
                        "mu_2, the stress ratio as I -> infinity (> static friction).");
      prm.declare_entry("reference inertial number",
                        "0.28",
                        Patterns::Anything(),
                        "I_0, where the stress ratio is halfway between mu_s and mu_2 (> 0).");
      prm.declare_entry("grain density",
                        "1",
                        Patterns::Anything(),
                        "rho_s, the density of the grains' material (> 0); the inertial number "
                        "uses it, and with dilatancy the bulk density is rho_s phi(I).");
      prm.declare_entry("dilatancy",
                        "none",
                        Patterns::Anything(),
                        "none: the bulk density is material/density; linear: rho_s phi(I), "
                        "phi(I) = phi_max - (phi_max - phi_min) I, phi_min from I = 1 on; "
                        "power: phi(I) = phi_max - (phi_max - phi_min) I^alpha, alpha the "
                        "dilatancy exponent.");
      prm.declare_entry("dilatancy exponent",
                        "1",
                        Patterns::Anything(),
                        "alpha of dilatancy = power (0.5 <= alpha <= 4; linear is alpha = 1).");
      prm.declare_entry("solid fraction at rest",
                        "0.6",
                        Patterns::Anything(),
                        "phi_max, the solid fraction as I -> 0 (0 < phi_max < 1; dilatancy "
                        "linear).");
      prm.declare_entry("solid fraction at unit inertial number",
                        "0.3",
                        Patterns::Anything(),
                        "phi_min = phi(1) (0 < phi_min < phi_max; dilatancy linear).");
      prm.declare_entry("delta",
                        "1e-3",
                        Patterns::Anything(),
                        "Bercovier-Engelman regularization rate: omega_hat -> sqrt(omega_hat^2 "
                        "+ delta^2) (> 0).");
    };
    d.create = [](ParameterHandler &prm, const std::string &path) {
      InertialLaw::Constants k;
      k.static_friction           = get_positive(prm, path, "static friction");
      k.limiting_friction         = get_positive(prm, path, "limiting friction");
      k.reference_inertial_number = get_positive(prm, path, "reference inertial number");
      k.grain_density             = get_positive(prm, path, "grain density");
      k.delta                     = get_positive(prm, path, "delta");
      require(k.limiting_friction > k.static_friction,
              path + "limiting friction",
              to_text(k.limiting_friction),
              "> static friction = " + to_text(k.static_friction));
      const std::string dilatancy = trim(prm.get("dilatancy"));
      require(dilatancy == "none" || dilatancy == "linear" || dilatancy == "power",
              path + "dilatancy",
              dilatancy,
              "none, linear, power");
      k.dilatancy = dilatancy != "none";
      if (dilatancy == "power")
        {
          k.dilatancy_exponent = get_positive(prm, path, "dilatancy exponent");
          require(k.dilatancy_exponent >= 0.5 && k.dilatancy_exponent <= 4.,
                  path + "dilatancy exponent",
                  to_text(k.dilatancy_exponent),
                  "0.5 <= alpha <= 4");
        }
      k.solid_fraction_at_rest = get_positive(prm, path, "solid fraction at rest");
      k.solid_fraction_at_unit_inertial_number =
        get_positive(prm, path, "solid fraction at unit inertial number");
      require(k.solid_fraction_at_rest < 1.,
              path + "solid fraction at rest",
              to_text(k.solid_fraction_at_rest),
              "0 < phi_max < 1");
      require(k.solid_fraction_at_unit_inertial_number < k.solid_fraction_at_rest,
              path + "solid fraction at unit inertial number",
              to_text(k.solid_fraction_at_unit_inertial_number),
              "0 < phi_min < solid fraction at rest = " + to_text(k.solid_fraction_at_rest));
      return std::unique_ptr<ConstitutiveLaw>(std::make_unique<InertialLaw>(k));
    };
    return d;
  }
} // namespace micropolar
