#pragma once

#include <micropolar/continuum/constitutive_law.h>

namespace micropolar
{
  /**
   * The rate-dependent frictional law of dense suspensions (model.md 3b),
   * the mu(J) rheology of Boyer, Guazzelli and Pouliquen (2011) in
   * Kanatani's structure: chi = sqrt(6) m(J) p_+ / omega_hat with m(J) =
   * sqrt(10)/3 mu_eff(J), so that the stress ratio of simple shear with
   * R = 0 is
   *   mu_eff(J) = mu_1 + (mu_2 - mu_1) / (1 + J_0 / J) + J + 5/2 phi_c J^(1/2)
   * at the viscous number J = eta_f gamma_dot / p, gamma_dot = sqrt(20/3)
   * omega_hat (p the particle pressure). Written as chi = sqrt(6) sqrt(10)/3
   * (mu p) / omega_hat, mu p stays finite as p -> 0 (the last two terms are
   * eta_f gamma_dot and 5/2 phi_c sqrt(eta_f gamma_dot p)): at no particle
   * pressure the law is the fluid's viscosity. omega_hat is regularized as
   * in the frictional law (Bercovier-Engelman). The solid fraction is
   * phi(J) = phi_c / (1 + J^(1/2)); with a particle density rho_p other than
   * the fluid's, the bulk density rho_f + (rho_p - rho_f) phi(J) enters the
   * body force and the inertia (a dilatant law, with its derivatives).
   */
  class ViscousLaw : public ConstitutiveLaw
  {
  public:
    /// The constants of the law as its parameter file states them.
    struct Constants
    {
      double static_friction          = 0.32;  ///< mu_1
      double limiting_friction        = 0.7;   ///< mu_2
      double reference_viscous_number = 0.005; ///< J_0
      double critical_solid_fraction  = 0.585; ///< phi_c
      double fluid_viscosity          = 1.;    ///< eta_f
      double fluid_density            = 1.;    ///< rho_f
      double particle_density         = 1.;    ///< rho_p
      double delta                    = 1e-3;
    };

    explicit ViscousLaw(const Constants &constants);
    LawResponse evaluate(const LawState &state) const override;
    bool        is_linear() const override { return false; }
    bool        is_dilatant() const override
    {
      return constants.particle_density != constants.fluid_density;
    }
    std::string name() const override { return "viscous"; }

    /// mu_eff(J), the stress ratio of simple shear at viscous number @p J.
    double stress_ratio(double viscous_number) const;

    /// phi(J) = phi_c / (1 + J^(1/2)).
    double solid_fraction(double viscous_number) const;

    /// The viscous number of @p state: eta_f sqrt(20/3) omega_hat_reg / p_+.
    double viscous_number(const LawState &state) const;

    /// sqrt(6) m(0) p_+ omega_hat, the dissipation of the rate-independent limit.
    double plastic_dissipation(const LawState &state) const override;

    /// mu_1: the stress ratio at which a layer of the suspension stops.
    std::optional<double> repose_angle_tangent() const override;

    const Constants &law_constants() const { return constants; }

    void report(Summary &summary) const override;

  private:
    Constants constants;
  };

  /// The registration of the viscous (mu(J)) law (law_registry.cc lists it).
  LawDescription viscous_law_description();
} // namespace micropolar
