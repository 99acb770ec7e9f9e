#include <deal.II/base/mpi.h>

#include <micropolar/continuum/jobs.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/least_squares.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/run_control.h>
#include <micropolar/coupling/calibration_job.h>
#include <micropolar/particles/particle_job.h>

#include "calibration_support.h"

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

// The eta_r(phi) calibration job: an SDPD suspension of rigid bodies in
// Lees-Edwards shear at a list of solid fractions, the relative viscosity
// fitted to (1 - phi/phi_m)^-n, the continuum law 'suspension'.
namespace micropolar::coupling
{
  using dealii::ParameterHandler;

  namespace
  {
    using internal::number;
    using internal::rounded;
    using internal::state_name;

    /// What state @p k imposes, for messages: "phi = 0.3" or "Pi = 1.2".
    std::string state_label(const CalibrationParameters &prm, const unsigned int k)
    {
      return (prm.imposed_pressure() ? "Pi = " : "phi = ") + rounded(prm.state_value(k));
    }

    /// The name of the imposed value in the state files and the tables.
    std::string nominal_name(const CalibrationParameters &prm)
    {
      return prm.imposed_pressure() ? "imposed_particle_pressure" : "nominal_solid_fraction";
    }

    /**
     * The suspension scene of state @p k with its run doubled @p extension
     * times: the particle file with the state's body fraction, seed,
     * placements and output folder set in @p handler.
     */
    particles::ParticleParameters suspension_state(const CalibrationParameters &prm,
                                                   const unsigned int           k,
                                                   const unsigned int           extension,
                                                   ParameterHandler            &handler)
    {
      particles::ParticleParameters::declare(handler);
      read_parameter_file(handler, prm.particle_scene);
      internal::scale_count(handler, "time stepping/steps", double(1ul << extension));
      internal::scale_count(handler, "sampling/start", double(1ul << extension));
      set_entry(handler,
                prm.imposed_pressure() ? "particle pressure/pressure"
                                       : "particles/rigid body fraction",
                number(prm.state_value(k)));
      set_entry(handler, "particles/seed", std::to_string(prm.seed));
      set_entry(handler, "particles/states", std::to_string(prm.seeds_per_state));
      internal::quiet_output_into(handler, prm.output_directory + "/" + state_name(k));
      particles::ParticleParameters p;
      p.parameter_file = prm.particle_scene;
      p.parse(handler);
      return p;
    }

    /// What one state gives: the particle measures and how they were reached.
    struct SuspensionState
    {
      double solid_fraction = 0.;
      /// at imposed particle pressure, phi is measured (in the layer's core)
      double solid_fraction_error = 0.;
      double relative_viscosity = 0., relative_viscosity_error = 0.;
      double drift      = 0.; ///< second half minus first, in combined standard errors
      double fluid_part = 0., lubrication_part = 0., contact_part = 0.;
      double contacts_per_body = 0., largest_overlap = 0.;
      double first_normal_stress_difference = 0., first_normal_stress_difference_error = 0.;
      double shear_rate = 0., fluid_viscosity = 0., fluid_density = 0.;
      double wall_time = 0., extensions = 0., dimension = 2., seeds = 1., steps = 0.;
      /// Boyer et al.'s variables (0 where the particle pressure is not compressive)
      double particle_pressure = 0., particle_pressure_error = 0.;
      double viscous_number = 0., viscous_number_error = 0.;
      double friction = 0., friction_error = 0.;
      bool   steady = false;
      /// the homogenization interface's measures of the state (empty: not coarse-grained)
      CoarseGrainedMeasures coarse_grained;
    };

    /// The state's numbers by their names in state_NN.json.
    const internal::MeasureTable<SuspensionState, 26> state_measures = {
      {{"solid_fraction", &SuspensionState::solid_fraction},
       {"solid_fraction_standard_error", &SuspensionState::solid_fraction_error},
       {"relative_viscosity", &SuspensionState::relative_viscosity},
       {"relative_viscosity_standard_error", &SuspensionState::relative_viscosity_error},
       {"relative_viscosity_drift_in_standard_errors", &SuspensionState::drift},
       {"fluid_viscosity_ratio", &SuspensionState::fluid_part},
       {"lubrication_viscosity_ratio", &SuspensionState::lubrication_part},
       {"contact_viscosity_ratio", &SuspensionState::contact_part},
       {"contacts_per_body", &SuspensionState::contacts_per_body},
       {"largest_overlap_over_diameter", &SuspensionState::largest_overlap},
       {"first_normal_stress_difference", &SuspensionState::first_normal_stress_difference},
       {"first_normal_stress_difference_standard_error",
        &SuspensionState::first_normal_stress_difference_error},
       {"shear_rate", &SuspensionState::shear_rate},
       {"fluid_viscosity", &SuspensionState::fluid_viscosity},
       {"fluid_density", &SuspensionState::fluid_density},
       {"wall_time_s", &SuspensionState::wall_time},
       {"extensions", &SuspensionState::extensions},
       {"dimension", &SuspensionState::dimension},
       {"seeds", &SuspensionState::seeds},
       {"steps", &SuspensionState::steps},
       {"particle_pressure", &SuspensionState::particle_pressure},
       {"particle_pressure_standard_error", &SuspensionState::particle_pressure_error},
       {"viscous_number", &SuspensionState::viscous_number},
       {"viscous_number_standard_error", &SuspensionState::viscous_number_error},
       {"macroscopic_friction", &SuspensionState::friction},
       {"macroscopic_friction_standard_error", &SuspensionState::friction_error}}};

    /**
     * The measures of a suspension run's summary: of one run (block
     * errors) or of an ensemble of placements (the standard error of the
     * ensemble; the mean drift scaled by sqrt(N), the drift of the
     * ensemble mean).
     */
    void read_run_measures(const Summary &s, const unsigned int seeds, SuspensionState &r)
    {
      const auto optional = [&](const std::string &name) {
        return s.has_measure(name) ? s.measure(name) : 0.;
      };
      const bool ensemble        = seeds > 1;
      r.solid_fraction           = s.measure("solid_fraction");
      r.relative_viscosity       = s.measure("shear_viscosity_ratio");
      r.relative_viscosity_error = s.measure(ensemble ? "shear_viscosity_ratio_standard_error"
                                                      : "shear_viscosity_ratio_block_error");
      r.drift =
        s.measure("shear_viscosity_ratio_drift_in_standard_errors") * std::sqrt(double(seeds));
      r.fluid_part                     = optional("fluid_viscosity_ratio");
      r.lubrication_part               = optional("lubrication_viscosity_ratio");
      r.contact_part                   = optional("contact_viscosity_ratio");
      r.contacts_per_body              = optional("contacts_per_body");
      r.largest_overlap                = optional("largest_overlap_over_run");
      r.first_normal_stress_difference = s.measure("first_normal_stress_difference");
      r.first_normal_stress_difference_error =
        optional(ensemble ? "first_normal_stress_difference_standard_error"
                          : "first_normal_stress_difference_block_error");
      const std::string error   = ensemble ? "_standard_error" : "_block_error";
      r.particle_pressure       = optional("particle_pressure");
      r.particle_pressure_error = optional("particle_pressure" + error);
      r.viscous_number          = optional("viscous_number");
      r.viscous_number_error    = optional("viscous_number" + error);
      r.friction                = optional("macroscopic_friction");
      r.friction_error          = optional("macroscopic_friction" + error);
    }

