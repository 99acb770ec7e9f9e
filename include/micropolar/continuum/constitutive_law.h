#pragma once

#include <deal.II/base/parameter_handler.h>

#include <memory>
#include <string>
#include <vector>

namespace micropolar
{
  using namespace dealii;

  /// The local state a constitutive law may depend on.
  struct LawState
  {
    double omega_hat_squared = 0.;
    double pressure          = 0.;
  };

  /**
   * What a law returns at one point: the dissipation coefficient chi and its
   * derivatives with respect to omega_hat^2 and to p, from which the
   * assembly builds the consistent Newton tangent.
   */
  struct LawResponse
  {
    double chi                       = 0.;
    double d_chi_d_omega_hat_squared = 0.;
    double d_chi_d_pressure          = 0.;
  };

  /**
   * A constitutive law of the Kanatani family: Phi = F(omega_hat), the
   * stresses follow from chi = F'(omega_hat)/(k omega_hat). The assembly
   * only ever sees chi and its derivatives, so frictional and collisional
   * laws plug in without change to it. Laws are chosen by name from the
   * parameter file through create_law().
   */
  class ConstitutiveLaw
  {
  public:
    virtual ~ConstitutiveLaw() = default;

    virtual LawResponse evaluate(const LawState &state) const = 0;

    /// True when chi depends on neither omega_hat nor p (one Newton step).
    virtual bool is_linear() const = 0;

    virtual std::string name() const = 0;
  };

  /// The micropolar Newtonian law: constant chi (verification law).
  class NewtonianLaw : public ConstitutiveLaw
  {
  public:
    explicit NewtonianLaw(double chi);
    LawResponse evaluate(const LawState &state) const override;
    bool        is_linear() const override { return true; }
    std::string name() const override { return "newtonian"; }

  private:
    double chi;
  };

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
    double plastic_dissipation(const LawState &state) const;

    /**
     * tan theta* = 3 sqrt(10)/10 mu: the stress ratio of material at yield
     * with its rotation constrained, the tangent of the angle of repose
     * (model.md 4.2).
     */
    double repose_angle_tangent() const;

  private:
    double         friction_coefficient;
    Regularization regularization;
    double         delta, chi_min, chi_max;
  };

  /// The names create_law() accepts, for messages and documentation.
  std::vector<std::string> law_names();

  /// Declares the subsection of each law inside the current subsection.
  void declare_law_parameters(ParameterHandler &prm);

  /**
   * Creates the law @p name with its parameters from the current
   * subsection of @p prm; throws InputError for an unknown name or a value
   * out of range.
   */
  std::unique_ptr<ConstitutiveLaw> create_law(const std::string &name, ParameterHandler &prm);
} // namespace micropolar
