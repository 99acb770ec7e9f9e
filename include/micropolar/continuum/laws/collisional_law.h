#pragma once

#include <micropolar/continuum/constitutive_law.h>

namespace micropolar
{
  /**
   * The collisional laws of fast granular flow (model.md section 3, seed
   * (42)-(51)), whose pressure is an equation of state of the density, and
   * which therefore need the density field of the fast regime:
   * - local equilibrium: chi = C(rho) omega_hat, C = 2 sqrt(6)/5 T_e mu
   *   a^3/r rho0 rho/(rho0 - rho), p = 2/5 T_e a^2 rho0 rho/(rho0 - rho)
   *   omega_hat^2;
   * - with fluctuation energy: chi = sqrt(6) mu (a/r) p / omega_hat,
   *   p = 2 rho0 rho eps/(rho0 - rho).
   * a/r = (rho/rho_s)^(1/3) (the occupation radius r), rho0 the density of
   * random close packing. omega_hat is regularized as sqrt(omega_hat^2 +
   * delta^2) (the local-equilibrium chi is not differentiable at rest, the
   * other one is singular there). A density outside [0, rho0), or a
   * negative fluctuation energy, gives a response that is not a number, so
   * that the assembly's check reports the cell and the step is cut.
   */
  class CollisionalLaw : public ConstitutiveLaw
  {
  public:
    enum class Closure
    {
      local_equilibrium, ///< eps = eps_eq: p and chi from omega_hat
      fluctuation_energy ///< eps a field of its own
    };

    struct Constants
    {
      double friction_coefficient = 0.5;  ///< mu
      double partition_constant   = 1.;   ///< T_e of local equilibrium, (44)
      double close_packing        = 0.64; ///< rho0, bulk density of random close packing
      double grain_density        = 1.;   ///< rho_s
      double delta                = 1e-6; ///< regularization rate of omega_hat
    };

    CollisionalLaw(Closure closure, const Constants &constants);

    LawResponse evaluate(const LawState &state) const override;
    bool        is_linear() const override { return false; }
    std::string name() const override;
    bool        pressure_is_constitutive() const override { return true; }

    /// eps_eq = T_e a^2 omega_hat^2 / 5, the fluctuation energy of local equilibrium.
    double equilibrium_fluctuation_energy(const LawState &state) const override;

    /// rho = rho0 p / (p + K), K = 2/5 T_e a^2 rho0 (omega_hat^2 + delta^2)
    /// (local equilibrium) or 2 rho0 eps; not a number for p < 0.
    DensityResponse density_at_pressure(const LawState &state) const override;

    bool has_fluctuation_energy() const override { return closure == Closure::fluctuation_energy; }

    /// sigma_yx / p in simple shear with r = 0: 3 sqrt(10)/10 mu (rho/rho_s)^(1/3) (model.md 4.3).
    double stress_ratio(double density) const;

    void report(Summary &summary) const override;

    /// The constants of the law (the exact fast states are built from them).
    const Constants &law_constants() const { return constants; }

  private:
    Closure   closure;
    Constants constants;
  };

  /// The registrations ('collisional' and 'collisional-fluctuation', law_registry.cc).
  LawDescription collisional_law_description();
  LawDescription collisional_fluctuation_law_description();
} // namespace micropolar