    /**
     * The measures of a run at imposed particle pressure (one run, block
     * errors): the core's solid fraction and shear rate, the planes'
     * pressure, the layer's J, mu and eta_r; steady when the layer's shear
     * stress and the core's fraction both drift by at most the criterion.
     */
    void read_layer_measures(const Summary &s, const double criterion, SuspensionState &r)
    {
      r.solid_fraction           = s.measure("core_solid_fraction");
      r.solid_fraction_error     = s.measure("core_solid_fraction_block_error");
      r.relative_viscosity       = s.measure("layer_viscosity_ratio");
      r.relative_viscosity_error = s.measure("layer_viscosity_ratio_block_error");
      const double drifts[2]     = {s.measure("layer_shear_stress_drift_in_standard_errors"),
                                    s.measure("core_solid_fraction_drift_in_standard_errors")};
      r.drift = std::abs(drifts[0]) >= std::abs(drifts[1]) ? drifts[0] : drifts[1];
      r.contacts_per_body =
        s.has_measure("contacts_per_body") ? s.measure("contacts_per_body") : 0.;
      r.largest_overlap         = s.measure("largest_overlap_over_run");
      r.particle_pressure       = s.measure("plane_pressure");
      r.particle_pressure_error = s.measure("plane_pressure_block_error");
      r.viscous_number          = s.measure("viscous_number");
      r.viscous_number_error    = s.measure("viscous_number_block_error");
      r.friction                = s.measure("macroscopic_friction");
      r.friction_error          = s.measure("macroscopic_friction_block_error");
      r.shear_rate              = s.measure("core_shear_rate");
      r.steady                  = std::abs(r.drift) <= criterion;
    }

    /**
     * Runs state @p k to a steady state (its run doubled up to
     * max_extensions times while the halves of the sampled window differ
     * by more than the criterion). Returns the particle job's exit code.
     */
    int run_state(const CalibrationParameters &prm, const unsigned int k, SuspensionState &result)
    {
      const auto attempt = [&](const unsigned int extension, bool &steady) {
        ParameterHandler                          handler;
        const particles::ParticleParameters       p = suspension_state(prm, k, extension, handler);
        Summary                                   s;
        std::unique_ptr<ShearStateCoarseGraining> observer;
        if (prm.coarse_graining_interval > 0) // the module's 8 blocks
          observer = std::make_unique<ShearStateCoarseGraining>(
            prm.coarse_graining_width, 2. * p.body_radius, prm.coarse_graining_interval, 8);
        const int code = particles::run_particle_job(p, handler, MPI_COMM_SELF, &s, observer.get());
        if (code != exit_success)
          return code;
        result.coarse_grained =
          coarse_grained_measures(s, prm.seeds_per_state > 1 ? "_standard_error" : "_block_error");
        if (prm.imposed_pressure())
          read_layer_measures(s, prm.steady_criterion, result);
        else
          {
            read_run_measures(s, prm.seeds_per_state, result);
            result.shear_rate = p.settings.shear_rate;
            result.steady     = std::abs(result.drift) <= prm.steady_criterion;
          }
        result.fluid_viscosity = p.settings.viscosity;
        result.fluid_density   = p.settings.equation_of_state.reference_density;
        result.extensions      = extension;
        result.dimension       = p.dimension;
        result.seeds           = prm.seeds_per_state;
        result.steps           = p.steps;
        steady                 = result.steady;
        if (prm.progress)
          std::cout << "calibration: " << state_name(k) << " " << state_label(prm, k)
                    << ": phi = " << rounded(result.solid_fraction)
                    << ", eta_r = " << rounded(result.relative_viscosity) << " +- "
                    << rounded(result.relative_viscosity_error, 2)
                    << (prm.imposed_pressure() // the layer's parts are not separated
                          ? std::string(" (the layer's)")
                          : " (lubrication " + rounded(result.lubrication_part, 3) + ", contacts " +
                              rounded(result.contact_part, 3) + ")")
                    << (prm.closure == "mu(J)"
                          ? ", J = " + rounded(result.viscous_number) + " +- " +
                              rounded(result.viscous_number_error, 2) + ", mu = " +
                              rounded(result.friction) + " +- " + rounded(result.friction_error, 2)
                          : std::string())
                    << ", drift " << rounded(result.drift, 2) << " standard errors"
                    << (result.steady ? " (steady)" : " (not steady)") << std::endl;
        return code;
      };
      return internal::run_until_steady(prm.max_extensions, attempt, result.wall_time);
    }

    /// eta_r(phi) = (1 - phi/phi_m)^-n, c = {phi_m, n}; not finite for phi >= phi_m.
    double relative_viscosity_of(const std::vector<double> &c,
                                 const double               phi,
                                 std::vector<double>       &gradient)
    {
      const double gap = 1. - phi / c[0];
      if (!(gap > 0.))
        {
          gradient = {0., 0.};
          return std::numeric_limits<double>::quiet_NaN();
        }
      const double eta = std::pow(gap, -c[1]);
      gradient         = {-eta * c[1] * phi / (c[0] * c[0] * gap), -eta * std::log(gap)};
      return eta;
    }

    LeastSquaresFit fit_closure(const std::vector<SuspensionState> &states)
    {
      std::vector<double> phi, eta, error;
      for (const auto &s : states)
        {
          phi.push_back(s.solid_fraction);
          eta.push_back(s.relative_viscosity);
          error.push_back(s.relative_viscosity_error);
        }
      const double densest = *std::max_element(phi.begin(), phi.end());
      return fit_nonlinear_least_squares(
        relative_viscosity_of, {std::min(1., 1.5 * densest), 2.}, phi, eta, error);
    }

