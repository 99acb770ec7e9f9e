#include <deal.II/base/mpi.h>

#include <micropolar/continuum/jobs.h>
#include <micropolar/continuum/laws/inertial_law.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/least_squares.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/run_control.h>
#include <micropolar/coupling/calibration_job.h>
#include <micropolar/coupling/shear_state_coarse_graining.h>
#include <micropolar/particles/grain_job.h>

#include "calibration_support.h"

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

namespace micropolar::coupling
{
  using dealii::ParameterHandler;
  using dealii::Patterns::Anything;
  using dealii::Patterns::Bool;

  namespace
  {
    using internal::beside;
    using internal::holds_a_calibration;
    using internal::number;
    using internal::rounded;
    using internal::state_name;

    /**
     * The grain scene of state @p k at extension @p extension (its run
     * length doubled that many times) for member @p member of the state's
     * ensemble: the particle file with the state's inertial number, seed +
     * member and output folder (state_NN, or state_NN/seed_M in an
     * ensemble) set in @p handler.
     */
    particles::GrainParameters grain_state(const CalibrationParameters &prm,
                                           const unsigned int           k,
                                           const unsigned int           extension,
                                           ParameterHandler            &handler,
                                           const unsigned int           member = 0)
    {
      particles::GrainParameters::declare(handler);
      read_parameter_file(handler, prm.particle_scene);
      // the same strain as the file's at its own inertial number (the
      // shear rate is I sqrt(p / rho_s) / d): steps, sampling start and
      // interval scaled by I_file / I, then doubled per extension
      handler.enter_subsection("shear");
      const double file_inertial_number = std::stod(handler.get("inertial number"));
      handler.leave_subsection();
      const double scale =
        (file_inertial_number > 0. ? file_inertial_number / prm.inertial_numbers[k] : 1.) *
        double(1ul << extension);
      internal::scale_count(handler, "time stepping/steps", scale);
      internal::scale_count(handler, "sampling/start", scale);
      internal::scale_count(handler, "sampling/interval", scale / double(1ul << extension));
      handler.enter_subsection("output");
      const bool snapshots = std::stod(handler.get("snapshot interval")) > 0.;
      handler.leave_subsection();
      if (snapshots)
        internal::scale_count(handler, "output/snapshot interval", scale);
      set_entry(handler, "shear/inertial number", number(prm.inertial_numbers[k]));
      set_entry(handler, "grains/seed", std::to_string(prm.seed + member));
      internal::quiet_output_into(
        handler,
        prm.output_directory + "/" + state_name(k) +
          (prm.seeds_per_state > 1 ? "/seed_" + std::to_string(member) : std::string()));
      particles::GrainParameters p;
      p.parameter_file = prm.particle_scene;
      p.parse(handler);
      return p;
    }

    /// What one state gives: the particle measures and how they were reached.
    struct StateResult
    {
      double        inertial_number = 0., inertial_number_error = 0.;
      double        stress_ratio = 0., stress_ratio_error = 0.;
      double        solid_fraction = 0., solid_fraction_error = 0.;
      double        pressure = 0., shear_rate = 0., diameter = 0., grain_density = 0.;
      double        stress_ratio_drift = 0., solid_fraction_drift = 0.;
      double        wall_time  = 0.;
      unsigned int  extensions = 0, dimension = 2;
      unsigned long steps  = 0;
      bool          steady = false;
      /// the homogenization interface's measures of the state (empty: not coarse-grained)
      CoarseGrainedMeasures coarse_grained;
    };

    /// The state's numbers by their measure names: the first ten are the
    /// grain shear summary's names too, the others only the state file's.
    const internal::MeasureTable<StateResult, 13> state_measures = {
      {{"inertial_number", &StateResult::inertial_number},
       {"inertial_number_standard_error", &StateResult::inertial_number_error},
       {"stress_ratio", &StateResult::stress_ratio},
       {"stress_ratio_standard_error", &StateResult::stress_ratio_error},
       {"solid_fraction", &StateResult::solid_fraction},
       {"solid_fraction_standard_error", &StateResult::solid_fraction_error},
       {"normal_pressure", &StateResult::pressure},
       {"shear_rate", &StateResult::shear_rate},
       {"stress_ratio_drift_in_standard_errors", &StateResult::stress_ratio_drift},
       {"solid_fraction_drift_in_standard_errors", &StateResult::solid_fraction_drift},
       {"diameter", &StateResult::diameter},
       {"grain_density", &StateResult::grain_density},
       {"wall_time_s", &StateResult::wall_time}}};
    constexpr unsigned int measures_of_a_grain_run = 10;

    Summary to_summary(const StateResult  &r,
                       const double        nominal,
                       const std::uint64_t seed,
                       const unsigned int  seeds)
    {
      Summary s = internal::state_file(state_measures, r, "nominal_inertial_number", nominal, seed);
      s.set_measure("seeds", seeds);
      s.set_measure("extensions", r.extensions);
      s.set_measure("dimension", r.dimension);
      s.set_measure("steps", r.steps);
      write_measures(r.coarse_grained, s);
      return s;
    }

    StateResult from_summary(const Summary &s)
    {
      StateResult r    = internal::read_state_file(s, state_measures);
      r.extensions     = s.measure("extensions");
      r.dimension      = s.measure("dimension");
      r.steps          = s.measure("steps");
      r.coarse_grained = coarse_grained_measures(s, "_standard_error");
      return r;
    }

    /**
     * The measures of a state from the runs of its placements: one run as
     * it is (block errors); several: the means, the standard errors of the
     * ensemble (the spread of the runs' means over sqrt(N)) and the mean
     * drifts times sqrt(N) (the drift of the ensemble mean, as for the
     * suspensions).
     */
    void combine_ensemble(const std::vector<StateResult> &runs, StateResult &result)
    {
      const double n = runs.size();
      if (runs.size() == 1)
        {
          result = runs[0];
          return;
        }
      const auto mean = [&](double StateResult::*member) {
        double sum = 0.;
        for (const auto &r : runs)
          sum += r.*member;
        return sum / n;
      };
      const auto error = [&](double StateResult::*member) {
        const double m      = mean(member);
        double       square = 0.;
        for (const auto &r : runs)
          square += (r.*member - m) * (r.*member - m);
        return std::sqrt(square / (n * (n - 1.)));
      };
      result.inertial_number       = mean(&StateResult::inertial_number);
      result.inertial_number_error = error(&StateResult::inertial_number);
      result.stress_ratio          = mean(&StateResult::stress_ratio);
      result.stress_ratio_error    = error(&StateResult::stress_ratio);
      result.solid_fraction        = mean(&StateResult::solid_fraction);
      result.solid_fraction_error  = error(&StateResult::solid_fraction);
      result.pressure              = mean(&StateResult::pressure);
      result.shear_rate            = mean(&StateResult::shear_rate);
      result.stress_ratio_drift    = mean(&StateResult::stress_ratio_drift) * std::sqrt(n);
      result.solid_fraction_drift  = mean(&StateResult::solid_fraction_drift) * std::sqrt(n);
    }

