#pragma once

#include <deal.II/base/parameter_handler.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace micropolar
{
  using namespace dealii;

  class Summary;

  /**
   * The local state a constitutive law may depend on at one point. The
   * slow-flow laws read omega_hat^2 and the pressure multiplier; the fields
   * of the fast regime (density, fluctuation energy) and the grain radius
   * are carried so that laws of the collisional family take the same input.
   * A scene without a density or fluctuation-energy field fills in the
   * constant bulk density and zero.
   */
  struct LawState
  {
    double omega_hat_squared  = 0.; ///< the dissipation rate measure omega_hat^2 (model.md 2)
    double pressure           = 0.; ///< the pressure: multiplier or constitutive (see below)
    double density            = 0.; ///< the bulk density rho
    double fluctuation_energy = 0.; ///< the fluctuation energy eps per unit mass
    double grain_radius       = 0.; ///< the grain radius a
  };

  /**
   * What a law returns at one point: the dissipation coefficient chi, the
   * constitutive pressure if the law has one, and every derivative the
   * assembly needs for the consistent Newton tangent.
   */
  struct LawResponse
  {
    double chi                        = 0.;
    double d_chi_d_omega_hat_squared  = 0.;
    double d_chi_d_pressure           = 0.;
    double d_chi_d_density            = 0.;
    double d_chi_d_fluctuation_energy = 0.;

    /// The pressure of an equation of state, p(rho, eps, omega_hat^2); only
    /// laws whose pressure_is_constitutive() is true fill these.
    double pressure                        = 0.;
    double d_pressure_d_omega_hat_squared  = 0.;
    double d_pressure_d_density            = 0.;
    double d_pressure_d_fluctuation_energy = 0.;

    /// The bulk density of a dilatant law (is_dilatant()), rho(omega_hat^2,
    /// p), with its derivatives; the others leave these zero and the
    /// material density holds.
    double density                       = 0.;
    double d_density_d_omega_hat_squared = 0.;
    double d_density_d_pressure          = 0.;
  };

  /**
   * The density of a law whose pressure is an equation of state, at a given
   * pressure: the inverse of p(rho, ...) in rho, with its derivatives. The
   * fast-regime formulation has the pressure as its unknown and the density
   * from it (model.md 4.7), which keeps 0 <= rho < rho0 for p >= 0.
   */
  struct DensityResponse
  {
    double density                        = 0.;
    double d_density_d_pressure           = 0.;
    double d_density_d_omega_hat_squared  = 0.;
    double d_density_d_fluctuation_energy = 0.;
  };

  /**
   * A constitutive law of the Kanatani family: Phi = F(omega_hat), the
   * stresses follow from chi = F'(omega_hat)/(k omega_hat). The slow-flow
   * assembly sees chi and its derivatives with respect to omega_hat^2 and
   * the pressure multiplier. A law whose pressure comes from an equation of
   * state (pressure_is_constitutive()) needs the density field of the
   * fast-regime formulation; scenes without it refuse such a law while
   * parsing. Laws are registered by name (registered_laws()) and created
   * from the parameter file through create_law().
   */
  class ConstitutiveLaw
  {
  public:
    virtual ~ConstitutiveLaw() = default;

    /// The density at state.pressure (laws with pressure_is_constitutive()
    /// only); the others throw.
    virtual DensityResponse density_at_pressure(const LawState &state) const;

    /// True for a law whose bulk density depends on the rate and the
    /// pressure (LawResponse::density); the incompressible assembly then
    /// uses it in the body force and inertia.
    virtual bool is_dilatant() const { return false; }

    /// True for a law whose pressure needs the fluctuation energy field.
    virtual bool has_fluctuation_energy() const { return false; }

    /// eps_eq, the fluctuation energy of local equilibrium at @p state
    /// (laws with has_fluctuation_energy() only; 0 for the others).
    virtual double equilibrium_fluctuation_energy(const LawState &) const { return 0.; }

    virtual LawResponse evaluate(const LawState &state) const = 0;

    /// True when chi depends on neither omega_hat nor p (one Newton step).
    virtual bool is_linear() const = 0;

    virtual std::string name() const = 0;

    /// True when the law gives the pressure (an equation of state) instead
    /// of taking it as the multiplier of incompressibility.
    virtual bool pressure_is_constitutive() const { return false; }

    /// The dissipation of the law's rate-independent (plastic) limit at
    /// @p state; zero for laws without a yield stress.
    virtual double plastic_dissipation(const LawState & /*state*/) const { return 0.; }

    /// tan of the angle of repose of the law, for the laws that have one
    /// (the angle-of-repose job needs it).
    virtual std::optional<double> repose_angle_tangent() const { return std::nullopt; }

    /// Writes the law's own entries (its parameters as run) into summary.json.
    virtual void report(Summary & /*summary*/) const {}
  };

  /**
   * A registered law: its name in 'material/law', a description (the
   * documentation of --print-parameters), the declaration of its
   * parameters (inside 'material/NAME') and the factory that reads them.
   */
  struct LawDescription
  {
    std::string                             name;
    std::string                             description;
    std::function<void(ParameterHandler &)> declare_parameters;
    /// Creates the law from the current subsection 'material/NAME'; entry
    /// names in messages start with the given path ("material/NAME/").
    std::function<std::unique_ptr<ConstitutiveLaw>(ParameterHandler &, const std::string &path)>
      create;
  };

  /**
   * Every law the solver knows, in the order of the documentation. Adding a
   * law is one file with its class and its LawDescription, and one line in
   * law_registry.cc.
   */
  const std::vector<LawDescription> &registered_laws();

  /// The names create_law() accepts, for messages and documentation.
  std::vector<std::string> law_names();

  /// The documentation of the 'material/law' entry: each law with its description.
  std::string law_documentation();

  /// Declares the subsection of each law inside the current subsection.
  void declare_law_parameters(ParameterHandler &prm);

  /**
   * Creates the law @p name with its parameters from the current
   * subsection of @p prm; throws InputError for an unknown name or a value
   * out of range.
   */
  std::unique_ptr<ConstitutiveLaw> create_law(const std::string &name, ParameterHandler &prm);
} // namespace micropolar