    /// The law section of calibrated.prm and of the continuum cells, at solid fraction @p phi.
    std::vector<std::pair<std::string, std::string>>
    law_entries(const LeastSquaresFit &fit, const SuspensionState &any, const double phi)
    {
      return {{"material/law", "suspension"},
              {"material/density", number(any.fluid_density)},
              {"material/suspension/fluid viscosity", number(any.fluid_viscosity)},
              {"material/suspension/maximum solid fraction", number(fit.coefficients[0])},
              {"material/suspension/viscosity exponent", number(fit.coefficients[1])},
              {"material/suspension/solid fraction", number(phi)}};
    }

    std::string calibrated_prm(const CalibrationParameters        &prm,
                               const LeastSquaresFit              &fit,
                               const std::vector<SuspensionState> &states)
    {
      std::ostringstream out;
      out << "# The eta_r(phi) law of a suspension calibrated from its simple shear in SDPD\n"
          << "# (micropolar, set module = calibration; model.md 3b). Include it in a\n"
          << "# continuum scene and set the scene's solid fraction after the include:\n"
          << "#   include calibrated.prm\n"
          << "#   subsection material\n"
          << "#     subsection suspension\n"
          << "#       set solid fraction = 0.3\n"
          << "#     end\n"
          << "#   end\n"
          << "# Provenance:\n"
          << "#   calibration file: " << prm.parameter_file << "\n"
          << "#   particle scene:   " << prm.particle_scene << " (dimension " << states[0].dimension
          << ", seeds " << prm.seed << " to " << prm.seed + prm.seeds_per_state - 1
          << " per state, shear rate " << rounded(states[0].shear_rate) << ")\n"
          << internal::fitted_measures_comment(prm)
          << "#   states (phi measured, eta_r, its parts fluid/lubrication/contact, steps, "
             "doublings, drift in standard errors):\n";
      for (const auto &s : states)
        out << "#     phi = " << rounded(s.solid_fraction)
            << "  eta_r = " << rounded(s.relative_viscosity) << " +- "
            << rounded(s.relative_viscosity_error, 2) << "  parts " << rounded(s.fluid_part, 3)
            << "/" << rounded(s.lubrication_part, 3) << "/" << rounded(s.contact_part, 3)
            << "  steps " << s.steps << "  doublings " << s.extensions << "  drift "
            << rounded(s.drift, 2) << "\n";
      out << "# Fit of eta_r = (1 - phi/phi_m)^-n (weighted by the standard errors;\n"
          << "# uncertainties from the covariance):\n"
          << "#   phi_m = " << rounded(fit.coefficients[0]) << " +- "
          << rounded(fit.standard_error(0), 2) << "\n"
          << "#   n     = " << rounded(fit.coefficients[1]) << " +- "
          << rounded(fit.standard_error(1), 2) << "   (chi^2 per degree of freedom "
          << rounded(internal::chi_squared_per_degree_of_freedom(fit), 3) << ")\n"
          << "subsection material\n"
          << "  set density = " << number(states[0].fluid_density) << "\n"
          << "  set law     = suspension\n"
          << "  subsection suspension\n"
          << "    set fluid viscosity        = " << number(states[0].fluid_viscosity) << "\n"
          << "    set maximum solid fraction = " << number(fit.coefficients[0]) << "\n"
          << "    set viscosity exponent     = " << number(fit.coefficients[1]) << "\n"
          << "    set solid fraction         = " << number(states[states.size() / 2].solid_fraction)
          << "\n"
          << "  end\n";
      out << "end\n";
      return out.str();
    }

    /// The continuum Couette cell with the calibrated law at the state's solid fraction.
    Summary continuum_state(const CalibrationParameters &prm,
                            const LeastSquaresFit       &fit,
                            const SuspensionState       &state,
                            const unsigned int           k,
                            int                         &code)
    {
      return internal::run_continuum_cell(prm,
                                          k,
                                          law_entries(fit, state, state.solid_fraction),
                                          {{"shear_rate", state.shear_rate}},
                                          code);
    }

    // ---- mu(J) and phi(J) (closure = mu(J)) ----

    /**
     * The fitted mu(J) closure of model.md 3b. phi(J) = phi_c / (1 +
     * J^(1/2)) gives phi_c from the states' (phi, J), fitted as J(phi) =
     * (phi_c/phi - 1)^2 weighted by the errors of J (phi is imposed). The
     * friction mu_1 + (mu_2 - mu_1)/(1 + J_0/J) + J + 5/2 phi_c J^(1/2) has a
     * contact part that changes from mu_1 to mu_2 around J_0; with states
     * far above J_0 (Boyer et al.: J_0 = 0.005) only its limit is seen, so
     * the constant form fits the rate-independent contact friction mu_c =
     * mu_1 = mu_2; the full form fits all three (calibration/friction form;
     * both weighted by the errors of mu, phi_c from the first fit).
     */
    struct FrictionClosure
    {
      LeastSquaresFit dilatancy, friction;
      bool            full = false; ///< friction: {mu_1, mu_2, J_0}; else {mu_c}
      double          phi_c() const { return dilatancy.coefficients[0]; }
      double          mu_c() const { return friction.coefficients[0]; }
      double          mu_1() const { return friction.coefficients[0]; }
      double          mu_2() const { return friction.coefficients[full ? 1 : 0]; }
      double          J_0() const { return full ? friction.coefficients[2] : 0.; }
      /// The contact part of the friction at @p J.
      double contact_friction(const double J) const
      {
        return full ? mu_1() + (mu_2() - mu_1()) * J / (J + J_0()) : mu_c();
      }
      double stress_ratio(const double J) const
      {
        return contact_friction(J) + J + 2.5 * phi_c() * std::sqrt(J);
      }
      double solid_fraction(const double J) const { return phi_c() / (1. + std::sqrt(J)); }
    };

    /// J(phi) = (phi_c/phi - 1)^2 of c = {phi_c}; not finite for phi >= phi_c.
    double
    viscous_number_of(const std::vector<double> &c, const double phi, std::vector<double> &gradient)
    {
      const double root = c[0] / phi - 1.;
      if (!(root > 0.))
        {
          gradient = {0.};
          return std::numeric_limits<double>::quiet_NaN();
        }
      gradient = {2. * root / phi};
      return root * root;
    }

    /// phi(J) = phi_c / (1 + J^(1/2)) of c = {phi_c}.
    double
    solid_fraction_of(const std::vector<double> &c, const double J, std::vector<double> &gradient)
    {
      const double divisor = 1. + std::sqrt(J);
      gradient             = {1. / divisor};
      return c[0] / divisor;
    }

