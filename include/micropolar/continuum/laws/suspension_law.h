#pragma once

#include <micropolar/continuum/laws/newtonian_law.h>

namespace micropolar
{
  /**
   * The viscous law of a dense non-Brownian suspension at a given solid
   * fraction (model.md 3b, the eta_r(phi) closure of the calibration jobs):
   * the Newtonian micropolar law whose classical shear viscosity 3 chi / 20 is
   * eta_f eta_r(phi), with the relative viscosity of Krieger and Dougherty's
   * form
   *   eta_r(phi) = (1 - phi / phi_m)^(-n)
   * (n = [eta] phi_m; n = 2 is Maron and Pierce's). The solid fraction is
   * uniform: the law does not transport it (no shear-induced migration).
   */
  class SuspensionLaw : public NewtonianLaw
  {
  public:
    /// The constants of the law as its parameter file states them.
    struct Constants
    {
      double fluid_viscosity        = 1.;   ///< eta_f
      double solid_fraction         = 0.3;  ///< phi
      double maximum_solid_fraction = 0.62; ///< phi_m
      double viscosity_exponent     = 2.;   ///< n
    };

    explicit SuspensionLaw(const Constants &constants);
    std::string name() const override { return "suspension"; }

    /// eta_r at solid fraction @p phi: (1 - phi / phi_m)^(-n).
    double relative_viscosity(double phi) const;

    const Constants &law_constants() const { return constants; }

    void report(Summary &summary) const override;

  private:
    Constants constants;
  };

  /// The registration of the suspension law (law_registry.cc lists it).
  LawDescription suspension_law_description();
} // namespace micropolar
