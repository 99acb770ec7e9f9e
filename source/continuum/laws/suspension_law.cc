#include <micropolar/continuum/laws/suspension_law.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/summary.h>

#include <cmath>

namespace micropolar
{
  namespace
  {
    /// (1 - phi / phi_m)^(-n) of @p c at @p phi.
    double relative_viscosity_of(const SuspensionLaw::Constants &c, const double phi)
    {
      return std::pow(1. - phi / c.maximum_solid_fraction, -c.viscosity_exponent);
    }
  } // namespace

  SuspensionLaw::SuspensionLaw(const Constants &constants)
      : NewtonianLaw(20. / 3. * constants.fluid_viscosity *
                     relative_viscosity_of(constants, constants.solid_fraction))
      , constants(constants)
  {
  }

  double SuspensionLaw::relative_viscosity(const double phi) const
  {
    return relative_viscosity_of(constants, phi);
  }

  void SuspensionLaw::report(Summary &summary) const
  {
    NewtonianLaw::report(summary);
    summary.set_measure("relative_viscosity", relative_viscosity(constants.solid_fraction));
    summary.set_measure("suspension_viscosity",
                        constants.fluid_viscosity * relative_viscosity(constants.solid_fraction));
  }

  LawDescription suspension_law_description()
  {
    LawDescription d;
    d.name        = "suspension";
    d.description = "a dense suspension at a uniform solid fraction: shear viscosity eta_f (1 - "
                    "phi/phi_m)^-n";
    d.declare_parameters = [](ParameterHandler &prm) {
      prm.declare_entry("fluid viscosity", "1", Patterns::Anything(), "eta_f (> 0).");
      prm.declare_entry("solid fraction",
                        "0.3",
                        Patterns::Anything(),
                        "phi, uniform (0 <= phi < maximum solid fraction).");
      prm.declare_entry("maximum solid fraction",
                        "0.62",
                        Patterns::Anything(),
                        "phi_m, where the relative viscosity diverges (0 < phi_m <= 1).");
      prm.declare_entry("viscosity exponent",
                        "2",
                        Patterns::Anything(),
                        "n of eta_r = (1 - phi/phi_m)^-n (> 0; 2: Maron-Pierce).");
    };
    d.create = [](ParameterHandler &prm, const std::string &path) {
      SuspensionLaw::Constants c;
      c.fluid_viscosity        = get_positive(prm, path, "fluid viscosity");
      c.maximum_solid_fraction = get_positive(prm, path, "maximum solid fraction");
      require(c.maximum_solid_fraction <= 1.,
              path + "maximum solid fraction",
              prm.get("maximum solid fraction"),
              "a number in (0, 1]");
      c.solid_fraction = get_number(prm, path, "solid fraction");
      require(c.solid_fraction >= 0. && c.solid_fraction < c.maximum_solid_fraction,
              path + "solid fraction",
              prm.get("solid fraction"),
              "a number in [0, maximum solid fraction = " + prm.get("maximum solid fraction") +
                ")");
      c.viscosity_exponent = get_positive(prm, path, "viscosity exponent");
      return std::unique_ptr<ConstitutiveLaw>(std::make_unique<SuspensionLaw>(c));
    };
    return d;
  }
} // namespace micropolar