    /**
     * The fits of FrictionClosure. At imposed solid fractions phi is exact
     * and J(phi) is fitted; at imposed particle pressures both are
     * measured, so phi(J) is fitted with each state's effective variance
     * sigma_phi^2 + (dphi/dJ sigma_J)^2 (the slope at the first pass's
     * phi_c, then once again at the second's).
     */
    FrictionClosure fit_friction_closure(const std::vector<SuspensionState> &states,
                                         const bool                          measured_fraction,
                                         const bool                          full)
    {
      std::vector<double> phi, J, J_error, mu_error;
      for (const auto &s : states)
        {
          phi.push_back(s.solid_fraction);
          J.push_back(s.viscous_number);
          J_error.push_back(s.viscous_number_error);
          mu_error.push_back(s.friction_error);
        }
      FrictionClosure c;
      if (measured_fraction)
        {
          // phi_c of an unweighted first pass, then the effective variances
          double phi_c = 0.;
          for (unsigned int k = 0; k < states.size(); ++k)
            phi_c += phi[k] * (1. + std::sqrt(J[k])) / states.size();
          for (unsigned int pass = 0; pass < 2; ++pass)
            {
              std::vector<double> error;
              for (const auto &s : states)
                {
                  const double root  = std::sqrt(s.viscous_number);
                  const double slope = phi_c / (2. * root * (1. + root) * (1. + root));
                  error.push_back(
                    std::hypot(s.solid_fraction_error, slope * s.viscous_number_error));
                }
              c.dilatancy = fit_nonlinear_least_squares(solid_fraction_of, {phi_c}, J, phi, error);
              phi_c       = c.phi_c();
            }
        }
      else
        {
          const double densest = *std::max_element(phi.begin(), phi.end());
          c.dilatancy          = fit_nonlinear_least_squares(
            viscous_number_of, {std::min(0.99, 1.4 * densest)}, phi, J, J_error);
        }
      std::vector<std::vector<double>> design;
      std::vector<double>              contact;
      for (const auto &s : states)
        {
          design.push_back({1.});
          contact.push_back(s.friction - s.viscous_number -
                            2.5 * c.phi_c() * std::sqrt(s.viscous_number));
        }
      c.friction = fit_least_squares(design, contact, mu_error);
      if (full)
        {
          // from mu_1 about the lowest contact part (kept positive)
          const double low = *std::min_element(contact.begin(), contact.end());
          c.friction       = internal::fit_saturating_friction(
            J, contact, mu_error, std::max(0.5 * low, low - 0.02));
          c.full = true;
        }
      return c;
    }

    /// The law section of calibrated.prm and of the continuum cells.
    std::vector<std::pair<std::string, std::string>>
    friction_law_entries(const FrictionClosure &c, const SuspensionState &any)
    {
      return {{"material/law", "viscous"},
              {"material/density", number(any.fluid_density)},
              {"material/viscous/fluid viscosity", number(any.fluid_viscosity)},
              {"material/viscous/static friction", number(c.mu_1())},
              {"material/viscous/limiting friction", number(c.mu_2())},
              {"material/viscous/reference viscous number", c.full ? number(c.J_0()) : "0.005"},
              {"material/viscous/critical solid fraction", number(c.phi_c())},
              {"material/viscous/fluid density", number(any.fluid_density)},
              {"material/viscous/particle density", ""}};
    }

    /// The comment of calibrated.prm on the friction fit.
    std::string friction_fit_comment(const FrictionClosure              &c,
                                     const std::vector<SuspensionState> &states)
    {
      const auto        &f    = c.friction;
      const std::string  chi2 = rounded(internal::chi_squared_per_degree_of_freedom(f), 3);
      std::ostringstream out;
      if (c.full)
        {
          out << "#   mu(J) = mu_1 + (mu_2 - mu_1)/(1 + J_0/J) + J + 5/2 phi_c J^(1/2):\n"
              << "#     mu_1 = " << rounded(c.mu_1()) << " +- " << rounded(f.standard_error(0), 2)
              << "  mu_2 = " << rounded(c.mu_2()) << " +- " << rounded(f.standard_error(1), 2)
              << "  J_0 = " << rounded(c.J_0()) << " +- " << rounded(f.standard_error(2), 2)
              << "  (chi^2 per degree of freedom " << chi2 << ")\n";
          return out.str();
        }
      double lowest = std::numeric_limits<double>::infinity();
      for (const auto &s : states)
        lowest = std::min(lowest, s.viscous_number);
      out << "#   mu(J) = mu_c + J + 5/2 phi_c J^(1/2):  mu_c = " << rounded(c.mu_c()) << " +- "
          << rounded(f.standard_error(0), 2) << "  (chi^2 per degree of freedom " << chi2 << ")\n"
          << "# The states lie above J = " << rounded(lowest)
          << ": the contact friction's change from mu_1 to mu_2 around J_0 is not\n"
          << "# resolved, so mu_1 = mu_2 = mu_c (J_0 then plays no part).\n";
      return out.str();
    }

