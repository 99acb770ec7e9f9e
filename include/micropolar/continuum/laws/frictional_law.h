#pragma once

#include <micropolar/continuum/constitutive_law.h>

namespace micropolar
{
  /**
   * Kanatani's frictional law of slow flow (model.md section 3, seed
   * (25)-(29)): chi = sqrt(6) mu p_+ / omega_hat, perfectly plastic, with a
   * regularization of the singular omega_hat -> 0 limit (Bercovier-Engelman
   * sqrt(omega_hat^2 + delta^2) or Papanastasiou (1 - exp(-omega_hat/delta)))
   * and optional bounds chi_min <= chi <= chi_max. Cohesionless: p_+ =
   * max(p, 0).
   */
  class FrictionalLaw : public ConstitutiveLaw
  {
  public:
    enum class Regularization
    {
      bercovier_engelman,
      papanastasiou
    };

    FrictionalLaw(double         friction_coefficient,
                  Regularization regularization,
                  double         delta,
                  double         chi_min,
                  double         chi_max);
    LawResponse evaluate(const LawState &state) const override;
    bool        is_linear() const override { return false; }
    std::string name() const override { return "frictional"; }

    /// The name of the regularization, as summary.json reports it.
    std::string regularization_name() const;

    double regularization_delta() const { return delta; }

    double friction() const { return friction_coefficient; }

    /// The dissipation of the perfectly plastic law, sqrt(6) mu p_+ omega_hat (eq. 25).
    double plastic_dissipation(const LawState &state) const override;

    /**
     * tan theta* = 3 sqrt(10)/10 mu: the stress ratio of material at yield
     * with its rotation constrained, the tangent of the angle of repose
     * (model.md 4.2).
     */
    std::optional<double> repose_angle_tangent() const override;

    /// regularization and regularization_delta
    void report(Summary &summary) const override;

  private:
    double         friction_coefficient;
    Regularization regularization;
    double         delta, chi_min, chi_max;
  };

  /// The registration of the frictional law (law_registry.cc lists it).
  LawDescription frictional_law_description();
} // namespace micropolar
