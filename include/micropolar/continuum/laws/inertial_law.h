#pragma once

#include <micropolar/continuum/constitutive_law.h>

namespace micropolar
{
  /**
   * The rate-dependent frictional law of dry grains (model.md 3b), the
   * mu(I) rheology in Kanatani's structure: chi = sqrt(6) m(I) p_+ /
   * omega_hat with m(I) = sqrt(10)/3 mu_eff(I), so that the stress ratio of
   * simple shear with R = 0 is
   *   mu_eff(I) = mu_s + (mu_2 - mu_s) / (1 + I_0 / I),
   * at the inertial number I = d gamma_dot / sqrt(p / rho_s), d = 2a and
   * gamma_dot = sqrt(20/3) omega_hat. omega_hat is regularized as in the
   * frictional law (Bercovier-Engelman: sqrt(omega_hat^2 + delta^2), in chi
   * and in I). With dilatancy, the bulk density is rho_s phi(I), phi(I) =
   * phi_max - (phi_max - phi_min) I^alpha (phi_min for I >= 1): it enters the body
   * force and the inertia of the incompressible equations, with its
   * derivatives in the Newton tangent; the power form phi_max - (phi_max -
   * phi_min) I^alpha bends the line (alpha = 1 is it).
   */
  class InertialLaw : public ConstitutiveLaw
  {
  public:
    /// The constants of the law as its parameter file states them.
    struct Constants
    {
      double static_friction                        = 0.38; ///< mu_s
      double limiting_friction                      = 0.64; ///< mu_2
      double reference_inertial_number              = 0.28; ///< I_0
      double grain_density                          = 1.;   ///< rho_s
      bool   dilatancy                              = false;
      double solid_fraction_at_rest                 = 0.6; ///< phi_max
      double solid_fraction_at_unit_inertial_number = 0.3; ///< phi_min
      double dilatancy_exponent = 1.; ///< alpha of phi_max - (phi_max - phi_min) I^alpha
      double delta              = 1e-3;
    };

    explicit InertialLaw(const Constants &constants);
    LawResponse evaluate(const LawState &state) const override;
    bool        is_linear() const override { return false; }
    bool        is_dilatant() const override { return constants.dilatancy; }
    std::string name() const override { return "inertial"; }

    /// mu_eff(I), the stress ratio of simple shear at inertial number @p I.
    double stress_ratio(double inertial_number) const;

    /// phi(I), the solid fraction at inertial number @p I (dilatancy only).
    double solid_fraction(double inertial_number) const;

    /// The inertial number of @p state: 2a sqrt(20/3) omega_hat_reg / sqrt(p_+ / rho_s).
    double inertial_number(const LawState &state) const;

    /// sqrt(6) m(0) p_+ omega_hat, the dissipation of the rate-independent limit.
    double plastic_dissipation(const LawState &state) const override;

    /// mu_s: the stress ratio at which the layer stops (model.md 4.2 with m(0)).
    std::optional<double> repose_angle_tangent() const override;

    const Constants &law_constants() const { return constants; }

    void report(Summary &summary) const override;

  private:
    Constants constants;
  };

  /// The registration of the inertial (mu(I)) law (law_registry.cc lists it).
  LawDescription inertial_law_description();
} // namespace micropolar