    std::string friction_calibrated_prm(const CalibrationParameters        &prm,
                                        const FrictionClosure              &c,
                                        const std::vector<SuspensionState> &states)
    {
      std::ostringstream out;
      const bool         pressure = prm.imposed_pressure();
      out << "# The mu(J) law of a suspension calibrated from its simple shear in SDPD at\n"
          << (pressure ? "# imposed particle pressures (the layer between the scene's permeable "
                         "planes;\n# phi, J and mu measured in its core)"
                       : "# imposed solid fractions")
          << " (micropolar, set module = calibration; model.md 3b).\n"
          << "# Include it in a continuum scene: include calibrated.prm\n"
          << "# Provenance:\n"
          << "#   calibration file: " << prm.parameter_file << "\n"
          << "#   particle scene:   " << prm.particle_scene << " (dimension " << states[0].dimension
          << ", seeds " << prm.seed << " to " << prm.seed + prm.seeds_per_state - 1
          << " per state, shear rate " << rounded(states[0].shear_rate)
          << (pressure ? " in the core" : "") << ")\n"
          << internal::fitted_measures_comment(prm) << "#   states ("
          << (pressure ? "imposed Pi, " : "")
          << "phi measured, particle pressure Pi, J = eta_f gamma_dot / Pi,\n"
          << "#   mu = tau / Pi, steps, doublings, drift of " << (pressure ? "tau or phi" : "eta_r")
          << " in standard errors):\n";
      for (unsigned int k = 0; k < states.size(); ++k)
        {
          const SuspensionState &s = states[k];
          out << "#     " << (pressure ? "imposed Pi = " + rounded(prm.state_value(k)) + "  " : "")
              << "phi = " << rounded(s.solid_fraction)
              << (pressure ? " +- " + rounded(s.solid_fraction_error, 2) : "")
              << "  Pi = " << rounded(s.particle_pressure) << " +- "
              << rounded(s.particle_pressure_error, 2) << "  J = " << rounded(s.viscous_number)
              << " +- " << rounded(s.viscous_number_error, 2) << "  mu = " << rounded(s.friction)
              << " +- " << rounded(s.friction_error, 2) << "  steps " << s.steps << "  doublings "
              << s.extensions << "  drift " << rounded(s.drift, 2) << "\n";
        }
      out << "# Fits (weighted by the standard errors; uncertainties from the covariance):\n"
          << (pressure ? "#   (phi(J): the errors of phi with those of J carried through the law)\n"
                       : "")
          << "#   phi(J) = phi_c / (1 + J^(1/2)):  phi_c = " << rounded(c.phi_c()) << " +- "
          << rounded(c.dilatancy.standard_error(0), 2) << "  (chi^2 per degree of freedom "
          << rounded(internal::chi_squared_per_degree_of_freedom(c.dilatancy), 3) << ")\n"
          << friction_fit_comment(c, states) << "subsection material\n"
          << "  set density = " << number(states[0].fluid_density) << "\n"
          << "  set law     = viscous\n"
          << "  subsection viscous\n"
          << "    set fluid viscosity          = " << number(states[0].fluid_viscosity) << "\n"
          << "    set static friction          = " << number(c.mu_1()) << "\n"
          << "    set limiting friction        = " << number(c.mu_2()) << "\n"
          << (c.full ? "    set reference viscous number = " + number(c.J_0()) + "\n" : "")
          << "    set critical solid fraction  = " << number(c.phi_c()) << "\n"
          << "    set fluid density            = " << number(states[0].fluid_density) << "\n"
          << "  end\n"
          << "end\n";
      return out.str();
    }