    /**
     * Runs state @p k to a steady state: the particle scene as it is, then
     * with its run doubled up to max_extensions times while the halves of
     * the sampled window differ by more than the criterion. Returns the
     * grain job's exit code (0 also for a state that never became steady:
     * its result says so).
     */
    int run_state(const CalibrationParameters &prm, const unsigned int k, StateResult &result)
    {
      const auto attempt = [&](const unsigned int extension, bool &steady) {
        // the state's placements (seeds seed, seed + 1, ...), one after the other
        const unsigned int                 n_seeds = prm.seeds_per_state;
        std::vector<StateResult>           runs(n_seeds);
        std::vector<CoarseGrainedMeasures> coarse_grained(n_seeds);
        particles::GrainParameters         grain;
        for (unsigned int member = 0; member < n_seeds; ++member)
          {
            ParameterHandler handler;
            grain = grain_state(prm, k, extension, handler, member);
            Summary                                   s;
            std::unique_ptr<ShearStateCoarseGraining> observer;
            if (prm.coarse_graining_interval > 0)
              observer = std::make_unique<ShearStateCoarseGraining>(prm.coarse_graining_width,
                                                                    grain.diameter,
                                                                    prm.coarse_graining_interval,
                                                                    grain.blocks);
            const int code =
              particles::run_grain_job(grain, handler, MPI_COMM_SELF, &s, observer.get());
            if (code != exit_success)
              return code;
            // the grain shear summary's measures, the first of the table
            internal::read_measures(s, state_measures, runs[member], measures_of_a_grain_run);
            coarse_grained[member] = coarse_grained_measures(s, "_block_error");
          }
        combine_ensemble(runs, result);
        result.coarse_grained = combine_runs(coarse_grained);
        result.diameter       = grain.diameter;
        result.grain_density  = grain.settings.grain_density;
        result.extensions     = extension;
        result.dimension      = grain.dimension;
        result.steps          = grain.steps;
        result.steady         = std::abs(result.stress_ratio_drift) <= prm.steady_criterion &&
                        std::abs(result.solid_fraction_drift) <= prm.steady_criterion;
        steady = result.steady;
        if (prm.progress)
          std::cout << "calibration: " << state_name(k) << " I = " << prm.inertial_numbers[k]
                    << ": mu = " << rounded(result.stress_ratio) << " +- "
                    << rounded(result.stress_ratio_error, 2)
                    << ", phi = " << rounded(result.solid_fraction) << " +- "
                    << rounded(result.solid_fraction_error, 2) << ", drifts "
                    << rounded(result.stress_ratio_drift, 2) << " and "
                    << rounded(result.solid_fraction_drift, 2) << " standard errors"
                    << (result.steady ? " (steady)" : " (not steady)") << std::endl;
        return int(exit_success);
      };
      return internal::run_until_steady(prm.max_extensions, attempt, result.wall_time);
    }

    /**
     * The homogenization interface's measures of @p state in place of the
     * module's, for calibration/fitted measures = homogenization interface:
     * the coarse-grained stress ratio, solid fraction and normal stress, and
     * I = gamma_dot d / sqrt(p / rho_s) at that normal stress (its error
     * from p's, dI/I = dp/(2p); the shear rate is the box's imposed one).
     */
    void use_coarse_grained(StateResult &state, const std::string &name)
    {
      const auto mu      = internal::coarse_grained(state.coarse_grained, "stress_ratio", name);
      const auto phi     = internal::coarse_grained(state.coarse_grained, "solid_fraction", name);
      const auto p       = internal::coarse_grained(state.coarse_grained, "normal_stress", name);
      state.stress_ratio = mu[0];
      state.stress_ratio_error   = mu[1];
      state.solid_fraction       = phi[0];
      state.solid_fraction_error = phi[1];
      state.pressure             = p[0];
      state.inertial_number =
        state.shear_rate * state.diameter / std::sqrt(p[0] / state.grain_density);
      state.inertial_number_error = 0.5 * state.inertial_number * p[1] / p[0];
    }

    /// The correlation of coefficients @p j and @p k of @p fit.
    double correlation(const LeastSquaresFit &fit, const unsigned int j, const unsigned int k)
    {
      return fit.covariance[j][k] / (fit.standard_error(j) * fit.standard_error(k));
    }

    /// The fitted closure: mu(I) = mu_s + (mu_2 - mu_s)/(1 + I_0/I), phi(I) =
    /// phi_max - (phi_max - phi_min) I^alpha (the line: alpha = 1).
    struct Closure
    {
      LeastSquaresFit friction, dilatancy;
      bool   power = false; ///< dilatancy: {phi_max, phi_min, alpha}; else the line {c0, c1}
      double mu_s() const { return friction.coefficients[0]; }
      double mu_2() const { return friction.coefficients[1]; }
      double I_0() const { return friction.coefficients[2]; }
      double phi_max() const { return dilatancy.coefficients[0]; }
      double phi_min() const
      {
        return power ? dilatancy.coefficients[1]
                     : dilatancy.coefficients[0] + dilatancy.coefficients[1];
      }
      double phi_min_error() const
      {
        if (power)
          return dilatancy.standard_error(1);
        const auto &c = dilatancy.covariance;
        return std::sqrt(c[0][0] + 2. * c[0][1] + c[1][1]);
      }
      double alpha() const { return power ? dilatancy.coefficients[2] : 1.; }
      double mu(const double I) const { return mu_s() + (mu_2() - mu_s()) * I / (I + I_0()); }
      double phi(const double I) const
      {
        return I < 1. ? phi_max() - (phi_max() - phi_min()) * std::pow(I, alpha()) : phi_min();
      }
    };

    /// phi(I) = c0 - (c0 - c1) I^c2 and its gradient.
    double phi_of_i(const std::vector<double> &c, const double I, std::vector<double> &gradient)
    {
      const double f = std::pow(I, c[2]);
      gradient       = {1. - f, f, -(c[0] - c[1]) * f * std::log(I)};
      return c[0] - (c[0] - c[1]) * f;
    }

