#include <deal.II/base/numbers.h>
#include <deal.II/base/utilities.h>

#include <micropolar/continuum/fluctuation_energy.h>
#include <micropolar/continuum/jobs.h>
#include <micropolar/continuum/plane_shear_stability.h>
#include <micropolar/continuum/problem.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/least_squares.h>
#include <micropolar/core/output_directory.h>
#include <micropolar/core/summary.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace micropolar
{
  namespace
  {
    /// A trial of a sweep stopped by SIGTERM/SIGINT.
    struct Interrupted
    {
      std::string message;
    };

    double seconds_since(const std::chrono::steady_clock::time_point start)
    {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }

    void add_errors(Summary &summary, const SolutionErrors &e, const bool spin)
    {
      summary.set_measure("velocity_l2_error", e.velocity_l2);
      summary.set_measure("velocity_l2_relative_error", e.velocity_l2 / e.velocity_l2_norm);
      summary.set_measure("velocity_h1_error", e.velocity_h1);
      summary.set_measure("pressure_l2_error", e.pressure_l2);
      summary.set_measure("velocity_l2_norm", e.velocity_l2_norm);
      summary.set_measure("velocity_h1_norm", e.velocity_h1_norm);
      summary.set_measure("pressure_l2_norm", e.pressure_l2_norm);
      if (spin)
        {
          summary.set_measure("exact_spin_l2_norm", e.spin_l2_norm);
          summary.set_measure("spin_l2_error", e.spin_l2);
          summary.set_measure("spin_l2_relative_error", e.spin_l2 / e.spin_l2_norm);
        }
    }

    void add_statistics(Summary &summary, const RunStatistics &s, const bool slab)
    {
      summary.set_measure("kinetic_energy", s.kinetic_energy);
      summary.set_measure("spin_l2_norm", s.spin_l2_norm);
      summary.set_measure("final_time", s.final_time);
      summary.set_measure("steps", s.steps);
      summary.set_measure("step_cuts", s.step_cuts);
      for (const auto &warning : s.warnings)
        summary.add_warning(warning);
      summary.set_measure("nonlinear_iterations", s.nonlinear_iterations);
      summary.set_measure("linear_iterations", s.linear_iterations);
      summary.set_measure("max_linear_iterations_per_step", s.max_linear_iterations);
      summary.set_measure("preconditioner_builds", s.preconditioner_builds);
      summary.set_measure("kept_preconditioners_given_up", s.kept_preconditioners_given_up);
      summary.set_measure("setup_time_s", s.setup_time);
      summary.set_measure("assembly_time_s", s.assembly_time);
      summary.set_measure("solve_time_s", s.solve_time);
      summary.set_measure("preconditioner_time_s", s.preconditioner_time);
      summary.set_measure("output_time_s", s.output_time);
      summary.set_measure("jacobian_relative_difference", s.jacobian_difference);
      const FlowMeasures &m = s.measures;
      summary.set_measure("external_power", m.external_power);
      summary.set_measure("inertial_power", m.inertial_power);
      summary.set_measure("dissipation", m.dissipation);
      summary.set_measure("plastic_dissipation", m.plastic_dissipation);
      summary.set_measure("pressure_power", m.pressure_power);
      summary.set_measure("explicit_time_step_limit", m.explicit_time_step);
      summary.set_measure("advective_time_step_limit", m.advective_time_step);
      summary.set_measure("max_courant_number", s.max_courant_number);
      summary.set_measure("mass", m.mass);
      summary.set_measure("initial_mass", s.initial_mass);
      summary.set_measure("max_mass_relative_change", s.max_mass_relative_change);
      summary.set_measure("min_density", m.min_density);
      summary.set_measure("max_density", m.max_density);
      summary.set_measure("mean_pressure", m.mean_pressure);
      summary.set_measure("mean_density", m.mean_density);
      summary.set_measure("mean_shear_stress", m.mean_shear_stress);
      summary.set_measure("mean_shear_rate", m.mean_shear_rate);
      if (m.fluctuation_energy_error >= 0.)
        summary.set_measure("fluctuation_energy_error", m.fluctuation_energy_error);
      for (const auto &[id, force] : s.wall_forces)
        for (unsigned int d = 0; d < 3; ++d)
          if (d < 2 || force[2] != 0.)
            summary.set_measure("wall_force_" + std::string(1, "xyz"[d]) + "_" + std::to_string(id),
                                force[d]);
      if (s.fast_state.measured)
        {
          const FastStateErrors &e = s.fast_state;
          summary.set_measure("fast_state_density_error", e.density_error);
          summary.set_measure("fast_state_pressure_error", e.pressure_error);
          summary.set_measure("fast_state_shear_rate_error", e.shear_rate_error);
          if (e.fluctuation_energy_error >= 0.)
            summary.set_measure("fast_state_fluctuation_energy_error", e.fluctuation_energy_error);
          summary.set_measure("fast_state_exact_density", e.exact_density);
          summary.set_measure("fast_state_exact_depth", e.exact_depth);
          summary.set_measure("fast_state_lid_pressure", e.lid_pressure);
          summary.set_measure("fast_state_band_from", e.band_from);
          summary.set_measure("fast_state_band_to", e.band_to);
        }
      // the discrete power balance external = inertial + dissipation - pressure power
      const double scale = std::max({std::abs(m.external_power), m.dissipation, 1e-300});
      summary.set_measure(
        "power_balance_relative_residual",
        std::abs(m.external_power - m.inertial_power - m.dissipation + m.pressure_power) / scale);
      if (slab)
        {
          summary.set_measure("slab_mean_velocity", m.slab_mean_velocity);
          summary.set_measure("slab_acceleration", s.slab_acceleration);
          summary.set_measure("normal_velocity_ratio",
                              m.max_velocity > 0 ? m.max_normal_velocity / m.max_velocity : 0.);
        }
    }

    /// The body force of the scene @p prm at the origin at its end time.
    template <int dim>
    Tensor<1, dim> body_force_at_origin(const Parameters &prm)
    {
      const auto            layout = FieldLayout<dim>::incompressible_micropolar(prm);
      FieldExpressions<dim> loads(layout, prm.body_force, prm.body_couple, prm.function_constants);
      loads.set_time(prm.end_time);
      const unsigned int v = layout.first_component(FieldKind::velocity);
      Tensor<1, dim>     b;
      for (unsigned int d = 0; d < dim; ++d)
        b[d] = loads.value(Point<dim>(), v + d);
      return b;
    }

    /// Ends a job whose run failed numerically: status "failed", exit code 3.
    int failed(Summary &summary, const std::string &message, ConditionalOStream &pcout)
    {
      summary.set("status", "failed");
      summary.set("message", message);
      pcout << "micropolar: " << message << std::endl;
      return exit_numerical_failure;
    }

    /// Ends a job stopped by SIGTERM/SIGINT: status "interrupted", exit code 4.
    int interrupted(Summary &summary, const std::string &message, ConditionalOStream &pcout)
    {
      summary.set("status", "interrupted");
      summary.set("message", message);
      pcout << "micropolar: " << message << std::endl;
      return exit_interrupted;
    }

    /**
     * The angle-of-repose job (model.md 4.2): the chute scene is run at the
     * angles of the sweep until the layer first flows, then the bracket is
     * bisected. A run flows when its slab acceleration at the end time is
     * above the threshold; below it the layer has settled into creep. One
     * more run above the critical angle measures the slab acceleration
     * against eq. (33).
     */
    template <int dim>
    int angle_of_repose(const Parameters &prm, MPI_Comm comm, Summary &summary)
    {
      ConditionalOStream pcout(std::cout, Utilities::MPI::this_mpi_process(comm) == 0);
      const double       degree = numbers::PI / 180.;
      // the parse checked that the law has an angle of repose
      const double tan_critical  = prm.law->repose_angle_tangent().value();
      const double theory_angle  = std::atan(tan_critical) / degree;
      unsigned int trial_counter = 0;

      struct Trial
      {
        bool                    success = false;
        std::string             message;
        bool                    flows        = false;
        double                  acceleration = 0., force = 0., predicted = 0.;
        RunStatistics           stats;
        types::global_dof_index n_dofs  = 0;
        unsigned int            n_cells = 0;
      };
      auto run_at = [&](const double angle, const std::string &directory) {
        const auto start                         = std::chrono::steady_clock::now();
        Parameters p                             = prm;
        p.function_constants[prm.angle_constant] = angle;
        p.progress                               = false;
        if (!directory.empty()) // the acceleration run
          {
            if (!prm.acceleration_initial_velocity.empty())
              p.initial_velocity = prm.acceleration_initial_velocity;
            if (!prm.acceleration_initial_spin.empty())
              p.initial_spin = prm.acceleration_initial_spin;
            p.time_scheme = prm.acceleration_time_scheme;
            p.time_step   = prm.acceleration_time_step;
            p.end_time    = prm.acceleration_end_time;
          }
        MicropolarProblem<dim> problem(p, comm);
        problem.make_mesh(0);
        problem.setup_system();
        Trial t;
        t.stats = problem.run(directory);
        if (t.stats.interrupted)
          throw Interrupted{t.stats.message};
        t.n_dofs               = problem.n_dofs();
        t.n_cells              = problem.n_cells();
        t.success              = t.stats.success;
        t.message              = t.stats.message;
        const Tensor<1, dim> b = body_force_at_origin<dim>(p);
        t.force                = b.norm();
        t.predicted       = b[0] + b[1] * tan_critical; // g cos(theta) (tan theta - tan theta*)
        t.acceleration    = t.stats.slab_acceleration;
        t.flows           = t.acceleration > prm.flowing_threshold * t.force;
        const double wall = seconds_since(start);
        summary.add_table_row("angle_trials",
                              {{"trial", trial_counter++},
                               {"angle_deg", angle},
                               {"flows", t.flows ? 1 : 0},
                               {"slab_acceleration", t.acceleration},
                               {"slab_acceleration_over_force", t.acceleration / t.force},
                               {"steps", t.stats.steps},
                               {"step_cuts", t.stats.step_cuts},
                               {"nonlinear_iterations", t.stats.nonlinear_iterations},
                               {"wall_time_s", wall}});
        pcout << "  theta = " << std::fixed << std::setprecision(4) << angle
              << " deg: " << (t.success ? (t.flows ? "flows " : "creeps") : "FAILED")
              << "  slab acceleration " << std::scientific << std::setprecision(3) << t.acceleration
              << std::defaultfloat << std::setprecision(6) << "  (" << t.stats.nonlinear_iterations
              << " Newton iterations";
        if (prm.print_timings)
          pcout << ", " << std::fixed << std::setprecision(2) << wall << " s" << std::defaultfloat
                << std::setprecision(6);
        pcout << ")" << std::endl;
        return t;
      };
      auto fail       = [&](const std::string &message) { return failed(summary, message, pcout); };
      auto angle_text = [](const double angle) {
        std::ostringstream s;
        s << angle << " deg";
        return s.str();
      };

      pcout << "angle of repose: " << prm.law_name << " law, theory " << theory_angle << " deg"
            << std::endl;
      double low = 0., high = 0.;
      bool   bracketed = false;
      for (std::size_t k = 0; k < prm.angle_sweep.size() && !bracketed; ++k)
        {
          const double angle = prm.angle_sweep[k];
          const Trial  t     = run_at(angle, "");
          if (!t.success)
            return fail("the run at " + prm.angle_constant + " = " + angle_text(angle) +
                        " failed: " + t.message);
          if (t.flows && k == 0)
            return fail("the layer flows already at the first angle of the sweep (" +
                        angle_text(angle) + "): start 'angle of repose/sweep' lower");
          if (t.flows)
            {
              low       = prm.angle_sweep[k - 1];
              high      = angle;
              bracketed = true;
            }
        }
      if (!bracketed)
        return fail("the layer creeps at every angle of the sweep (up to " +
                    angle_text(prm.angle_sweep.back()) +
                    "): extend 'angle of repose/sweep' or lower 'flowing threshold'");
      while (high - low > prm.angle_tolerance)
        {
          const double middle = 0.5 * (low + high);
          const Trial  t      = run_at(middle, "");
          if (!t.success)
            return fail("the run at " + prm.angle_constant + " = " + angle_text(middle) +
                        " failed: " + t.message);
          (t.flows ? high : low) = middle;
        }
      const double critical = 0.5 * (low + high);
      pcout << "critical angle " << critical << " deg (bracket " << low << " .. " << high
            << "), theory " << theory_angle << " deg" << std::endl;
      summary.set_measure("critical_angle_deg", critical);
      summary.set_measure("theory_angle_deg", theory_angle);
      summary.set_measure("critical_angle_error_deg", critical - theory_angle);
      summary.set_measure("bracket_low_deg", low);
      summary.set_measure("bracket_high_deg", high);
      summary.set_measure("trials", trial_counter);

      // the flowing layer above the critical angle, with the scene's output
      const double accelerating = critical + prm.acceleration_angle_offset;
      const Trial  t            = run_at(accelerating, prm.output_directory);
      summary.set("n_dofs", t.n_dofs);
      summary.set("n_cells", t.n_cells);
      add_statistics(summary, t.stats, true);
      if (!t.success)
        return fail("the run at " + prm.angle_constant + " = " + angle_text(accelerating) +
                    " failed: " + t.message);
      summary.set_measure("acceleration_angle_deg", accelerating);
      summary.set_measure("predicted_slab_acceleration", t.predicted);
      summary.set_measure("slab_acceleration_ratio", t.acceleration / t.predicted);
      pcout << "slab acceleration at " << accelerating << " deg: " << t.acceleration
            << ", eq. (33) " << t.predicted << " (ratio " << t.acceleration / t.predicted << ")"
            << std::endl;
      return exit_success;
    }

    /// A scene of the fluctuation-energy equation in a prescribed flow.
    template <int dim>
    int run_fluctuation_energy(const Parameters &prm, MPI_Comm comm, Summary &summary)
    {
      ConditionalOStream            pcout(std::cout, Utilities::MPI::this_mpi_process(comm) == 0);
      FluctuationEnergyProblem<dim> problem(prm, comm);
      problem.make_mesh(0);
      problem.setup_system();
      pcout << "scene " << prm.scene_name << ": fluctuation energy, " << dim << "D, "
            << problem.n_dofs() << " unknowns" << std::endl;
      const FluctuationEnergyStatistics s = problem.run(prm.output_directory);
      summary.set("equations", "fluctuation energy");
      summary.set("n_dofs", problem.n_dofs());
      summary.set_measure("mesh_size", problem.mesh_size());
      summary.set_measure("conductivity", prm.conductivity);
      summary.set_measure("relaxation_rate", prm.relaxation_rate);
      summary.set_measure("relaxation_rate_times_time_step", prm.relaxation_rate * prm.time_step);
      summary.set_measure("final_time", s.final_time);
      summary.set_measure("steps", s.steps);
      summary.set_measure("step_cuts", s.step_cuts);
      summary.set_measure("linear_iterations", s.linear_iterations);
      summary.set_measure("max_linear_iterations_per_step", s.max_linear_iterations);
      summary.set_measure("minimum_fluctuation_energy", s.minimum_energy);
      summary.set_measure("mean_fluctuation_energy", s.mean_energy);
      summary.set_measure("mean_equilibrium_fluctuation_energy", s.mean_equilibrium_energy);
      summary.set_measure("setup_time_s", s.setup_time);
      summary.set_measure("assembly_time_s", s.assembly_time);
      summary.set_measure("solve_time_s", s.solve_time);
      summary.set_measure("output_time_s", s.output_time);
      for (const auto &warning : s.warnings)
        summary.add_warning(warning);
      if (!prm.exact_energy.empty())
        {
          summary.set_measure("fluctuation_energy_l2_error", s.l2_error);
          summary.set_measure("fluctuation_energy_l2_norm", s.l2_norm);
          summary.set_measure("fluctuation_energy_l2_relative_error",
                              s.l2_error / std::max(s.l2_norm, 1e-300));
          summary.set_measure("max_fluctuation_energy_l2_relative_error", s.max_relative_l2_error);
          pcout << "fluctuation energy: relative L2 error "
                << s.l2_error / std::max(s.l2_norm, 1e-300) << " at t = " << s.final_time
                << std::endl;
        }
      if (!s.success)
        return failed(summary, s.message, pcout);
      return exit_success;
    }

    /**
     * The plane-shear stability job (plane_shear_stability.h): the growth
     * rate of every wave vector of the grid (|k|, angle) into
     * growth_rates.csv, the most unstable direction of each |k| into
     * summary.json, and the verdict of Hadamard's test: the growth rate at
     * the two largest |k| positive and growing at least as |k| (exponent
     * >= 1) is an ill-posed problem.
     */
    int plane_shear_stability(const Parameters &prm, MPI_Comm comm, Summary &summary)
    {
      ConditionalOStream pcout(std::cout, Utilities::MPI::this_mpi_process(comm) == 0);
      PlaneShearState    base;
      base.density             = prm.density;
      base.shear_rate          = prm.stability_shear_rate;
      base.grain_radius        = prm.grain_radius;
      base.rotational_coupling = prm.rotational_coupling;
      base.conductivity        = prm.conductivity;
      base.relaxation_rate     = prm.relaxation_rate;
      const auto grid =
        growth_rates(*prm.law, base, prm.stability_wave_numbers, prm.stability_angles);
      std::ostringstream csv;
      csv << "wave_number,angle_deg,growth_rate,frequency\n" << std::setprecision(12);
      for (const auto &row : grid)
        csv << row.wave_number << ',' << row.angle << ',' << row.growth.rate << ','
            << row.growth.frequency << '\n';
      const auto rows = most_unstable_directions(grid);
      pcout << "plane shear stability: " << prm.law_name << " law, density " << prm.density
            << ", shear rate " << prm.stability_shear_rate << std::endl;
      for (const auto &row : rows)
        {
          summary.add_table_row("most_unstable",
                                {{"wave_number", row.wave_number},
                                 {"angle_deg", row.angle},
                                 {"growth_rate", row.growth.rate},
                                 {"frequency", row.growth.frequency}});
          pcout << "  |k| = " << row.wave_number << ": largest growth rate " << row.growth.rate
                << " at " << row.angle << " deg" << std::endl;
        }
      const StabilityRow &last     = rows.back();
      double              exponent = 0.;
      if (rows.size() > 1)
        {
          const StabilityRow &before = rows[rows.size() - 2];
          if (last.growth.rate > 0. && before.growth.rate > 0.)
            exponent = std::log(last.growth.rate / before.growth.rate) /
                       std::log(last.wave_number / before.wave_number);
        }
      const bool ill_posed = rows.size() > 1 && last.growth.rate > 0. && exponent >= 1.;
      summary.set_measure("largest_growth_rate", last.growth.rate);
      summary.set_measure("largest_growth_rate_angle_deg", last.angle);
      summary.set_measure("growth_rate_exponent", exponent);
      summary.set_measure("ill_posed", ill_posed ? 1 : 0);
      pcout << (ill_posed ? "ill-posed: the growth rate grows as |k|^"
                          : "bounded growth at the largest |k| (exponent ")
            << exponent << (ill_posed ? "" : ")") << std::endl;
      on_rank_zero(comm, [&]() {
        write_file_atomically(prm.output_directory + "/growth_rates.csv", csv.str());
      });
      return exit_success;
    }

    template <int dim>
    int run_dim(const Parameters &prm, MPI_Comm comm, Summary &summary)
    {
      ConditionalOStream pcout(std::cout, Utilities::MPI::this_mpi_process(comm) == 0);
      const std::string  dir  = prm.output_directory;
      const bool         spin = prm.spin;
      if (prm.equations == Equations::fluctuation_energy)
        return run_fluctuation_energy<dim>(prm, comm, summary);
      if (prm.job == Job::plane_shear_stability)
        return plane_shear_stability(prm, comm, summary);
      if (prm.job == Job::angle_of_repose)
        try
          {
            return angle_of_repose<dim>(prm, comm, summary);
          }
        catch (const Interrupted &e)
          {
            return interrupted(summary, e.message, pcout);
          }
      if (prm.job == Job::run)
        {
          const std::string      checkpoint = dir + "/checkpoint";
          MicropolarProblem<dim> problem(prm, comm);
          // a run killed before its first checkpoint starts from the beginning
          if (prm.checkpoint.resume && std::filesystem::exists(checkpoint + "/state.bin"))
            problem.load_mesh(checkpoint);
          else
            problem.make_mesh(0);
          problem.setup_system();
          pcout << "scene " << prm.scene_name << ": " << dim << "D, " << problem.n_cells()
                << " cells, " << problem.n_dofs() << " unknowns" << std::endl;
          const RunStatistics stats = problem.run(dir, checkpoint);
          summary.set("n_dofs", problem.n_dofs());
          summary.set("n_cells", problem.n_cells());
          if (stats.interrupted)
            return interrupted(summary, stats.message, pcout);
          // a diverged iterate is no result: report the failure, not its values
          if (!stats.success && prm.time_scheme == TimeScheme::steady)
            return failed(summary, stats.message, pcout);
          add_statistics(summary, stats, prm.slab_measures);
          if (prm.exact_solution != ExactSolutionKind::none)
            add_errors(summary, problem.compute_errors(), spin);
          if (!stats.success)
            return failed(summary, stats.message, pcout);
          return exit_success;
        }

      // convergence study
      struct Row
      {
        double         h, n_dofs, wall;
        SolutionErrors errors;
      };
      std::vector<Row> rows;
      pcout << "cycle  cells      unknowns   h          |v-vh|/|v|   |w-wh|/|w|   |p-ph|"
            << std::endl;
      for (unsigned int cycle = 0; cycle < prm.convergence_cycles; ++cycle)
        {
          const auto             start = std::chrono::steady_clock::now();
          MicropolarProblem<dim> problem(prm, comm);
          problem.make_mesh(cycle);
          problem.setup_system();
          const bool          last  = cycle + 1 == prm.convergence_cycles;
          const RunStatistics stats = problem.run(last ? dir : "");
          if (stats.interrupted)
            return interrupted(
              summary, "cycle " + std::to_string(cycle) + ": " + stats.message, pcout);
          if (!stats.success)
            return failed(summary, "cycle " + std::to_string(cycle) + ": " + stats.message, pcout);
          const SolutionErrors e = problem.compute_errors();
          const Row row{problem.mesh_size(), double(problem.n_dofs()), seconds_since(start), e};
          rows.push_back(row);
          summary.add_table_row("convergence",
                                {{"cycle", cycle},
                                 {"n_cells", problem.n_cells()},
                                 {"n_dofs", row.n_dofs},
                                 {"h", row.h},
                                 {"velocity_l2_error", e.velocity_l2},
                                 {"velocity_l2_relative_error", e.velocity_l2 / e.velocity_l2_norm},
                                 {"velocity_h1_error", e.velocity_h1},
                                 {"spin_l2_error", e.spin_l2},
                                 {"spin_l2_relative_error", spin ? e.spin_l2 / e.spin_l2_norm : 0.},
                                 {"pressure_l2_error", e.pressure_l2},
                                 {"nonlinear_iterations", stats.nonlinear_iterations},
                                 {"linear_iterations", stats.linear_iterations},
                                 {"wall_time_s", row.wall}});
          pcout << std::setw(5) << cycle << "  " << std::setw(9) << problem.n_cells() << "  "
                << std::setw(9) << problem.n_dofs() << "  " << std::scientific
                << std::setprecision(3) << row.h << "  " << e.velocity_l2 / e.velocity_l2_norm
                << "    " << (spin ? e.spin_l2 / e.spin_l2_norm : 0.) << "    " << e.pressure_l2
                << std::defaultfloat << std::setprecision(6);
          if (prm.print_timings)
            pcout << "  " << std::fixed << std::setprecision(2) << row.wall << " s"
                  << std::defaultfloat << std::setprecision(6);
          pcout << std::endl;
          if (last)
            {
              summary.set("n_dofs", problem.n_dofs());
              summary.set("n_cells", problem.n_cells());
              add_statistics(summary, stats, prm.slab_measures);
              add_errors(summary, e, spin);
            }
        }

      // rates: the smallest of the pairwise rates over the last three
      // cycles, and the least-squares slope over them
      auto rates =
        [&](const std::string &name, double SolutionErrors::*error, double SolutionErrors::*norm) {
          const std::size_t n       = rows.size();
          double            minimum = std::numeric_limits<double>::infinity();
          for (std::size_t c = (n >= 3 ? n - 2 : 1); c < n; ++c)
            minimum = std::min(minimum,
                               std::log(rows[c - 1].errors.*error / rows[c].errors.*error) /
                                 std::log(rows[c - 1].h / rows[c].h));
          const std::size_t   first = n >= 3 ? n - 3 : 0;
          std::vector<double> log_h, log_error;
          for (std::size_t c = first; c < n; ++c)
            {
              log_h.push_back(std::log(rows[c].h));
              log_error.push_back(std::log(rows[c].errors.*error));
            }
          const LeastSquaresFit fit   = fit_line(log_h, log_error);
          const double          slope = fit.coefficients[1];
          summary.set_measure(name + "_rate", minimum);
          summary.set_measure(name + "_rate_fit", slope);
          // how far the errors are from one power law over these cycles
          summary.set_measure(name + "_rate_fit_standard_error", fit.standard_error(1));
          pcout << "rate " << name << ": " << std::setprecision(4) << minimum << " (least squares "
                << slope << ")" << std::setprecision(6) << std::endl;
          // errors that do not fall under refinement (a rate below 1/2) are
          // not in the asymptotic range, unless they are at round-off, 1e-12
          // relative (an exactly represented field); errors that stall at
          // the solver tolerances (1e-10 and above) are not
          const Row &finest = rows.back();
          // relative to the field's own norm, or to the velocity's where the
          // exact field vanishes (the pressure of Poiseuille flow)
          const double scale =
            finest.errors.*norm > 0. ? finest.errors.*norm : finest.errors.velocity_l2_norm;
          const double relative   = finest.errors.*error / std::max(scale, 1e-300);
          const bool   asymptotic = minimum >= 0.5 || relative < 1e-12;
          summary.set_measure(name + "_in_asymptotic_range", asymptotic ? 1 : 0);
          if (!asymptotic)
            {
              std::ostringstream w;
              w << "the " << name << " error does not fall under refinement over the last cycles "
                << "(smallest rate " << minimum << ", relative error " << relative
                << " on the finest mesh): the study is not in the asymptotic range; refine "
                   "further (more cycles) or check the scene";
              summary.add_warning(w.str());
              pcout << "warning: " << w.str() << std::endl;
            }
        };
      rates("velocity_l2", &SolutionErrors::velocity_l2, &SolutionErrors::velocity_l2_norm);
      rates("velocity_h1", &SolutionErrors::velocity_h1, &SolutionErrors::velocity_h1_norm);
      if (spin)
        rates("spin_l2", &SolutionErrors::spin_l2, &SolutionErrors::spin_l2_norm);
      rates("pressure_l2", &SolutionErrors::pressure_l2, &SolutionErrors::pressure_l2_norm);
      summary.set_measure("cycles", rows.size());
      return exit_success;
    }
  } // namespace

  Parameters
  read_and_check(ParameterHandler &handler, const std::string &file_name, const bool resume)
  {
    Parameters::declare(handler);
    read_parameter_file(handler, file_name);
    return parse_and_check(handler, file_name, resume);
  }

  Parameters
  parse_and_check(ParameterHandler &handler, const std::string &file_name, const bool resume)
  {
    Parameters prm;
    prm.parameter_file = file_name;
    prm.parse(handler);
    prm.checkpoint.resume = resume;
    require(!resume || (prm.job == Job::run && prm.time_scheme != TimeScheme::steady),
            "scene/job",
            prm.job == Job::run ? "run (steady)" : "a study",
            "job = run with time stepping to resume (a steady solve, a convergence study and "
            "the angle-of-repose job have no checkpoint: run them again)");
    require(!resume || prm.equations == Equations::momentum,
            "scene/equations",
            "fluctuation energy",
            "momentum to resume (a fluctuation-energy scene has no checkpoint: run it again)");
    prm.check_mesh();
    OutputDirectory::check(prm.output_directory, prm.replace_existing_output, resume);
    return prm;
  }

  int run_continuum_job(const Parameters       &parameters,
                        const ParameterHandler &handler,
                        MPI_Comm                comm,
                        Summary                *summary_out)
  {
    const auto         start  = std::chrono::steady_clock::now();
    const bool         rank0  = Utilities::MPI::this_mpi_process(comm) == 0;
    const std::string &target = parameters.output_directory;
    const bool         resume = parameters.checkpoint.resume;
    // the run writes into the staging folder; the output folder keeps the
    // earlier run until this one has ended (OutputDirectory)
    Parameters prm       = parameters;
    prm.output_directory = OutputDirectory::staging(target);
    const auto &dir      = prm.output_directory;
    on_rank_zero(comm, [&]() {
      OutputDirectory::begin(target, resume);
      // a resumed run must be the run of its checkpoint
      const std::string record      = parameter_record(handler);
      const std::string record_file = dir + "/parameters_record.txt";
      if (resume)
        {
          std::ifstream      in(record_file);
          std::ostringstream saved;
          saved << in.rdbuf();
          require_same_parameters(saved.str(),
                                  record,
                                  {"output/progress",
                                   "output/print timings",
                                   "checkpoint/interval steps",
                                   "checkpoint/interval seconds"});
        }
      else
        write_file_atomically(record_file, record);
      std::ostringstream used;
      handler.print_parameters(used, ParameterHandler::PRM);
      write_file_atomically(dir + "/parameters_used.prm", used.str());
    });

    Summary summary;
    summary.set("scene", prm.scene_name);
    summary.set("parameter_file", prm.parameter_file);
    summary.set("law", prm.law_name);
    prm.law->report(summary);
    summary.set("dimension", prm.dimension);
    summary.set("mpi_ranks", Utilities::MPI::n_mpi_processes(comm));
    summary.set("job",
                prm.job == Job::run                 ? "run"
                : prm.job == Job::convergence_study ? "convergence study"
                : prm.job == Job::angle_of_repose   ? "angle of repose"
                                                    : "plane shear stability");
    summary.set("status", "success");
    int code = exit_success;
    try
      {
        code = prm.dimension == 2 ? run_dim<2>(prm, comm, summary) : run_dim<3>(prm, comm, summary);
      }
    catch (const InputError &e)
      {
        // found only once the mesh exists (a free-slip wall that is not a
        // plane): raised on every rank, reported as the input error it is
        summary.set("status", "failed");
        summary.set("message", e.what());
        code = exit_input_error;
        if (rank0)
          std::cerr << "micropolar: " << prm.parameter_file << ": " << e.what() << std::endl;
      }
    catch (const std::exception &e)
      {
        summary.set("status", "failed");
        summary.set("message", e.what());
        code = exit_internal_error;
        if (rank0 || Utilities::MPI::n_mpi_processes(comm) > 1)
          std::cerr << "micropolar: " << e.what() << std::endl;
        if (Utilities::MPI::n_mpi_processes(comm) > 1)
          {
            // the error may have reached this rank alone: the others would
            // wait for it in their next collective call, so end them all;
            // the output folder keeps the earlier run
            if (rank0)
              summary.write(dir + "/summary.json");
            MPI_Abort(comm, exit_internal_error);
          }
      }
    summary.set("wall_time_s", seconds_since(start));
    on_rank_zero(comm, [&]() {
      summary.write(dir + "/summary.json");
      if (code != exit_interrupted)
        std::filesystem::remove(dir + "/parameters_record.txt");
      OutputDirectory::finish(target, code);
    });
    if (summary_out)
      *summary_out = summary;
    return code;
  }
} // namespace micropolar