    /**
     * The conclusion of closure = mu(J): the fits, calibrated.prm, and the
     * continuum Couette cell of every state at its shear rate and particle
     * pressure, whose stress ratio is compared with the particles' mu and
     * whose J gives the law's phi(J) against the particles' phi.
     */
    void conclude_friction(const CalibrationParameters        &prm,
                           const std::vector<SuspensionState> &states,
                           Summary                            &summary)
    {
      const std::string &dir = prm.output_directory;
      for (unsigned int k = 0; k < states.size(); ++k)
        if (!(states[k].particle_pressure > 0.) || !(states[k].viscous_number_error > 0.) ||
            !(states[k].friction_error > 0.))
          throw std::runtime_error(
            state_name(k) + " (" + state_label(prm, k) +
            ") has no compressive particle pressure with an error (Pi = " +
            rounded(states[k].particle_pressure) +
            "): mu(J) needs states dense enough for the forces between bodies to push them apart");
      const FrictionClosure c =
        fit_friction_closure(states, prm.imposed_pressure(), prm.friction_form == "full");
      double densest = 0.;
      for (const auto &s : states)
        densest = std::max(densest, s.solid_fraction);
      if (!(c.phi_c() > densest) || !(c.phi_c() < 1.) || !(c.mu_1() > 0.) ||
          !(c.mu_2() >= c.mu_1()) || (c.full && !(c.J_0() > 0.)))
        throw std::runtime_error(
          "the fit gives constants outside the law's range (phi_c = " + rounded(c.phi_c()) +
          (c.full ? ", mu_1 = " + rounded(c.mu_1()) + ", mu_2 = " + rounded(c.mu_2()) +
                      ", J_0 = " + rounded(c.J_0())
                  : ", mu_c = " + rounded(c.mu_c())) +
          "): mu(J) does not describe these states");
      write_file_atomically(dir + "/calibrated.prm", friction_calibrated_prm(prm, c, states));
      summary.set_measure("critical_solid_fraction", c.phi_c());
      summary.set_measure("critical_solid_fraction_standard_error", c.dilatancy.standard_error(0));
      summary.set("friction_form", prm.friction_form);
      if (c.full)
        {
          const std::vector<std::string> names = {
            "static_contact_friction", "limiting_contact_friction", "reference_viscous_number"};
          for (unsigned int j = 0; j < 3; ++j)
            {
              summary.set_measure(names[j], c.friction.coefficients[j]);
              summary.set_measure(names[j] + "_standard_error", c.friction.standard_error(j));
            }
        }
      else
        {
          summary.set_measure("contact_friction", c.mu_c());
          summary.set_measure("contact_friction_standard_error", c.friction.standard_error(0));
        }
      summary.set_measure("dilatancy_chi_squared_per_degree_of_freedom",
                          internal::chi_squared_per_degree_of_freedom(c.dilatancy));
      summary.set_measure("friction_chi_squared_per_degree_of_freedom",
                          internal::chi_squared_per_degree_of_freedom(c.friction));

      std::ostringstream csv;
      csv << "state," << nominal_name(prm)
          << ",solid_fraction,particle_pressure,"
             "particle_pressure_error,viscous_number,viscous_number_error,friction,friction_error,"
             "fitted_friction,continuum_friction,relative_difference,fitted_solid_fraction,"
             "continuum_solid_fraction,solid_fraction_error,relative_viscosity,steps,doublings,"
             "seeds,particle_wall_time_s,continuum_wall_time_s,coarse_grained_solid_fraction,"
             "coarse_grained_solid_fraction_error,coarse_grained_friction,"
             "coarse_grained_friction_error,coarse_grained_viscous_number,"
             "coarse_grained_viscous_number_error\n";
      csv << std::setprecision(10);
      double       continuum_time = 0.;
      unsigned int within = 0, within_J = 0, within_phi = 0;
      for (unsigned int k = 0; k < states.size(); ++k)
        {
          const SuspensionState &s   = states[k];
          auto                   law = friction_law_entries(c, s);
          law.emplace_back("boundary conditions/pressure level", number(s.particle_pressure));
          int           run_code  = exit_success;
          const Summary continuum = internal::run_continuum_cell(
            prm,
            k,
            law,
            {{"shear_rate", s.shear_rate}, {"pressure", s.particle_pressure}},
            run_code);
          if (run_code != exit_success)
            throw std::runtime_error("the continuum cell of " + state_name(k) +
                                     " failed with exit code " + std::to_string(run_code));
          const double p_c      = continuum.measure("mean_pressure");
          const double mu_c     = continuum.measure("mean_shear_stress") / p_c;
          const double J_c      = s.fluid_viscosity * continuum.measure("mean_shear_rate") / p_c;
          const double phi_c    = c.solid_fraction(J_c);
          const double d        = (mu_c - s.friction) / s.friction;
          const double run_time = continuum.number_entry("wall_time_s");
          continuum_time += run_time;
          const bool ok = std::abs(mu_c - s.friction) <= s.friction_error;
          within += ok ? 1 : 0;
          // the law's J at the particles' phi, against their J
          std::vector<double> gradient;
          const double        J_law =
            viscous_number_of(c.dilatancy.coefficients, s.solid_fraction, gradient);
          const bool ok_J = std::abs(J_law - s.viscous_number) <= s.viscous_number_error;
          within_J += ok_J ? 1 : 0;
          // at imposed pressure phi is measured: the law's phi at the
          // continuum cell's J against it
          const bool ok_phi = std::abs(phi_c - s.solid_fraction) <= s.solid_fraction_error;
          within_phi += ok_phi ? 1 : 0;
          summary.add_table_row("states",
                                internal::with_coarse_grained(
                                  s.coarse_grained,
                                  {{nominal_name(prm), prm.state_value(k)},
                                   {"solid_fraction", s.solid_fraction},
                                   {"solid_fraction_standard_error", s.solid_fraction_error},
                                   {"particle_pressure", s.particle_pressure},
                                   {"particle_pressure_standard_error", s.particle_pressure_error},
                                   {"shear_rate", s.shear_rate},
                                   {"viscous_number", s.viscous_number},
                                   {"viscous_number_standard_error", s.viscous_number_error},
                                   {"friction", s.friction},
                                   {"friction_standard_error", s.friction_error},
                                   {"fitted_friction", c.stress_ratio(s.viscous_number)},
                                   {"continuum_friction", mu_c},
                                   {"relative_difference", d},
                                   {"within_standard_error", ok ? 1. : 0.},
                                   {"continuum_solid_fraction", phi_c},
                                   {"solid_fraction_relative_difference",
                                    (phi_c - s.solid_fraction) / s.solid_fraction},
                                   {"viscous_number_within_standard_error", ok_J ? 1. : 0.},
                                   {"solid_fraction_within_standard_error", ok_phi ? 1. : 0.},
                                   {"particle_wall_time_s", s.wall_time},
                                   {"continuum_wall_time_s", run_time}}));
          csv << k << ',' << prm.state_value(k) << ',' << s.solid_fraction << ','
              << s.particle_pressure << ',' << s.particle_pressure_error << ',' << s.viscous_number
              << ',' << s.viscous_number_error << ',' << s.friction << ',' << s.friction_error
              << ',' << c.stress_ratio(s.viscous_number) << ',' << mu_c << ',' << d << ','
              << c.solid_fraction(s.viscous_number) << ',' << phi_c << ',' << s.solid_fraction_error
              << ',' << s.relative_viscosity << ',' << s.steps << ',' << s.extensions << ','
              << s.seeds << ',' << s.wall_time << ',' << run_time;
          internal::write_coarse_grained(
            s.coarse_grained, {"solid_fraction", "macroscopic_friction", "viscous_number"}, csv);
          csv << '\n';
          if (prm.progress)
            std::cout << "calibration: continuum at " << state_name(k) << ": mu = " << rounded(mu_c)
                      << " (particles " << rounded(s.friction) << " +- "
                      << rounded(s.friction_error, 2) << "), phi(J) = " << rounded(phi_c)
                      << " (particles " << rounded(s.solid_fraction) << ")" << std::endl;
        }
      write_file_atomically(dir + "/calibration.csv", csv.str());
      {
        double lowest = std::numeric_limits<double>::infinity(), highest = 0.;
        for (const auto &s : states)
          {
            lowest  = std::min(lowest, s.viscous_number);
            highest = std::max(highest, s.viscous_number);
          }
        std::vector<std::vector<double>> curve;
        for (unsigned int j = 0; j <= 100; ++j)
          {
            const double J = 0.5 * lowest * std::pow(4. * highest / lowest, j / 100.);
            curve.push_back({J, c.stress_ratio(J), c.solid_fraction(J)});
          }
        internal::write_figure(dir,
                               {{"viscous_number",
                                 "friction",
                                 "friction_error",
                                 "continuum_friction",
                                 "friction",
                                 "viscous number J",
                                 "macroscopic friction mu = tau / Pi",
                                 true},
                                {"viscous_number",
                                 "solid_fraction",
                                 "solid_fraction_error",
                                 "continuum_solid_fraction",
                                 "solid_fraction",
                                 "viscous number J",
                                 "solid fraction phi",
                                 true}},
                               {"friction", "solid_fraction"},
                               curve,
                               summary);
      }
      summary.set_measure("continuum_run_time_s", continuum_time);
      summary.set_measure("states_within_standard_error", within);
      summary.set_measure("states_viscous_number_within_standard_error", within_J);
      if (prm.imposed_pressure())
        summary.set_measure("states_solid_fraction_within_standard_error", within_phi);
      summary.set_measure("states", states.size());
    }

    /**
     * The homogenization interface's measures of @p state in place of the
     * module's, for calibration/fitted measures = homogenization interface.
     * eta_r(phi): the coarse-grained eta_r (phi is the box's, imposed).
     * mu(J) at imposed fractions: the coarse-grained particle pressure, J
     * and mu. At imposed pressures: the core's coarse-grained phi and shear
     * rate, and J and mu of its shear rate and shear stress at the planes'
     * pressure (which stays the module's).
     */
    void use_coarse_grained(const CalibrationParameters &prm,
                            SuspensionState             &state,
                            const std::string           &name)
    {
      const auto take = [&](const std::string &measure, double &value, double &error) {
        const auto m = internal::coarse_grained(state.coarse_grained, measure, name);
        value        = m[0];
        error        = m[1];
      };
      if (prm.closure != "mu(J)")
        {
          take("relative_viscosity", state.relative_viscosity, state.relative_viscosity_error);
          return;
        }
      if (!prm.imposed_pressure())
        {
          take("viscous_number", state.viscous_number, state.viscous_number_error);
          take("macroscopic_friction", state.friction, state.friction_error);
          take("particle_pressure", state.particle_pressure, state.particle_pressure_error);
          return;
        }
      // the core's shear stress and shear rate at the planes' pressure, as
      // the interface's own coarse_grained_macroscopic_friction and
      // viscous_number (recomputed here, so that state files of the first
      // version, which divided by each sample's plane pressure, fit alike)
      const auto tau       = internal::coarse_grained(state.coarse_grained, "shear_stress", name);
      const auto rate      = internal::coarse_grained(state.coarse_grained, "shear_rate", name);
      const auto at_planes = [&](const std::array<double, 2> &mean, double &value, double &error) {
        const auto r =
          at_plane_pressure(mean, state.particle_pressure, state.particle_pressure_error);
        value = r[0];
        error = r[1];
      };
      take("solid_fraction", state.solid_fraction, state.solid_fraction_error);
      state.shear_rate = rate[0];
      at_planes(tau, state.friction, state.friction_error);
      at_planes({{state.fluid_viscosity * rate[0], state.fluid_viscosity * rate[1]}},
                state.viscous_number,
                state.viscous_number_error);
    }
  } // namespace