    Closure fit_closure(const std::vector<StateResult> &states, const bool power)
    {
      std::vector<double> I, mu, mu_error, phi, phi_error;
      for (const auto &s : states)
        {
          I.push_back(s.inertial_number);
          mu.push_back(s.stress_ratio);
          mu_error.push_back(s.stress_ratio_error);
          phi.push_back(s.solid_fraction);
          phi_error.push_back(s.solid_fraction_error);
        }
      const double low = *std::min_element(mu.begin(), mu.end());
      Closure      c;
      c.friction  = internal::fit_saturating_friction(I, mu, mu_error, low - 0.02);
      c.dilatancy = fit_line(I, phi, phi_error);
      if (power) // from the line
        {
          c.dilatancy = fit_nonlinear_least_squares(
            phi_of_i, {c.phi_max(), c.phi_min(), 1.}, I, phi, phi_error);
          c.power = true;
        }
      return c;
    }

    /// The law section of calibrated.prm and of the continuum runs.
    std::vector<std::pair<std::string, std::string>> law_entries(const Closure     &c,
                                                                 const StateResult &any)
    {
      return {{"material/law", "inertial"},
              {"material/grain radius", number(0.5 * any.diameter)},
              {"material/inertial/static friction", number(c.mu_s())},
              {"material/inertial/limiting friction", number(c.mu_2())},
              {"material/inertial/reference inertial number", number(c.I_0())},
              {"material/inertial/grain density", number(any.grain_density)},
              {"material/inertial/dilatancy", c.power ? "power" : "linear"},
              {"material/inertial/dilatancy exponent", number(c.alpha())},
              {"material/inertial/solid fraction at rest", number(c.phi_max())},
              {"material/inertial/solid fraction at unit inertial number", number(c.phi_min())}};
    }

    std::string calibrated_prm(const CalibrationParameters    &prm,
                               const Closure                  &c,
                               const std::vector<StateResult> &states)
    {
      std::ostringstream out;
      const auto        &chi2 = internal::chi_squared_per_degree_of_freedom;
      out << "# The mu(I) law calibrated from simple shear of grains (micropolar, set module =\n"
          << "# calibration; model.md 3b). Include it in a continuum scene:\n"
          << "#   include calibrated.prm\n"
          << "# Provenance:\n"
          << "#   calibration file: " << prm.parameter_file << "\n"
          << "#   particle scene:   " << prm.particle_scene << " (dimension " << states[0].dimension
          << ", seeds " << prm.seed << " to " << prm.seed + prm.seeds_per_state - 1
          << " per state)\n"
          << internal::fitted_measures_comment(prm)
          << "#   states (I measured, mu_eff, phi, steps, doublings, drifts in standard errors):\n";
      for (unsigned int k = 0; k < states.size(); ++k)
        {
          const auto &s = states[k];
          out << "#     I = " << rounded(s.inertial_number) << " +- "
              << rounded(s.inertial_number_error, 2) << "  mu = " << rounded(s.stress_ratio)
              << " +- " << rounded(s.stress_ratio_error, 2)
              << "  phi = " << rounded(s.solid_fraction) << " +- "
              << rounded(s.solid_fraction_error, 2) << "  steps " << s.steps << "  doublings "
              << s.extensions << "  drifts " << rounded(s.stress_ratio_drift, 2) << ", "
              << rounded(s.solid_fraction_drift, 2) << "\n";
        }
      out << "# Fit (weighted by the standard errors; uncertainties from the covariance):\n"
          << "#   mu_s    = " << rounded(c.mu_s()) << " +- "
          << rounded(c.friction.standard_error(0), 2) << "\n"
          << "#   mu_2    = " << rounded(c.mu_2()) << " +- "
          << rounded(c.friction.standard_error(1), 2) << "\n"
          << "#   I_0     = " << rounded(c.I_0()) << " +- "
          << rounded(c.friction.standard_error(2), 2) << "   (chi^2 per degree of freedom "
          << rounded(chi2(c.friction), 3) << ")\n"
          << "#   correlations: mu_s with mu_2 " << rounded(correlation(c.friction, 0, 1), 3)
          << ", mu_s with I_0 " << rounded(correlation(c.friction, 0, 2), 3) << ", mu_2 with I_0 "
          << rounded(correlation(c.friction, 1, 2), 3) << "\n"
          << "#   phi_max = " << rounded(c.phi_max()) << " +- "
          << rounded(c.dilatancy.standard_error(0), 2) << "\n"
          << "#   phi_min = " << rounded(c.phi_min()) << " +- " << rounded(c.phi_min_error(), 2)
          << (c.power ? "\n#   alpha   = " + rounded(c.alpha()) + " +- " +
                          rounded(c.dilatancy.standard_error(2), 2)
                      : std::string())
          << "   (chi^2 per degree of freedom " << rounded(chi2(c.dilatancy), 3) << ")\n"
          << "subsection material\n"
          << "  set law          = inertial\n"
          << "  set grain radius = " << number(0.5 * states[0].diameter) << "\n"
          << "  subsection inertial\n"
          << "    set static friction                        = " << number(c.mu_s()) << "\n"
          << "    set limiting friction                      = " << number(c.mu_2()) << "\n"
          << "    set reference inertial number              = " << number(c.I_0()) << "\n"
          << "    set grain density                          = " << number(states[0].grain_density)
          << "\n"
          << "    set dilatancy                              = " << (c.power ? "power" : "linear")
          << "\n"
          << "    set dilatancy exponent                     = " << number(c.alpha()) << "\n"
          << "    set solid fraction at rest                 = " << number(c.phi_max()) << "\n"
          << "    set solid fraction at unit inertial number = " << number(c.phi_min()) << "\n"
          << "  end\n"
          << "end\n";
      return out.str();
    }

    /// The continuum Couette cell of the calibrated law at the state's inertial number and
    /// pressure.
    Summary continuum_state(const CalibrationParameters &prm,
                            const Closure               &c,
                            const StateResult           &state,
                            const unsigned int           k,
                            int                         &code)
    {
      auto entries = law_entries(c, state);
      entries.emplace_back("boundary conditions/pressure level", number(state.pressure));
      // the state's measured inertial number at its measured pressure
      const double shear_rate =
        state.inertial_number * std::sqrt(state.pressure / state.grain_density) / state.diameter;
      return internal::run_continuum_cell(
        prm, k, entries, {{"shear_rate", shear_rate}, {"pressure", state.pressure}}, code);
    }
  } // namespace

