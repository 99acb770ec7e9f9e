#include <deal.II/base/utilities.h>

#include <micropolar/continuum/jobs.h>
#include <micropolar/continuum/problem.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/output_directory.h>
#include <micropolar/core/summary.h>

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace micropolar
{
  namespace
  {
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

    void add_statistics(Summary &summary, const RunStatistics &s)
    {
      summary.set_measure("kinetic_energy", s.kinetic_energy);
      summary.set_measure("spin_l2_norm", s.spin_l2_norm);
      summary.set_measure("final_time", s.final_time);
      summary.set_measure("steps", s.steps);
      summary.set_measure("step_cuts", s.step_cuts);
      summary.set_measure("nonlinear_iterations", s.nonlinear_iterations);
      summary.set_measure("linear_iterations", s.linear_iterations);
      summary.set_measure("max_linear_iterations_per_step", s.max_linear_iterations);
      summary.set_measure("setup_time_s", s.setup_time);
      summary.set_measure("assembly_time_s", s.assembly_time);
      summary.set_measure("solve_time_s", s.solve_time);
      summary.set_measure("output_time_s", s.output_time);
      summary.set_measure("jacobian_relative_difference", s.jacobian_difference);
    }

    template <int dim>
    int run_dim(const Parameters &prm, MPI_Comm comm, Summary &summary)
    {
      ConditionalOStream pcout(std::cout, Utilities::MPI::this_mpi_process(comm) == 0);
      const std::string  dir  = prm.output_directory;
      const bool         spin = prm.spin;
      if (prm.job == Job::run)
        {
          MicropolarProblem<dim> problem(prm, comm);
          problem.make_mesh(0);
          problem.setup_system();
          pcout << "scene " << prm.scene_name << ": " << dim << "D, " << problem.n_cells()
                << " cells, " << problem.n_dofs() << " unknowns" << std::endl;
          const RunStatistics stats = problem.run(dir);
          summary.set("n_dofs", problem.n_dofs());
          summary.set("n_cells", problem.n_cells());
          add_statistics(summary, stats);
          if (prm.exact_solution != ExactSolutionKind::none)
            add_errors(summary, problem.compute_errors(), spin);
          if (!stats.success)
            {
              summary.set("status", "failed");
              summary.set("message", stats.message);
              pcout << "micropolar: " << stats.message << std::endl;
              return exit_numerical_failure;
            }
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
          if (!stats.success)
            {
              summary.set("status", "failed");
              summary.set("message", "cycle " + std::to_string(cycle) + ": " + stats.message);
              pcout << "micropolar: cycle " << cycle << ": " << stats.message << std::endl;
              return exit_numerical_failure;
            }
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
              add_statistics(summary, stats);
              add_errors(summary, e, spin);
            }
        }

      // rates: the smallest of the pairwise rates over the last three
      // cycles, and the least-squares slope over them
      auto rates = [&](const std::string &name, double SolutionErrors::*error) {
        const std::size_t n       = rows.size();
        double            minimum = std::numeric_limits<double>::infinity();
        for (std::size_t c = (n >= 3 ? n - 2 : 1); c < n; ++c)
          minimum = std::min(minimum,
                             std::log(rows[c - 1].errors.*error / rows[c].errors.*error) /
                               std::log(rows[c - 1].h / rows[c].h));
        const std::size_t first = n >= 3 ? n - 3 : 0;
        double            sx = 0, sy = 0, sxx = 0, sxy = 0, m = 0;
        for (std::size_t c = first; c < n; ++c)
          {
            const double x = std::log(rows[c].h), y = std::log(rows[c].errors.*error);
            sx += x, sy += y, sxx += x * x, sxy += x * y, m += 1;
          }
        const double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
        summary.set_measure(name + "_rate", minimum);
        summary.set_measure(name + "_rate_fit", slope);
        pcout << "rate " << name << ": " << std::setprecision(4) << minimum << " (least squares "
              << slope << ")" << std::setprecision(6) << std::endl;
      };
      rates("velocity_l2", &SolutionErrors::velocity_l2);
      rates("velocity_h1", &SolutionErrors::velocity_h1);
      if (spin)
        rates("spin_l2", &SolutionErrors::spin_l2);
      rates("pressure_l2", &SolutionErrors::pressure_l2);
      summary.set_measure("cycles", rows.size());
      return exit_success;
    }
  } // namespace

  Parameters read_and_check(ParameterHandler &handler, const std::string &file_name)
  {
    Parameters::declare(handler);
    read_parameter_file(handler, file_name);
    return parse_and_check(handler, file_name);
  }

  Parameters parse_and_check(ParameterHandler &handler, const std::string &file_name)
  {
    Parameters prm;
    prm.parameter_file = file_name;
    prm.parse(handler);
    prm.check_mesh();
    OutputDirectory::check(prm.output_directory, prm.replace_existing_output);
    return prm;
  }

  int run_continuum_job(const Parameters       &prm,
                        const ParameterHandler &handler,
                        MPI_Comm                comm,
                        Summary                *summary_out)
  {
    const auto  start = std::chrono::steady_clock::now();
    const bool  rank0 = Utilities::MPI::this_mpi_process(comm) == 0;
    const auto &dir   = prm.output_directory;
    if (rank0)
      {
        OutputDirectory::create(dir);
        std::ostringstream used;
        handler.print_parameters(used, ParameterHandler::PRM);
        write_file_atomically(dir + "/parameters_used.prm", used.str());
      }
    MPI_Barrier(comm);

    Summary summary;
    summary.set("scene", prm.scene_name);
    summary.set("parameter_file", prm.parameter_file);
    summary.set("law", prm.law_name);
    if (const auto *frictional = dynamic_cast<const FrictionalLaw *>(prm.law.get()))
      {
        summary.set("regularization", frictional->regularization_name());
        summary.set("regularization_delta", frictional->regularization_delta());
      }
    summary.set("dimension", prm.dimension);
    summary.set("mpi_ranks", Utilities::MPI::n_mpi_processes(comm));
    summary.set("job", prm.job == Job::run ? "run" : "convergence study");
    summary.set("status", "success");
    int code = exit_success;
    try
      {
        code = prm.dimension == 2 ? run_dim<2>(prm, comm, summary) : run_dim<3>(prm, comm, summary);
      }
    catch (const std::exception &e)
      {
        summary.set("status", "failed");
        summary.set("message", e.what());
        code = exit_internal_error;
        if (rank0)
          std::cerr << "micropolar: " << e.what() << std::endl;
      }
    summary.set("wall_time_s", seconds_since(start));
    if (rank0)
      summary.write(dir + "/summary.json");
    if (summary_out)
      *summary_out = summary;
    return code;
  }
} // namespace micropolar