  void check_suspension_scenes(const CalibrationParameters &p)
  {
    // the particle scene as every state runs it: a Lees-Edwards shear of
    // randomly placed bodies, with samples for the 8 blocks
    {
      ParameterHandler              handler;
      particles::ParticleParameters s;
      try
        {
          s = suspension_state(p, 0, 0, handler);
        }
      catch (const InputError &e)
        {
          throw InputError("calibration/particle scene",
                           p.particle_scene,
                           std::string("an SDPD scene (set module = particles) of randomly "
                                       "placed bodies in Lees-Edwards shear (the scene with the "
                                       "state's entries set: ") +
                             e.what() + ")");
        }
      require(s.settings.shear_rate != 0. && !s.settings.walls,
              "calibration/particle scene",
              p.particle_scene,
              "a scene in Lees-Edwards shear (particles/shear rate != 0, no walls)");
      require(s.settings.permeable_planes.enabled == p.imposed_pressure(),
              "calibration/particle scene",
              p.particle_scene,
              p.imposed_pressure()
                ? "a scene sheared at imposed particle pressure (particle pressure/enabled = true, "
                  "as prm/sdpd_suspension_pressure_rough.prm), for calibration/state variable = "
                  "particle pressure"
                : "a scene at imposed solid fraction (particle pressure/enabled = false), for "
                  "calibration/state variable = solid fraction");
      const unsigned long samples =
        s.steps >= s.sample_start ? (s.steps - s.sample_start) / s.sample_interval + 1 : 0;
      require(samples >= 16,
              "calibration/particle scene",
              p.particle_scene,
              "a scene with at least 16 samples (8 blocks of 2; it has " + std::to_string(samples) +
                ")");
      if (p.coarse_graining_interval > 0)
        {
          // twice the kernel's support and a pair force's branch (at most
          // 1.5 body diameters: lubrication's reach) in every periodic length
          const double diameter = 2. * s.body_radius;
          double       shortest = s.settings.box_lengths[0];
          for (unsigned int d = 1; d < s.dimension; ++d)
            shortest = std::min(shortest, s.settings.box_lengths[d]);
          const double largest = (shortest - 1.5 * diameter) / (2. * diameter);
          require(p.coarse_graining_width <= largest,
                  "calibration/coarse-graining width",
                  rounded(p.coarse_graining_width, 3),
                  "at most " + rounded(largest, 3) +
                    " body diameters for this scene (twice the kernel's support and 1.5 "
                    "diameters, the reach of a pair force between bodies, within its shortest "
                    "periodic length " +
                    rounded(shortest, 3) + ")");
          require(samples / p.coarse_graining_interval >= 16,
                  "calibration/coarse-graining interval",
                  std::to_string(p.coarse_graining_interval),
                  "at most " + std::to_string(samples / 16) +
                    " for this scene (16 coarse-grained samples of its " + std::to_string(samples) +
                    " samples, 8 blocks of 2), or 0");
        }
    }
    // the continuum scene with a placeholder law of the same form
    {
      ParameterHandler continuum;
      Parameters::declare(continuum);
      read_parameter_file(continuum, p.continuum_scene);
      const bool friction = p.closure == "mu(J)";
      set_entry(continuum, "material/law", friction ? "viscous" : "suspension");
      if (friction)
        internal::set_function_constants(continuum, {{"shear_rate", 1.}, {"pressure", 1.}});
      else
        internal::set_function_constants(continuum, {{"shear_rate", 1.}});
      try
        {
          // a closed cell (its pressure level can be set: no traction-free
          // boundary), solved steady
          set_entry(continuum, "boundary conditions/pressure level", friction ? "1" : "0");
          const Parameters cell = parse_and_check(continuum, p.continuum_scene);
          continuum.enter_subsection("time stepping");
          const std::string scheme = continuum.get("scheme");
          continuum.leave_subsection();
          require(cell.time_scheme == TimeScheme::steady, "time stepping/scheme", scheme, "steady");
        }
      catch (const InputError &e)
        {
          throw InputError("calibration/continuum scene",
                           p.continuum_scene,
                           std::string("a continuum Couette cell whose lid moves at shear_rate "
                                       "(as prm/suspension_couette.prm, or "
                                       "prm/viscous_couette.prm for mu(J); the scene with the "
                                       "state's entries set: ") +
                             e.what() + ")");
        }
    }
  }