  void CalibrationParameters::declare(ParameterHandler &prm)
  {
    prm.declare_entry("module", "calibration", Anything(), "calibration: a calibration job.");
    prm.enter_subsection("calibration");
    prm.declare_entry("particle scene",
                      "",
                      Anything(),
                      "The grain scene (set module = grains, scene/job = shear at an inertial "
                      "number and a pressure) whose states are run; relative to this file.");
    prm.declare_entry("continuum scene",
                      "",
                      Anything(),
                      "The continuum Couette cell run with the calibrated law on every state "
                      "(relative to this file): its lid's prescribed velocity and its initial "
                      "pressure use the function constants shear_rate and pressure, which the "
                      "job sets, and its pressure level is set to the state's pressure "
                      "(prm/inertial_couette.prm is one).");
    prm.declare_entry("closure",
                      "mu(I)",
                      Anything(),
                      "The closure form fitted: mu(I) (grains: the stress ratio mu_s + (mu_2 - "
                      "mu_s)/(1 + I_0/I) and the solid fraction phi_max - (phi_max - phi_min) I "
                      "of model.md 3b, the continuum law 'inertial'; states: inertial numbers) "
                      "or eta_r(phi) (a suspension of rigid bodies in SDPD: the relative "
                      "viscosity (1 - phi/phi_m)^-n, the continuum law 'suspension'; states: "
                      "solid fractions) or mu(J) (the same suspension: the macroscopic friction "
                      "mu_c + J + 5/2 phi_c J^(1/2) and the solid fraction phi_c / (1 + J^(1/2)) "
                      "of model.md 3b against the viscous number J = eta_f gamma_dot / Pi, Pi the "
                      "particle pressure, the continuum law 'viscous'; states: solid "
                      "fractions or particle pressures, as state variable says).");
    prm.declare_entry("inertial numbers",
                      "0.02, 0.05, 0.1, 0.2, 0.4",
                      Anything(),
                      "The states: inertial numbers I = gamma_dot d / sqrt(p / rho_s), at least "
                      "4, each in (0, 1], distinct.");
    prm.declare_entry("dilatancy form",
                      "linear",
                      Anything(),
                      "mu(I): the phi(I) fitted, linear (phi_max - (phi_max - phi_min) I) or "
                      "power (phi_max - (phi_max - phi_min) I^alpha, alpha fitted in [0.5, 4]).");
    prm.declare_entry("solid fractions",
                      "0.1, 0.2, 0.3, 0.35, 0.4",
                      Anything(),
                      "The states of eta_r(phi) and mu(J): solid fractions of the particle "
                      "scene's randomly placed bodies (particles/rigid body fraction), at least 3 "
                      "(eta_r(phi)) or 2 (mu(J)), each in (0, 0.55], distinct.");
    prm.declare_entry("friction form",
                      "constant",
                      Anything(),
                      "mu(J): the contact part of the macroscopic friction fitted. constant "
                      "(mu_1 = mu_2 = mu_c: what states far above J_0 resolve) or full (mu_1 + "
                      "(mu_2 - mu_1)/(1 + J_0/J), the three constants of model.md 3b; at least "
                      "4 states, spread about J_0).");
    prm.declare_entry("state variable",
                      "solid fraction",
                      Anything(),
                      "mu(J): what a state imposes. solid fraction (the states of solid "
                      "fractions; the particle scene in Lees-Edwards shear) or particle pressure "
                      "(the states of particle pressures; the particle scene sheared between the "
                      "permeable planes of its particle pressure section, as "
                      "prm/sdpd_suspension_pressure_rough.prm: phi and J are measured in the "
                      "layer's core).");
    prm.declare_entry("particle pressures",
                      "0.6, 1.2, 2.4, 4.8",
                      Anything(),
                      "mu(J) with state variable = particle pressure: the imposed particle "
                      "pressures (particle pressure/pressure of the scene), at least 2, each in "
                      "(0, 1e6], distinct.");
    prm.declare_entry("seeds per state",
                      "1",
                      Anything(),
                      "Independent placements per state (1..100, seeds seed, seed + 1, ...): "
                      "with more than one, a state's standard errors are those of the ensemble "
                      "of its runs (grains: run one after the other, each in state_NN/seed_M).");
    prm.declare_entry("seed", "1", Anything(), "The seed of every state's placement.");
    prm.declare_entry("steady criterion",
                      "3",
                      Anything(),
                      "A state is steady when the means of stress ratio and solid fraction over "
                      "the halves of its sampled window differ by at most this many combined "
                      "standard errors (> 0).");
    prm.declare_entry("max extensions",
                      "2",
                      Anything(),
                      "How many times a state that is not steady is run again with its steps "
                      "and sampling start doubled (0..5); a state still not steady stops the "
                      "job with exit code 3.");
    prm.declare_entry("coarse-graining interval",
                      "10",
                      Anything(),
                      "Every this many sampled steps, a state is coarse-grained through the "
                      "homogenization interface at a lattice of points of its sheared region "
                      "(coarse_grained_* in its state file and calibration.csv, beside the "
                      "particle module's measures of the same state); 0: not coarse-grained "
                      "(0..1000000).");
    prm.declare_entry("coarse-graining width",
                      "0.75",
                      Anything(),
                      "The support of the coarse-graining kernel in particle diameters (grains: "
                      "the grain diameter; suspensions: the bodies' diameter) (> 0).");
    prm.declare_entry("fitted measures",
                      "particle module",
                      Anything(),
                      "What the closure is fitted to and the continuum compared with: particle "
                      "module (each state's own measures: the box's stress tensor and fraction, "
                      "or the layer core's) or homogenization interface (the coarse-grained "
                      "measures of the same samples, coarse_grained_*; needs a coarse-graining "
                      "interval > 0). grains: mu, phi and the pressure of I; suspensions: eta_r, "
                      "or J, mu, the particle pressure (imposed fractions) and phi, J, mu, the "
                      "core's shear rate (imposed pressures).");
    prm.leave_subsection();
    prm.enter_subsection("output");
    prm.declare_entry("directory", "output/calibration", Anything(), "Folder for all output.");
    prm.declare_entry("replace existing output",
                      "true",
                      Bool(),
                      "Replace an earlier calibration in the folder (false: refuse to run).");
    prm.declare_entry("progress", "true", Bool(), "Print a line per state.");
    prm.leave_subsection();
  }

