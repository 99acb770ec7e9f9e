#pragma once

namespace micropolar::particles
{
  /**
   * The viscosity of a generalized Newtonian (shear-thinning) matrix as a
   * function of the local shear rate, eta(gamma_dot), with eta0 the
   * zero-shear viscosity (SdpdSettings::viscosity):
   * - newtonian: eta0;
   * - carreau: eta_inf + (eta0 - eta_inf) (1 + (lambda gamma_dot)^2)^((n - 1)/2), 0 < n <= 1;
   * - cross: eta_inf + (eta0 - eta_inf) / (1 + (lambda gamma_dot)^n), n > 0.
   */
  struct MatrixViscosity
  {
    enum class Type
    {
      newtonian,
      carreau,
      cross
    };
    Type   type                     = Type::newtonian;
    double infinite_shear_viscosity = 0.;  ///< eta_inf (at most eta0)
    double time_constant            = 1.;  ///< lambda
    double exponent                 = 0.5; ///< n

    double viscosity(double zero_shear_viscosity, double shear_rate) const;
    bool   newtonian() const { return type == Type::newtonian; }
  };

} // namespace micropolar::particles