  int run_suspension_calibration(const CalibrationParameters &prm,
                                 MPI_Comm                     comm,
                                 Summary                     *summary_out)
  {
    const unsigned int    n   = n_states(prm);
    const std::string    &dir = prm.output_directory;
    internal::StateRunner runner;
    runner.label    = [&](const unsigned int k) { return state_label(prm, k); };
    runner.reusable = [&](const Summary &done, const unsigned int k) {
      return done.has_measure(nominal_name(prm)) &&
             done.measure(nominal_name(prm)) == prm.state_value(k) &&
             done.measure("seed") == double(prm.seed) &&
             done.measure("seeds") == double(prm.seeds_per_state) && done.measure("steady") > 0.5;
    };
    runner.run = [&](const unsigned int k, Summary &state_file) {
      SuspensionState result;
      const int       code = run_state(prm, k, result);
      state_file           = internal::state_file(
        state_measures, result, nominal_name(prm), prm.state_value(k), prm.seed);
      write_measures(result.coarse_grained, state_file);
      return code;
    };
    runner.conclude = [&](const std::vector<Summary> &files, Summary &summary) {
      std::vector<SuspensionState> states;
      for (const auto &f : files)
        {
          states.push_back(internal::read_state_file(f, state_measures));
          states.back().coarse_grained = coarse_grained_measures(f, "_standard_error");
        }
      for (unsigned int k = 0; k < n; ++k)
        if (!states[k].steady)
          throw std::runtime_error(
            state_name(k) + " (" + state_label(prm, k) + ") is not steady after " +
            std::to_string(prm.max_extensions) +
            " doublings of its run: the halves of its window differ by " +
            rounded(states[k].drift, 2) +
            (prm.imposed_pressure() ? " standard errors in the layer's shear stress or the core's "
                                      "solid fraction"
                                    : " standard errors in relative viscosity") +
            ", beyond calibration/steady criterion = " + rounded(prm.steady_criterion));
      if (prm.fits_coarse_grained())
        for (unsigned int k = 0; k < n; ++k)
          use_coarse_grained(prm, states[k], state_name(k));
      if (prm.closure == "mu(J)")
        {
          conclude_friction(prm, states, summary);
          return;
        }
      const LeastSquaresFit fit     = fit_closure(states);
      double                densest = 0.;
      for (const auto &s : states)
        densest = std::max(densest, s.solid_fraction);
      if (!(fit.coefficients[0] > densest) || !(fit.coefficients[0] <= 1.) ||
          !(fit.coefficients[1] > 0.))
        throw std::runtime_error("the fit gives constants outside the law's range (phi_m "
                                 "= " +
                                 rounded(fit.coefficients[0]) +
                                 ", n = " + rounded(fit.coefficients[1]) +
                                 "): eta_r(phi) does not describe these states");
      write_file_atomically(dir + "/calibrated.prm", calibrated_prm(prm, fit, states));
      summary.set_measure("maximum_solid_fraction", fit.coefficients[0]);
      summary.set_measure("maximum_solid_fraction_standard_error", fit.standard_error(0));
      summary.set_measure("viscosity_exponent", fit.coefficients[1]);
      summary.set_measure("viscosity_exponent_standard_error", fit.standard_error(1));
      summary.set_measure("chi_squared_per_degree_of_freedom",
                          internal::chi_squared_per_degree_of_freedom(fit));

      // the continuum on every state with the calibrated law
      std::ostringstream csv;
      csv << "state,nominal_solid_fraction,solid_fraction,relative_viscosity,"
             "relative_viscosity_error,fitted_relative_viscosity,"
             "continuum_relative_viscosity,relative_difference,fluid_part,"
             "lubrication_part,contact_part,contacts_per_body,largest_overlap,"
             "first_normal_stress_difference,first_normal_stress_difference_error,steps,"
             "doublings,seeds,particle_wall_time_s,continuum_wall_time_s,"
             "coarse_grained_solid_fraction,coarse_grained_solid_fraction_error,"
             "coarse_grained_relative_viscosity,coarse_grained_relative_viscosity_error\n";
      csv << std::setprecision(10);
      double       continuum_time = 0.;
      unsigned int within         = 0;
      for (unsigned int k = 0; k < n; ++k)
        {
          const SuspensionState &s         = states[k];
          int                    run_code  = exit_success;
          const Summary          continuum = continuum_state(prm, fit, s, k, run_code);
          if (run_code != exit_success)
            throw std::runtime_error("the continuum cell of " + state_name(k) +
                                     " failed with exit code " + std::to_string(run_code));
          // the cell's shear stress over eta_f gamma_dot
          const double eta_c =
            continuum.measure("mean_shear_stress") / (s.fluid_viscosity * s.shear_rate);
          std::vector<double> gradient;
          const double fitted = relative_viscosity_of(fit.coefficients, s.solid_fraction, gradient);
          const double d      = (eta_c - s.relative_viscosity) / s.relative_viscosity;
          const double run_time = continuum.number_entry("wall_time_s");
          continuum_time += run_time;
          const bool ok = std::abs(eta_c - s.relative_viscosity) <= s.relative_viscosity_error;
          within += ok ? 1 : 0;
          summary.add_table_row(
            "states",
            internal::with_coarse_grained(
              s.coarse_grained,
              {{"nominal_solid_fraction", prm.solid_fractions[k]},
               {"solid_fraction", s.solid_fraction},
               {"relative_viscosity", s.relative_viscosity},
               {"relative_viscosity_standard_error", s.relative_viscosity_error},
               {"fitted_relative_viscosity", fitted},
               {"continuum_relative_viscosity", eta_c},
               {"relative_difference", d},
               {"within_standard_error", ok ? 1. : 0.},
               {"lubrication_part", s.lubrication_part},
               {"contact_part", s.contact_part},
               {"doublings", s.extensions},
               {"particle_wall_time_s", s.wall_time},
               {"continuum_wall_time_s", run_time}}));
          csv << k << ',' << prm.solid_fractions[k] << ',' << s.solid_fraction << ','
              << s.relative_viscosity << ',' << s.relative_viscosity_error << ',' << fitted << ','
              << eta_c << ',' << d << ',' << s.fluid_part << ',' << s.lubrication_part << ','
              << s.contact_part << ',' << s.contacts_per_body << ',' << s.largest_overlap << ','
              << s.first_normal_stress_difference << ',' << s.first_normal_stress_difference_error
              << ',' << s.steps << ',' << s.extensions << ',' << s.seeds << ',' << s.wall_time
              << ',' << run_time;
          internal::write_coarse_grained(
            s.coarse_grained, {"solid_fraction", "relative_viscosity"}, csv);
          csv << '\n';
          if (prm.progress)
            std::cout << "calibration: continuum at " << state_name(k)
                      << ": eta_r = " << rounded(eta_c) << " (particles "
                      << rounded(s.relative_viscosity) << " +- "
                      << rounded(s.relative_viscosity_error, 2) << ")" << std::endl;
        }
      write_file_atomically(dir + "/calibration.csv", csv.str());
      {
        std::vector<std::vector<double>> curve;
        std::vector<double>              gradient;
        for (unsigned int j = 0; j <= 100; ++j)
          {
            const double phi = 0.97 * fit.coefficients[0] * j / 100.;
            curve.push_back({phi, relative_viscosity_of(fit.coefficients, phi, gradient)});
          }
        internal::write_figure(dir,
                               {{"solid_fraction",
                                 "relative_viscosity",
                                 "relative_viscosity_error",
                                 "continuum_relative_viscosity",
                                 "relative_viscosity",
                                 "solid fraction phi",
                                 "relative viscosity eta_r",
                                 false}},
                               {"relative_viscosity"},
                               curve,
                               summary);
      }
      summary.set_measure("continuum_run_time_s", continuum_time);
      summary.set_measure("states_within_standard_error", within);
      summary.set_measure("states", n);
    };
    return internal::run_states_and_conclude(prm, n, runner, comm, summary_out);
  }
} // namespace micropolar::coupling