  void CalibrationParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("calibration");
    const auto file_entry = [&](const std::string &entry) {
      const std::string name = trim(prm.get(entry));
      require(!name.empty(), "calibration/" + entry, name, "the name of a parameter file");
      const std::string path = beside(parameter_file, name);
      require(std::filesystem::is_regular_file(path),
              "calibration/" + entry,
              name,
              "an existing file (relative to " + parameter_file + "; looked for " + path + ")");
      return path;
    };
    particle_scene  = file_entry("particle scene");
    continuum_scene = file_entry("continuum scene");
    closure         = trim(prm.get("closure"));
    require(closure == "mu(I)" || closure == "eta_r(phi)" || closure == "mu(J)",
            "calibration/closure",
            closure,
            "mu(I) (grains), eta_r(phi) or mu(J) (suspensions)");
    // the states: a list of distinct numbers in (0, upper]
    const auto states = [&](const std::string &entry,
                            const double       upper,
                            const unsigned int fewest,
                            const std::string &why) {
      std::vector<double> values;
      const std::string   list = prm.get(entry);
      const std::string   path = "calibration/" + entry;
      for (const auto &item : split_list(list, ','))
        {
          const double x = parse_number(item, path);
          require(x > 0. && x <= upper, path, item, "numbers in (0, " + to_text(upper) + "]");
          for (const double other : values)
            require(other != x, path, list, "distinct numbers");
          values.push_back(x);
        }
      require(values.size() >= fewest && values.size() <= 100,
              path,
              list,
              std::to_string(fewest) + " to 100 numbers (" + why + ")");
      return values;
    };
    inertial_numbers.clear();
    solid_fractions.clear();
    particle_pressures.clear();
    state_variable = "solid fraction";
    if (closure == "mu(I)")
      inertial_numbers =
        states("inertial numbers", 1., 4, "3 constants of mu(I) and a degree of freedom");
    else if (closure == "eta_r(phi)")
      solid_fractions =
        states("solid fractions", 0.55, 3, "2 constants of eta_r(phi) and a degree of freedom");
    else
      {
        state_variable = trim(prm.get("state variable"));
        require(state_variable == "solid fraction" || state_variable == "particle pressure",
                "calibration/state variable",
                state_variable,
                "solid fraction, particle pressure");
        friction_form = trim(prm.get("friction form"));
        require(friction_form == "constant" || friction_form == "full",
                "calibration/friction form",
                friction_form,
                "constant, full");
        const bool         full   = friction_form == "full";
        const unsigned int fewest = full ? 4 : 2;
        const std::string  why    = full ? "mu_1, mu_2 and J_0 with a degree of freedom "
                                           "(calibration/friction form = full)"
                                         : "phi_c and mu_c, each with a degree of freedom";
        if (imposed_pressure())
          particle_pressures = states("particle pressures", 1e6, fewest, why);
        else
          solid_fractions = states("solid fractions", 0.55, fewest, why);
      }
    seeds_per_state = get_count(prm, "calibration/", "seeds per state", 1, 100);
    dilatancy_form  = trim(prm.get("dilatancy form"));
    require(dilatancy_form == "linear" || dilatancy_form == "power",
            "calibration/dilatancy form",
            dilatancy_form,
            "linear, power");
    seed             = get_count(prm, "calibration/", "seed", 0, 9223372036854775807ul);
    steady_criterion = get_positive(prm, "calibration/", "steady criterion");
    max_extensions   = get_count(prm, "calibration/", "max extensions", 0, 5);
    coarse_graining_interval =
      get_count(prm, "calibration/", "coarse-graining interval", 0, 1000000);
    coarse_graining_width = get_positive(prm, "calibration/", "coarse-graining width");
    fitted_measures       = trim(prm.get("fitted measures"));
    require(fitted_measures == "particle module" || fitted_measures == "homogenization interface",
            "calibration/fitted measures",
            fitted_measures,
            "particle module, homogenization interface");
    require(!fits_coarse_grained() || coarse_graining_interval > 0,
            "calibration/fitted measures",
            fitted_measures,
            "particle module while calibration/coarse-graining interval = 0 (the homogenization "
            "interface's measures need the states coarse-grained: set an interval > 0)");
    prm.leave_subsection();
    prm.enter_subsection("output");
    output_directory        = trim(prm.get("directory"));
    replace_existing_output = prm.get_bool("replace existing output");
    progress                = prm.get_bool("progress");
    prm.leave_subsection();
    require(!output_directory.empty(), "output/directory", output_directory, "a folder name");
  }

  CalibrationParameters read_calibration_parameters(ParameterHandler  &handler,
                                                    const std::string &file_name,
                                                    const bool         resume)
  {
    CalibrationParameters::declare(handler);
    read_parameter_file(handler, file_name);
    CalibrationParameters p;
    p.parameter_file = file_name;
    p.parse(handler);
    p.resume = resume;
    require(resume || p.replace_existing_output || !holds_a_calibration(p.output_directory),
            "output/directory",
            p.output_directory,
            "a folder without an earlier calibration (it holds one: set output/replace "
            "existing output = true, or continue it with --resume)");
    require(!resume || std::filesystem::is_directory(p.output_directory),
            "output/directory",
            p.output_directory,
            "the folder of the calibration to resume (it does not exist)");
    if (p.closure != "mu(I)")
      {
        check_suspension_scenes(p);
        return p;
      }
    // the particle scene as every state runs it: a grain shear at an
    // inertial number, with blocks to split into halves
    {
      ParameterHandler           as_it_is;
      particles::GrainParameters file;
      particles::GrainParameters::declare(as_it_is);
      read_parameter_file(as_it_is, p.particle_scene);
      file.parameter_file = p.particle_scene;
      file.parse(as_it_is);
      require(file.job == particles::GrainParameters::Job::shear && file.inertial_number > 0.,
              "calibration/particle scene",
              p.particle_scene,
              "a grain scene with scene/job = shear at an inertial number and a pressure");
      ParameterHandler                 grains;
      const particles::GrainParameters g = grain_state(p, 0, 0, grains);
      require(g.blocks >= 4,
              "calibration/particle scene",
              p.particle_scene,
              "a scene with sampling/blocks >= 4 (the halves of the window need two blocks "
              "each)");
      // the coarse-grained samples: every interval-th of the state's
      // samples, two per block at least (the states' windows are scaled
      // alike, so the first state's count is every state's)
      if (p.coarse_graining_interval > 0)
        {
          const unsigned long samples =
            g.steps >= g.sample_start ? (g.steps - g.sample_start) / g.sample_interval + 1 : 0;
          const unsigned long stride = p.coarse_graining_interval;
          require((samples + stride - 1) / stride >= 2ul * g.blocks,
                  "calibration/coarse-graining interval",
                  std::to_string(stride),
                  "at most " + std::to_string(std::max(1ul, samples / (2ul * g.blocks))) +
                    " for this scene (2 coarse-grained samples in each of its " +
                    std::to_string(g.blocks) + " blocks, of its " + std::to_string(samples) +
                    " samples), or 0");
        }
    }
    // the continuum scene with a placeholder law of the same form
    {
      ParameterHandler continuum;
      Parameters::declare(continuum);
      read_parameter_file(continuum, p.continuum_scene);
      set_entry(continuum, "material/law", "inertial");
      internal::set_function_constants(continuum, {{"shear_rate", 1.}, {"pressure", 1.}});
      const std::string allowed = "a continuum cell of simple shear whose pressure level is set "
                                  "(no traction-free boundary), as prm/inertial_couette.prm";
      try
        {
          set_entry(continuum, "boundary conditions/pressure level", "1");
          parse_and_check(continuum, p.continuum_scene);
        }
      catch (const InputError &e)
        {
          throw InputError("calibration/continuum scene",
                           p.continuum_scene,
                           allowed + " (the scene with the state's entries set: " + e.what() + ")");
        }
    }
    return p;
  }

  unsigned int n_states(const CalibrationParameters &prm)
  {
    if (prm.closure == "mu(I)")
      return prm.inertial_numbers.size();
    return prm.imposed_pressure() ? prm.particle_pressures.size() : prm.solid_fractions.size();
  }

  namespace internal
  {
    std::map<std::string, double> with_coarse_grained(const CoarseGrainedMeasures  &measures,
                                                      std::map<std::string, double> row)
    {
      for (const auto &[name, value] : measures)
        {
          row["coarse_grained_" + name]                     = value[0];
          row["coarse_grained_" + name + "_standard_error"] = value[1];
        }
      return row;
    }

    std::array<double, 2> coarse_grained(const CoarseGrainedMeasures &measures,
                                         const std::string           &name,
                                         const std::string           &state)
    {
      const auto it = measures.find(name);
      if (it == measures.end() || !std::isfinite(it->second[0]) || !(it->second[1] > 0.))
        throw std::runtime_error(
          state + " has no coarse-grained " + name +
          " with a standard error, which calibration/fitted measures = homogenization interface "
          "fits (its state file was written with calibration/coarse-graining interval = 0 or "
          "with too few coarse-grained samples: run it again without --resume)");
      return it->second;
    }

    std::string fitted_measures_comment(const CalibrationParameters &prm)
    {
      return prm.fits_coarse_grained()
               ? "#   fitted: the homogenization interface's measures (coarse-grained every " +
                   std::to_string(prm.coarse_graining_interval) + " samples, kernel width " +
                   rounded(prm.coarse_graining_width, 3) + " diameters)\n"
               : "#   fitted: the particle module's measures of each state\n";
    }

    void write_coarse_grained(const CoarseGrainedMeasures    &measures,
                              const std::vector<std::string> &names,
                              std::ostream                   &csv)
    {
      for (const auto &name : names)
        if (const auto it = measures.find(name); it != measures.end())
          csv << ',' << it->second[0] << ',' << it->second[1];
        else
          csv << ",,";
    }

    void set_function_constants(ParameterHandler                                  &handler,
                                const std::vector<std::pair<std::string, double>> &values)
    {
      handler.enter_subsection("loads");
      const std::string constants = handler.get("function constants");
      handler.leave_subsection();
      std::string result;
      for (const auto &[name, value] : values)
        result += (result.empty() ? "" : ", ") + name + "=" + number(value);
      for (const auto &item : split_list(constants, ','))
        {
          const std::string name = trim(item.substr(0, item.find('=')));
          bool              set  = false;
          for (const auto &value : values)
            set = set || value.first == name;
          if (!set)
            result += ", " + item;
        }
      set_entry(handler, "loads/function constants", result);
    }

    Summary run_continuum_cell(const CalibrationParameters                            &prm,
                               const unsigned int                                      k,
                               const std::vector<std::pair<std::string, std::string>> &entries,
                               const std::vector<std::pair<std::string, double>>      &constants,
                               int                                                    &code)
    {
      ParameterHandler handler;
      Parameters::declare(handler);
      read_parameter_file(handler, prm.continuum_scene);
      for (const auto &[path, value] : entries)
        set_entry(handler, path, value);
      set_function_constants(handler, constants);
      quiet_output_into(handler, prm.output_directory + "/continuum_" + state_name(k).substr(6));
      set_entry(handler, "output/print timings", "false");
      const Parameters continuum = parse_and_check(handler, prm.continuum_scene);
      Summary          s;
      code = run_continuum_job(continuum, handler, MPI_COMM_SELF, &s);
      return s;
    }

    void write_figure(const std::string                      &dir,
                      const std::vector<FigurePanel>         &panels,
                      const std::vector<std::string>         &curve_names,
                      const std::vector<std::vector<double>> &curve_rows,
                      Summary                                &summary)
    {
      std::ostringstream curve;
      curve << "x";
      for (const auto &name : curve_names)
        curve << ',' << name;
      curve << '\n' << std::setprecision(10);
      for (const auto &row : curve_rows)
        {
          for (unsigned int j = 0; j < row.size(); ++j)
            curve << (j > 0 ? "," : "") << row[j];
          curve << '\n';
        }
      write_file_atomically(dir + "/calibration_curve.csv", curve.str());
      const auto         quoted = [](const std::string &text) { return "'" + text + "'"; };
      std::ostringstream script;
      script << "# Draws calibration.png from calibration.csv and calibration_curve.csv\n"
             << "# (written by micropolar's calibration job; python3-matplotlib).\n"
             << "import csv, os, sys\nimport matplotlib\nmatplotlib.use('Agg')\n"
             << "import matplotlib.pyplot as plt\n"
             << "here = os.path.dirname(os.path.abspath(__file__))\n"
             << "read = lambda name: list(csv.DictReader(open(os.path.join(here, name))))\n"
             << "states, curve = read('calibration.csv'), read('calibration_curve.csv')\n"
             << "panels = [";
      for (const auto &p : panels)
        script << "(" << quoted(p.x) << ", " << quoted(p.y) << ", " << quoted(p.error) << ", "
               << quoted(p.continuum) << ", " << quoted(p.curve) << ", " << quoted(p.x_label)
               << ", " << quoted(p.y_label) << ", " << (p.log_x ? "True" : "False") << "), ";
      script << "]\nfig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 4), "
                "squeeze=False)\n"
             << "for ax, (x, y, e, c, k, xl, yl, log) in zip(axes[0], panels):\n"
             << "    get = lambda rows, col: [float(r[col]) for r in rows]\n"
             << "    ax.plot(get(curve, 'x'), get(curve, k), 'k-', label='fitted closure')\n"
             << "    ax.errorbar(get(states, x), get(states, y), yerr=get(states, e), fmt='o', "
                "capsize=3, label='particles (standard errors)')\n"
             << "    ax.plot(get(states, x), get(states, c), 'x', ms=9, label='continuum cell')\n"
             << "    ax.set_xlabel(xl)\n    ax.set_ylabel(yl)\n"
             << "    if log:\n        ax.set_xscale('log')\n"
             << "    ax.legend(fontsize=8)\n"
             << "fig.tight_layout()\nfig.savefig(os.path.join(here, 'calibration.png'), dpi=110)\n";
      write_file_atomically(dir + "/plot_calibration.py", script.str());
      const std::string python = "/usr/bin/python3";
      if (!std::filesystem::exists(python))
        {
          summary.add_warning("calibration.png not drawn: " + python + " is missing (" + dir +
                              "/plot_calibration.py draws it)");
          return;
        }
      const std::string command =
        python + " '" + dir + "/plot_calibration.py' > '" + dir + "/plot_calibration.log' 2>&1";
      if (std::system(command.c_str()) == 0 && std::filesystem::exists(dir + "/calibration.png"))
        summary.set("figure", dir + "/calibration.png");
      else
        summary.add_warning("calibration.png not drawn: " + dir +
                            "/plot_calibration.py failed (python3-matplotlib missing? see " + dir +
                            "/plot_calibration.log)");
    }

    int run_until_steady(const unsigned int                              max_extensions,
                         const std::function<int(unsigned int, bool &)> &attempt,
                         double                                         &wall_time)
    {
      const auto start = std::chrono::steady_clock::now();
      int        code  = exit_success;
      for (unsigned int extension = 0; extension <= max_extensions; ++extension)
        {
          bool steady = false;
          code        = attempt(extension, steady);
          if (code != exit_success || steady)
            break;
        }
      wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return code;
    }

    int run_states_and_conclude(const CalibrationParameters &prm,
                                const unsigned int           n,
                                const StateRunner           &runner,
                                MPI_Comm                     comm,
                                Summary                     *summary_out)
    {
      const auto         start = std::chrono::steady_clock::now();
      const unsigned int rank  = dealii::Utilities::MPI::this_mpi_process(comm);
      const unsigned int ranks = dealii::Utilities::MPI::n_mpi_processes(comm);
      const std::string &dir   = prm.output_directory;
      if (rank == 0)
        std::filesystem::create_directories(dir);
      MPI_Barrier(comm);

      // the states, round robin over the ranks; a state done and steady
      // before (its state_NN.json, with --resume) is read back, one that
      // was not steady runs again (the file may allow more extensions now)
      int code = exit_success;
      for (unsigned int k = rank; k < n && code == exit_success; k += ranks)
        {
          const std::string file = dir + "/" + state_name(k) + ".json";
          if (prm.resume && std::filesystem::exists(file) &&
              runner.reusable(Summary::read(file), k))
            {
              if (prm.progress)
                std::cout << "calibration: " << state_name(k) << " " << runner.label(k)
                          << ": done before, read back" << std::endl;
              continue;
            }
          Summary state_file;
          code = runner.run(k, state_file);
          if (code == exit_success)
            state_file.write(file);
        }
      code = dealii::Utilities::MPI::max(code, comm);
      if (code != exit_success)
        return code;

      Summary summary;
      summary.set("scene", "calibration");
      summary.set("parameter_file", prm.parameter_file);
      summary.set("particle_scene", prm.particle_scene);
      summary.set("continuum_scene", prm.continuum_scene);
      summary.set("closure", prm.closure);
      summary.set("fitted_measures", prm.fitted_measures);
      summary.set("mpi_ranks", ranks);
      if (rank == 0)
        {
          std::vector<Summary> files;
          double               particle_time = 0.;
          for (unsigned int k = 0; k < n; ++k)
            {
              files.push_back(Summary::read(dir + "/" + state_name(k) + ".json"));
              particle_time += files.back().measure("wall_time_s");
            }
          summary.set_measure("particle_run_time_s", particle_time);
          try
            {
              runner.conclude(files, summary);
              summary.set("status", "success");
            }
          catch (const std::exception &e)
            {
              summary.set("status", "failed");
              summary.set("message", e.what());
              std::cerr << "micropolar: " << prm.parameter_file << ": " << e.what() << std::endl;
              code = exit_numerical_failure;
            }
          summary.set(
            "wall_time_s",
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
          summary.write(dir + "/summary.json");
        }
      code = dealii::Utilities::MPI::broadcast(comm, code, 0);
      if (summary_out)
        *summary_out = summary;
      return code;
    }
  } // namespace internal

  int run_calibration_job(const CalibrationParameters &prm, MPI_Comm comm, Summary *summary_out)
  {
    if (prm.closure != "mu(I)")
      return run_suspension_calibration(prm, comm, summary_out);
    const unsigned int    n   = prm.inertial_numbers.size();
    const std::string    &dir = prm.output_directory;
    internal::StateRunner runner;
    runner.label = [&](const unsigned int k) { return "I = " + rounded(prm.inertial_numbers[k]); };
    runner.reusable = [&](const Summary &done, const unsigned int k) {
      return done.measure("nominal_inertial_number") == prm.inertial_numbers[k] &&
             done.measure("seed") == double(prm.seed) &&
             (done.has_measure("seeds") ? done.measure("seeds") : 1.) ==
               double(prm.seeds_per_state) &&
             done.measure("steady") > 0.5;
    };
    runner.run = [&](const unsigned int k, Summary &state_file) {
      StateResult result;
      const int   code = run_state(prm, k, result);
      state_file       = to_summary(result, prm.inertial_numbers[k], prm.seed, prm.seeds_per_state);
      return code;
    };
    runner.conclude = [&](const std::vector<Summary> &files, Summary &summary) {
      std::vector<StateResult> states;
      for (const auto &f : files)
        states.push_back(from_summary(f));
      for (unsigned int k = 0; k < n; ++k)
        if (!states[k].steady)
          throw std::runtime_error(state_name(k) + " (I = " + rounded(prm.inertial_numbers[k]) +
                                   ") is not steady after " + std::to_string(prm.max_extensions) +
                                   " doublings of its run: the halves of its window differ by " +
                                   rounded(states[k].stress_ratio_drift, 2) +
                                   " (stress ratio) and " +
                                   rounded(states[k].solid_fraction_drift, 2) +
                                   " (solid fraction) standard "
                                   "errors, beyond calibration/steady criterion = " +
                                   rounded(prm.steady_criterion));
      if (prm.fits_coarse_grained())
        for (unsigned int k = 0; k < n; ++k)
          use_coarse_grained(states[k], state_name(k));
      const Closure c = fit_closure(states, prm.dilatancy_form == "power");
      if (!(c.I_0() > 0.) || !(c.mu_2() > c.mu_s()) || !(c.mu_s() > 0.) || !(c.phi_min() > 0.) ||
          !(c.phi_max() < 1.) || !(c.phi_min() < c.phi_max()) || !(c.alpha() >= 0.5) ||
          !(c.alpha() <= 4.))
        throw std::runtime_error(
          "the fit gives constants outside the law's range (mu_s = " + rounded(c.mu_s()) +
          ", mu_2 = " + rounded(c.mu_2()) + ", I_0 = " + rounded(c.I_0()) +
          ", phi_max = " + rounded(c.phi_max()) + ", phi_min = " + rounded(c.phi_min()) +
          ", alpha = " + rounded(c.alpha()) + "): mu(I) does not describe these states");
      write_file_atomically(dir + "/calibrated.prm", calibrated_prm(prm, c, states));
      const std::vector<std::string> names = {"mu_s", "mu_2", "I_0"};
      for (unsigned int j = 0; j < 3; ++j)
        {
          summary.set_measure(names[j], c.friction.coefficients[j]);
          summary.set_measure(names[j] + "_standard_error", c.friction.standard_error(j));
        }
      // the covariance of the friction constants, whose errors are strongly
      // correlated (mu_2 and I_0 above all): what a prediction's uncertainty
      // needs beyond the standard errors
      for (unsigned int j = 0; j < 3; ++j)
        for (unsigned int k = j + 1; k < 3; ++k)
          summary.set_measure("covariance_" + names[j] + "_" + names[k],
                              c.friction.covariance[j][k]);
      summary.set_measure("phi_max", c.phi_max());
      summary.set_measure("phi_max_standard_error", c.dilatancy.standard_error(0));
      summary.set_measure("phi_min", c.phi_min());
      summary.set_measure("phi_min_standard_error", c.phi_min_error());
      summary.set_measure("dilatancy_exponent", c.alpha());
      summary.set_measure("dilatancy_exponent_standard_error",
                          c.power ? c.dilatancy.standard_error(2) : 0.);
      summary.set_measure("dilatancy_chi_squared_per_degree_of_freedom",
                          internal::chi_squared_per_degree_of_freedom(c.dilatancy));
      summary.set_measure("friction_fit_residual_norm", c.friction.residual_norm);
      summary.set_measure("dilatancy_fit_residual_norm", c.dilatancy.residual_norm);

      // the continuum on every state with the calibrated law
      std::ostringstream csv;
      csv << "state,nominal_inertial_number,inertial_number,inertial_number_error,"
             "stress_ratio,stress_ratio_error,solid_fraction,solid_fraction_error,"
             "fitted_stress_ratio,fitted_solid_fraction,continuum_stress_ratio,"
             "continuum_solid_fraction,stress_ratio_difference,solid_fraction_difference,"
             "steps,doublings,particle_wall_time_s,continuum_wall_time_s,"
             "coarse_grained_solid_fraction,coarse_grained_solid_fraction_error,"
             "coarse_grained_stress_ratio,coarse_grained_stress_ratio_error\n";
      csv << std::setprecision(10);
      double       continuum_time = 0.;
      unsigned int within         = 0;
      for (unsigned int k = 0; k < n; ++k)
        {
          const StateResult &s         = states[k];
          int                run_code  = exit_success;
          const Summary      continuum = continuum_state(prm, c, s, k, run_code);
          if (run_code != exit_success)
            throw std::runtime_error("the continuum cell of " + state_name(k) +
                                     " failed with exit code " + std::to_string(run_code));
          const double mu_c =
            continuum.measure("mean_shear_stress") / continuum.measure("mean_pressure");
          const double phi_c    = continuum.measure("mean_density") / s.grain_density;
          const double d_mu     = (mu_c - s.stress_ratio) / s.stress_ratio;
          const double d_phi    = (phi_c - s.solid_fraction) / s.solid_fraction;
          const double run_time = continuum.number_entry("wall_time_s");
          continuum_time += run_time;
          const bool ok = std::abs(mu_c - s.stress_ratio) <= s.stress_ratio_error &&
                          std::abs(phi_c - s.solid_fraction) <= s.solid_fraction_error;
          within += ok ? 1 : 0;
          summary.add_table_row("states",
                                internal::with_coarse_grained(
                                  s.coarse_grained,
                                  {{"nominal_inertial_number", prm.inertial_numbers[k]},
                                   {"inertial_number", s.inertial_number},
                                   {"inertial_number_standard_error", s.inertial_number_error},
                                   {"stress_ratio", s.stress_ratio},
                                   {"stress_ratio_standard_error", s.stress_ratio_error},
                                   {"solid_fraction", s.solid_fraction},
                                   {"solid_fraction_standard_error", s.solid_fraction_error},
                                   {"continuum_stress_ratio", mu_c},
                                   {"continuum_solid_fraction", phi_c},
                                   {"stress_ratio_relative_difference", d_mu},
                                   {"solid_fraction_relative_difference", d_phi},
                                   {"within_standard_error", ok ? 1. : 0.},
                                   {"doublings", double(s.extensions)},
                                   {"particle_wall_time_s", s.wall_time},
                                   {"continuum_wall_time_s", run_time}}));
          csv << k << ',' << prm.inertial_numbers[k] << ',' << s.inertial_number << ','
              << s.inertial_number_error << ',' << s.stress_ratio << ',' << s.stress_ratio_error
              << ',' << s.solid_fraction << ',' << s.solid_fraction_error << ','
              << c.mu(s.inertial_number) << ',' << c.phi(s.inertial_number) << ',' << mu_c << ','
              << phi_c << ',' << d_mu << ',' << d_phi << ',' << s.steps << ',' << s.extensions
              << ',' << s.wall_time << ',' << run_time;
          internal::write_coarse_grained(s.coarse_grained, {"solid_fraction", "stress_ratio"}, csv);
          csv << '\n';
          if (prm.progress)
            std::cout << "calibration: continuum at " << state_name(k) << ": mu = " << rounded(mu_c)
                      << " (particles " << rounded(s.stress_ratio) << " +- "
                      << rounded(s.stress_ratio_error, 2) << "), phi = " << rounded(phi_c)
                      << " (particles " << rounded(s.solid_fraction) << " +- "
                      << rounded(s.solid_fraction_error, 2) << ")" << std::endl;
        }
      write_file_atomically(dir + "/calibration.csv", csv.str());
      {
        double lowest = prm.inertial_numbers[0], highest = lowest;
        for (const double I : prm.inertial_numbers)
          lowest = std::min(lowest, I), highest = std::max(highest, I);
        std::vector<std::vector<double>> curve;
        for (unsigned int j = 0; j <= 100; ++j)
          {
            const double I = 0.5 * lowest * std::pow(4. * highest / lowest, j / 100.);
            curve.push_back({I, c.mu(I), c.phi(std::min(I, 1.))});
          }
        internal::write_figure(dir,
                               {{"inertial_number",
                                 "stress_ratio",
                                 "stress_ratio_error",
                                 "continuum_stress_ratio",
                                 "stress_ratio",
                                 "inertial number I",
                                 "stress ratio mu_eff",
                                 true},
                                {"inertial_number",
                                 "solid_fraction",
                                 "solid_fraction_error",
                                 "continuum_solid_fraction",
                                 "solid_fraction",
                                 "inertial number I",
                                 "solid fraction phi",
                                 true}},
                               {"stress_ratio", "solid_fraction"},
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
