#include <deal.II/base/utilities.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>

#include <micropolar/continuum/problem.h>
#include <micropolar/continuum/time_stepper.h>
#include <micropolar/core/binary_io.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/run_control.h>
#include <micropolar/core/summary.h>

#include <Teuchos_ParameterList.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>

namespace micropolar
{
  namespace
  {
    /**
     * Block upper-triangular preconditioner of the saddle-point system
     * [A B^T; B 0]: one AMG V-cycle for the velocity-spin block A and a
     * viscosity-scaled pressure mass matrix (inverted roughly by CG) for
     * the Schur complement. Used inside FGMRES, so its inner solves may be
     * inexact and vary from one application to the next.
     */
    class BlockSchurPreconditioner : public Subscriptor
    {
    public:
      BlockSchurPreconditioner(const TrilinosWrappers::BlockSparseMatrix  &system,
                               const TrilinosWrappers::SparseMatrix       &pressure_mass,
                               const TrilinosWrappers::PreconditionAMG    &velocity_amg,
                               const TrilinosWrappers::PreconditionJacobi &mass_jacobi)
          : system(system)
          , pressure_mass(pressure_mass)
          , velocity_amg(velocity_amg)
          , mass_jacobi(mass_jacobi)
      {
      }

      void vmult(TrilinosWrappers::MPI::BlockVector       &dst,
                 const TrilinosWrappers::MPI::BlockVector &src) const
      {
        dst.block(1) = 0.;
        ReductionControl                        control(200, 1e-30, 1e-3, false, false);
        SolverCG<TrilinosWrappers::MPI::Vector> cg(control);
        try
          {
            cg.solve(pressure_mass, dst.block(1), src.block(1), mass_jacobi);
          }
        catch (const SolverControl::NoConvergence &)
          {
            // an inexact Schur solve is acceptable inside FGMRES
          }
        dst.block(1) *= -1.;
        TrilinosWrappers::MPI::Vector rhs(src.block(0));
        system.block(0, 1).vmult(rhs, dst.block(1));
        rhs.sadd(-1., src.block(0));
        velocity_amg.vmult(dst.block(0), rhs);
      }

    private:
      const TrilinosWrappers::BlockSparseMatrix  &system;
      const TrilinosWrappers::SparseMatrix       &pressure_mass;
      const TrilinosWrappers::PreconditionAMG    &velocity_amg;
      const TrilinosWrappers::PreconditionJacobi &mass_jacobi;
    };

    /// An approximate solve with one diagonal block: dst = B^-1 src.
    using BlockSolve =
      std::function<void(TrilinosWrappers::MPI::Vector &, const TrilinosWrappers::MPI::Vector &)>;

    /**
     * Block upper-triangular preconditioner of the fast regime's system
     * [A B^T E^T; B' C G^T; E' G' D] (velocity-spin, ln p, ln eps): the
     * balance of ln eps by an approximate solve with D, the pressure by one
     * with an approximation of its Schur complement S = C - B' A^-1 B^T, and
     * the velocity-spin block by one with A on the residual the other two
     * leave. Used inside FGMRES.
     */
    class FastBlockPreconditioner : public Subscriptor
    {
    public:
      FastBlockPreconditioner(const TrilinosWrappers::BlockSparseMatrix &system,
                              BlockSolve                                 velocity,
                              BlockSolve                                 schur,
                              BlockSolve                                 energy)
          : system(system)
          , velocity(std::move(velocity))
          , schur(std::move(schur))
          , energy(std::move(energy))
      {
      }

      void vmult(TrilinosWrappers::MPI::BlockVector       &dst,
                 const TrilinosWrappers::MPI::BlockVector &src) const
      {
        const bool with_energy = static_cast<bool>(energy);
        if (with_energy)
          energy(dst.block(2), src.block(2));
        TrilinosWrappers::MPI::Vector pressure_rhs(src.block(1));
        if (with_energy)
          {
            TrilinosWrappers::MPI::Vector coupled(src.block(1));
            system.block(1, 2).vmult(coupled, dst.block(2));
            pressure_rhs -= coupled;
          }
        schur(dst.block(1), pressure_rhs);
        TrilinosWrappers::MPI::Vector rhs(src.block(0)), coupled(src.block(0));
        system.block(0, 1).vmult(coupled, dst.block(1));
        rhs -= coupled;
        if (with_energy)
          {
            system.block(0, 2).vmult(coupled, dst.block(2));
            rhs -= coupled;
          }
        velocity(dst.block(0), rhs);
      }

    private:
      const TrilinosWrappers::BlockSparseMatrix &system;
      BlockSolve                                 velocity, schur, energy;
    };

    /**
     * Copies the owned entries between the block vector of the iterative
     * path and the monolithic vector of the direct solver (same global
     * numbering).
     */
    template <typename From, typename To>
    void copy_owned_entries(const IndexSet &owned, const From &from, To &to)
    {
      for (const auto i : owned)
        to(i) = from(i);
      to.compress(VectorOperation::insert);
    }
  } // namespace

  template <int dim>
  unsigned int MicropolarProblem<dim>::solve_linear_system()
  {
    TimerOutput::Scope scope(timer, "solve");
    unsigned int       iterations = 0;
    if (prm.linear_solver == LinearSolverType::direct)
      {
        TrilinosWrappers::MPI::Vector rhs(locally_owned_dofs, mpi_communicator);
        TrilinosWrappers::MPI::Vector x(locally_owned_dofs, mpi_communicator);
        copy_owned_entries(locally_owned_dofs, system_rhs, rhs);
        SolverControl                  control(1, 0.);
        TrilinosWrappers::SolverDirect solver(
          control, TrilinosWrappers::SolverDirect::AdditionalData(false, "Amesos_Mumps"));
        solver.solve(monolithic_matrix, x, rhs);
        copy_owned_entries(locally_owned_dofs, x, newton_update);
        iterations = 1;
      }
    else
      {
        // the settings of the velocity-spin block's AMG, made only when one
        // is built (the fast regime keeps its hierarchies over many solves)
        const auto velocity_amg_data = [&]() {
          // the constant modes of the velocity-spin block, the one AMG sees
          ComponentMask first_block = layout.mask(FieldKind::velocity);
          if (layout.has(FieldKind::spin))
            first_block = first_block | layout.mask(FieldKind::spin);
          std::vector<std::vector<bool>> constant_modes;
          DoFTools::extract_constant_modes(dof_handler, first_block, constant_modes);
          const unsigned int n_local = owned_partitioning[0].n_elements();
          for (auto &mode : constant_modes)
            mode.resize(n_local);

          TrilinosWrappers::PreconditionAMG::AdditionalData data;
          data.elliptic              = true;
          data.higher_order_elements = true;
          data.smoother_sweeps       = 2;
          data.aggregation_threshold = 0.02;
          data.w_cycle        = true; // iterations flatter in the mesh size than with V-cycles
          data.constant_modes = constant_modes;
          if (prm.equations == Equations::fast_flow)
            {
              // the fast regime's block is dominated by the advection (cell
              // Reynolds numbers of 20 to 200, Courant numbers above 1): an
              // incomplete factorization smooths it where Chebyshev (tuned for
              // the symmetric slow regime) does not (1455 FGMRES iterations
              // per Newton iteration against 23 on 16 x 16 cells of
              // prm/fast_couette_fluctuation.prm at dt 0.02,
              // doc/verification_fast.md, "Solvers")
              data.smoother_type   = "ILU";
              data.smoother_sweeps = 1;
            }
          return data;
        };
        SolverControl control(
          prm.max_linear_iterations, prm.linear_tolerance * system_rhs.l2_norm(), false, false);
        SolverFGMRES<TrilinosWrappers::MPI::BlockVector> solver(
          control,
          SolverFGMRES<TrilinosWrappers::MPI::BlockVector>::AdditionalData(prm.krylov_restart));
        newton_update = 0.;
        if (prm.equations == Equations::fast_flow)
          {
            const auto build = [&]() {
              TimerOutput::Scope build_scope(timer, "preconditioner");
              // the Schur approximation and the ln eps block carry the
              // advection too (of the density and of eps): one AMG W-cycle
              // with the ILU smoother each, as good as exact solves of them
              // on the 4 x 32 cells of the chute with fluctuation energy
              // (49.5 against 49.0 FGMRES iterations per Newton iteration;
              // one ILU sweep each: 512)
              TrilinosWrappers::PreconditionAMG::AdditionalData scalar_data;
              scalar_data.elliptic        = true;
              scalar_data.smoother_type   = "ILU";
              scalar_data.smoother_sweeps = 1;
              scalar_data.w_cycle         = true;
              fast_preconditioners        = std::make_unique<FastPreconditioners>();
              auto &amg                   = *fast_preconditioners;
              {
                Teuchos::ParameterList parameters;
                velocity_amg_data().set_parameters(
                  parameters, amg.velocity_constant_modes, block_matrix.block(0, 0));
                // in 3D, plain (unsmoothed) aggregation and Chebyshev on the
                // coarse levels: the smoothed prolongator made the first coarse level
                // denser than the fine one (2567 entries a row against 322 on
                // the 3D chute of 103,160 unknowns), and its ILU took 33 of the
                // 45 s of a build, serial in effect on 2 ranks. With these the
                // build takes 6 s and the iterations do not grow (82 against
                // 88 in two steps; doc/verification_fast.md, "Solvers")
                // (2D keeps the smoothed aggregation its scaling was measured with)
                if (dim == 3)
                  {
                    parameters.set("aggregation: damping factor", 0.);
                    for (unsigned int level = 1; level < 10; ++level)
                      parameters.set("smoother: type (level " + std::to_string(level) + ")",
                                     std::string("Chebyshev"));
                  }
                amg.velocity.initialize(block_matrix.block(0, 0), parameters);
              }
              amg.schur.initialize(preconditioner_matrix.block(1, 1), scalar_data);
              amg.with_energy = layout.has(FieldKind::fluctuation_energy);
              if (amg.with_energy)
                amg.energy.initialize(block_matrix.block(2, 2), scalar_data);
              ++preconditioner_builds;
            };
            const auto solve_fast_system =
              [&](SolverFGMRES<TrilinosWrappers::MPI::BlockVector> &fgmres) {
                auto      &amg      = *fast_preconditioners;
                BlockSolve velocity = [&](auto &x, const auto &b) { amg.velocity.vmult(x, b); };
                BlockSolve schur    = [&](auto &x, const auto &b) { amg.schur.vmult(x, b); };
                BlockSolve energy;
                if (amg.with_energy)
                  energy = [&](auto &x, const auto &b) { amg.energy.vmult(x, b); };
                const FastBlockPreconditioner preconditioner(block_matrix, velocity, schur, energy);
                fgmres.solve(block_matrix, newton_update, system_rhs, preconditioner);
              };
            const bool reused = fast_preconditioners && prm.reuse_preconditioner &&
                                fast_preconditioners->first_iterations > 0;
            if (!reused)
              {
                build();
                solve_fast_system(solver);
                iterations = control.last_step();
              }
            else
              {
                // kept hierarchies get 2 n_first + 10 iterations (n_first:
                // the first solve's after their build), not the whole
                // limit: on 2 ranks and 1,186,200 unknowns of the 3D chute
                // a kept hierarchy stopped converging in the second step,
                // and FGMRES ran on towards max iterations for 30 min where
                // the whole 1-rank run took 12.5 (doc/verification_fast.md,
                // "Solvers")
                const unsigned int kept_limit = std::min(
                  prm.max_linear_iterations, 2 * fast_preconditioners->first_iterations + 10);
                SolverControl kept_control(kept_limit, control.tolerance(), false, false);
                SolverFGMRES<TrilinosWrappers::MPI::BlockVector> kept_solver(
                  kept_control,
                  SolverFGMRES<TrilinosWrappers::MPI::BlockVector>::AdditionalData(
                    prm.krylov_restart));
                try
                  {
                    solve_fast_system(kept_solver);
                    iterations = kept_control.last_step();
                  }
                catch (const SolverControl::NoConvergence &)
                  {
                    // the kept hierarchies no longer fit the matrix: once
                    // more with new ones and the whole limit (the
                    // iterations of both attempts are counted)
                    ++kept_preconditioners_given_up;
                    build();
                    newton_update = 0.;
                    solve_fast_system(solver);
                    iterations = kept_control.last_step() + control.last_step();
                  }
              }
            if (fast_preconditioners->first_iterations == 0)
              fast_preconditioners->first_iterations = std::max(1u, control.last_step());
          }
        else
          {
            TrilinosWrappers::PreconditionAMG velocity_amg;
            velocity_amg.initialize(block_matrix.block(0, 0), velocity_amg_data());
            TrilinosWrappers::PreconditionJacobi mass_jacobi;
            mass_jacobi.initialize(preconditioner_matrix.block(1, 1));
            const BlockSchurPreconditioner preconditioner(
              block_matrix, preconditioner_matrix.block(1, 1), velocity_amg, mass_jacobi);
            solver.solve(block_matrix, newton_update, system_rhs, preconditioner);
            iterations = control.last_step();
          }
      }
    zero_constraints.distribute(newton_update);
    return iterations;
  }

  template <int dim>
  double MicropolarProblem<dim>::check_jacobian(const TrilinosWrappers::MPI::BlockVector &iterate,
                                                const double                              time,
                                                const double                              dt,
                                                const std::array<double, 3>              &bdf)
  {
    // J * update against a central difference of the residual along the
    // update; system_rhs holds -R(iterate) and the matrix J(iterate).
    TrilinosWrappers::MPI::BlockVector jacobian_times_update(owned_partitioning, mpi_communicator);
    if (prm.linear_solver == LinearSolverType::direct)
      {
        TrilinosWrappers::MPI::Vector u(locally_owned_dofs, mpi_communicator),
          Ju(locally_owned_dofs, mpi_communicator);
        copy_owned_entries(locally_owned_dofs, newton_update, u);
        monolithic_matrix.vmult(Ju, u);
        copy_owned_entries(locally_owned_dofs, Ju, jacobian_times_update);
      }
    else
      block_matrix.vmult(jacobian_times_update, newton_update);

    const double epsilon =
      1e-6 * std::max(1., iterate.l2_norm()) / std::max(1e-300, newton_update.l2_norm());
    TrilinosWrappers::MPI::BlockVector difference(owned_partitioning, mpi_communicator),
      trial(owned_partitioning, mpi_communicator);
    trial = iterate;
    trial.add(epsilon, newton_update);
    solution = trial;
    assemble(solution, false, time, dt, bdf);
    difference = system_rhs;
    trial      = iterate;
    trial.add(-epsilon, newton_update);
    solution = trial;
    assemble(solution, false, time, dt, bdf);
    difference -= system_rhs;
    difference *= -1. / (2. * epsilon); // (R(+) - R(-)) / 2 eps
    // Constrained rows (Dirichlet, periodic, hanging, the pinned pressure)
    // are not equations of the residual: the assembled matrix holds a
    // scaled identity there and the residual zero, so they are left out.
    for (const auto i : locally_owned_dofs)
      if (zero_constraints.is_constrained(i))
        {
          difference(i)            = 0.;
          jacobian_times_update(i) = 0.;
        }
    difference.compress(VectorOperation::insert);
    jacobian_times_update.compress(VectorOperation::insert);
    const double reference = difference.l2_norm();
    difference -= jacobian_times_update;
    solution              = iterate;
    const double relative = difference.l2_norm() / std::max(reference, 1e-300);
    pcout << "    Jacobian check: |J du - finite difference| / |finite difference| = " << relative
          << std::endl;
    return relative;
  }

  template <int dim>
  typename MicropolarProblem<dim>::StepResult MicropolarProblem<dim>::solve_step(
    const double time, const double dt, const std::array<double, 3> &bdf)
  {
    StepResult                         result;
    TrilinosWrappers::MPI::BlockVector iterate(owned_partitioning, mpi_communicator);
    iterate = old_solution;
    apply_boundary_values(time, iterate);
    solution = iterate;

    const bool single_solve     = prm.law->is_linear() && !prm.convective_inertia;
    double     initial_residual = 0.;
    for (unsigned int it = 0; it <= prm.max_nonlinear_iterations; ++it)
      {
        assemble(solution, true, time, dt, bdf);
        residual_norm = system_rhs.l2_norm();
        if (!std::isfinite(residual_norm))
          {
            std::string where;
            for (const auto &location :
                 Utilities::MPI::all_gather(mpi_communicator, non_finite_location))
              if (where.empty() && !location.empty())
                where = " in the " + location;
            result.reason = "the residual is not a number (NaN or infinite)" + where;
            return result;
          }
        if (it == 0)
          initial_residual = residual_norm;
        if (prm.nonlinear_verbose)
          pcout << "    iteration " << it << "  residual " << residual_norm << std::endl;
        if (residual_norm <= prm.nonlinear_tolerance * initial_residual || residual_norm == 0.)
          {
            result.converged = true;
            return result;
          }
        if (it == prm.max_nonlinear_iterations)
          break;

        try
          {
            const unsigned int builds = preconditioner_builds;
            const unsigned int n      = solve_linear_system();
            result.linear_iterations += n;
            if (prm.nonlinear_verbose)
              pcout << "      linear iterations " << n
                    << (preconditioner_builds > builds ? " (preconditioner built)" : "")
                    << std::endl;
          }
        catch (const std::exception &e)
          {
            // deal.II's "Additional information", without the stack trace
            std::string what  = e.what();
            const auto  start = what.find("Additional information:");
            if (start != std::string::npos)
              what = what.substr(start + 23);
            what = what.substr(0, std::min(what.find("Stacktrace"), std::size_t(300)));
            std::replace(what.begin(), what.end(), '\n', ' ');
            what.erase(std::unique(what.begin(),
                                   what.end(),
                                   [](const char a, const char b) { return a == ' ' && b == ' '; }),
                       what.end());
            result.reason = "the linear solver failed (" + trim(what) + ")";
            return result;
          }
        ++result.nonlinear_iterations;
        if (prm.check_jacobian)
          jacobian_difference =
            std::max(jacobian_difference, check_jacobian(iterate, time, dt, bdf));

        const double update_norm = newton_update.l2_norm();
        if (!std::isfinite(update_norm))
          {
            result.reason = "the Newton update is not a number";
            return result;
          }

        // a step in ln p (the fast regime's unknown) of more than
        // max_log_pressure_step multiplies the pressure by more than e^2 in
        // one iteration; the step is shortened to it (a damped Newton step
        // on a logarithmic unknown), before the line search
        double alpha   = 1.;
        bool   limited = false;
        if (layout.field(FieldKind::pressure).logarithmic)
          {
            constexpr double max_log_pressure_step = 2.;
            const double     largest =
              newton_update.block(layout.block_of_each_component()[pressure_component])
                .linfty_norm();
            if (largest > max_log_pressure_step)
              {
                alpha   = max_log_pressure_step / largest;
                limited = true;
              }
          }
        // backtracking line search on the residual norm
        TrilinosWrappers::MPI::BlockVector trial(owned_partitioning, mpi_communicator);
        trial = iterate;
        trial.add(alpha, newton_update);
        if (prm.line_search && !single_solve)
          for (unsigned int halving = 0; halving < 8; ++halving)
            {
              solution = trial;
              assemble(solution, false, time, dt, bdf);
              const double trial_norm = system_rhs.l2_norm();
              if (std::isfinite(trial_norm) && trial_norm <= (1. - 1e-4 * alpha) * residual_norm)
                break;
              alpha *= 0.5;
              trial = iterate;
              trial.add(alpha, newton_update);
            }
        iterate  = trial;
        solution = iterate;

        if (single_solve ||
            (!limited && update_norm <= prm.nonlinear_tolerance * iterate.l2_norm()))
          {
            result.converged = true;
            return result;
          }
      }
    std::ostringstream s;
    s << "the " << (prm.nonlinear_method == NonlinearMethod::newton ? "Newton" : "Picard")
      << " iteration did not converge in " << prm.max_nonlinear_iterations
      << " iterations (residual " << residual_norm << ", start " << initial_residual << ")";
    result.reason = s.str();
    return result;
  }

  template <int dim>
  RunStatistics MicropolarProblem<dim>::run(const std::string &output_directory)
  {
    return run(output_directory, "");
  }

  template <int dim>
  RunStatistics MicropolarProblem<dim>::run(const std::string &output_directory,
                                            const std::string &checkpoint_folder)
  {
    RunStatistics stats;
    const auto    wall_start   = std::chrono::steady_clock::now();
    double        earlier_wall = 0.; // of the runs before a resume
    auto          elapsed      = [&]() {
      return earlier_wall +
             std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    };
    const bool write = !output_directory.empty();
    // VTU and the profile are written at the same steps
    const bool         fields_output = prm.write_vtu || prm.profile_points > 0;
    std::ostringstream csv;
    csv << "step,time,dt,kinetic_energy,nonlinear_iterations,linear_iterations,wall_time_s,"
           "external_power,inertial_power,dissipation,plastic_dissipation";
    if (prm.slab_measures)
      csv << ",slab_mean_velocity,slab_acceleration,normal_velocity_ratio";
    csv << '\n';
    csv.precision(10);
    auto csv_measures =
      [&](std::ostream &out, const FlowMeasures &m, const double slab_acceleration) {
        out << ',' << m.external_power << ',' << m.inertial_power << ',' << m.dissipation << ','
            << m.plastic_dissipation;
        if (prm.slab_measures)
          out << ',' << m.slab_mean_velocity << ',' << slab_acceleration << ','
              << (m.max_velocity > 0. ? m.max_normal_velocity / m.max_velocity : 0.);
        out << '\n';
      };
    const bool rank0     = Utilities::MPI::this_mpi_process(mpi_communicator) == 0;
    auto       write_csv = [&]() {
      if (write && rank0)
        write_file_atomically(output_directory + "/statistics.csv", csv.str());
    };
    // each step's row is appended (and flushed) as it is made, so a killed
    // run's statistics.csv is complete to its last step; write_csv()
    // rewrites the whole file (the start, checkpoints, a resume, the end)
    auto append_csv = [&](const std::string &row) {
      if (!(write && rank0))
        return;
      std::ofstream out(output_directory + "/statistics.csv", std::ios::app);
      out << row;
      out.flush();
      if (!out)
        throw std::runtime_error("cannot write " + output_directory +
                                 "/statistics.csv (disk full, or a file size limit)");
    };

    set_initial_state();
    stats.initial_mass = compute_flow_measures(0., 0., {{0., 0., 0.}}).mass;
    if (prm.time_scheme != TimeScheme::steady)
      stats.measures = compute_flow_measures(0., 0., {{0., 0., 0.}});
    double       time  = 0.;
    unsigned int index = 0;
    vtu_records.clear();

    if (prm.time_scheme == TimeScheme::steady)
      {
        const StepResult r          = solve_step(0., 0., {{0., 0., 0.}});
        stats.nonlinear_iterations  = r.nonlinear_iterations;
        stats.linear_iterations     = r.linear_iterations;
        stats.max_linear_iterations = r.linear_iterations;
        stats.steps                 = 1;
        if (!r.converged)
          {
            stats.success = false;
            stats.message = "steady solve failed: " + r.reason;
            if (const auto tan_repose = prm.law->repose_angle_tangent())
              stats.message += "; a layer steeper than the law's angle of repose (" +
                               to_text(std::atan(*tan_repose) * 180. / numbers::PI) +
                               " deg) has no steady state: run it in time (time stepping/scheme "
                               "= bdf1 or bdf2)";
          }
        stats.measures = compute_flow_measures(0., 0., {{0., 0., 0.}});
        csv << 1 << ',' << 0. << ',' << 0. << ',' << kinetic_energy() << ','
            << r.nonlinear_iterations << ',' << r.linear_iterations << ',' << elapsed();
        csv_measures(csv, stats.measures, 0.);
      }
    else
      {
        TimeStepper::Settings control;
        control.second_order = prm.time_scheme == TimeScheme::bdf2;
        control.time_step    = prm.time_step;
        control.end_time     = prm.end_time;
        control.cut_factor   = prm.step_cut_factor;
        control.max_cuts     = prm.max_step_cuts;
        TimeStepper  stepper(control);
        const double end = prm.end_time;

        // the checkpoint: the vectors and mesh (save_checkpoint) and the
        // loop's state, bit for bit, one list of its fields for save (a
        // Writer) and load (a Reader)
        const bool checkpoints = !checkpoint_folder.empty();
        auto       loop_state =
          [&](const auto &archive, TimeStepper::State &state, std::string &rows, double &wall) {
            archive(state,
                    stats.nonlinear_iterations,
                    stats.linear_iterations,
                    stats.max_linear_iterations,
                    stats.measures,
                    stats.slab_acceleration,
                    stats.max_courant_number,
                    index,
                    vtu_records,
                    rows,
                    wall);
          };
        auto saved_loop_state = [&]() {
          std::ostringstream out(std::ios::binary);
          TimeStepper::State state = stepper.state();
          std::string        rows  = csv.str();
          double             wall  = elapsed();
          loop_state(binary::Writer{out}, state, rows, wall);
          return out.str();
        };
        if (checkpoints && prm.checkpoint.resume &&
            std::filesystem::exists(checkpoint_folder + "/state.bin"))
          {
            std::istringstream in(load_checkpoint(checkpoint_folder), std::ios::binary);
            TimeStepper::State state;
            std::string        rows;
            loop_state(binary::Reader{in}, state, rows, earlier_wall);
            stepper.restore(state);
            csv.str("");
            csv << rows;
            time = stepper.time();
            pcout << "resuming at step " << stepper.steps() + 1 << ", t = " << time << std::endl;
          }
        else if (write && fields_output)
          output_results(output_directory, index++, time);
        write_csv(); // the header, or the rows up to the checkpoint
        auto last_checkpoint = std::chrono::steady_clock::now();

        // h / |v|max of the state the next step starts from, for
        // time stepping/max courant number
        double advective_step = 0.;
        if (prm.max_courant_number > 0.)
          advective_step = compute_flow_measures(time, 0., {{0., 0., 0.}}).advective_time_step;
        while (!stepper.finished())
          {
            if (prm.max_courant_number > 0.)
              {
                // the parse-time bound on the steps does not see the cap
                if (stepper.steps() >= prm.max_steps)
                  {
                    stats.success = false;
                    stats.message = "time stepping/max steps = " + std::to_string(prm.max_steps) +
                                    " reached at t = " + to_text(time) +
                                    " under time stepping/max courant number = " +
                                    to_text(prm.max_courant_number) + " (the last step was " +
                                    to_text(stepper.state().previous_dt) + ")";
                    break;
                  }
                stepper.limit_next_step(prm.max_courant_number * advective_step);
              }
            StepResult r;
            const auto outcome = stepper.advance(
              [&](const double t, const double dt, const std::array<double, 3> &bdf) {
                r = solve_step(t, dt, bdf);
                stats.nonlinear_iterations += r.nonlinear_iterations;
                stats.linear_iterations += r.linear_iterations;
                return TimeStepper::Attempt{r.converged, r.reason};
              },
              [&](const double t, const double dt, const std::string &reason) {
                pcout << stepper.cut_message(t, dt, reason) << std::endl;
              });
            const unsigned int step = stepper.steps() + 1;
            if (!outcome.accepted)
              {
                stats.success = false;
                stats.message = stepper.failure_message(outcome);
                solution      = old_solution; // never keep a failed state
                break;
              }
            stats.max_linear_iterations =
              std::max(stats.max_linear_iterations, r.linear_iterations);
            {
              const FlowMeasures m =
                compute_flow_measures(outcome.time, outcome.dt, stepper.coefficients(outcome.dt));
              stats.slab_acceleration =
                (m.slab_mean_velocity - stats.measures.slab_mean_velocity) / outcome.dt;
              stats.measures = m;
              advective_step = m.advective_time_step;
              stats.max_courant_number =
                std::max(stats.max_courant_number, outcome.dt / m.advective_time_step);
              stats.max_mass_relative_change =
                std::max(stats.max_mass_relative_change,
                         std::abs(m.mass - stats.initial_mass) / stats.initial_mass);
            }
            if (prm.slab_measures && prm.parallel_flow_tolerance > 0 &&
                stats.measures.max_normal_velocity >
                  prm.parallel_flow_tolerance * stats.measures.max_velocity)
              {
                std::ostringstream s;
                s << "step " << step << " at t = " << outcome.time
                  << ": the layer left the parallel flow (max |v_y| / max |v| = "
                  << stats.measures.max_normal_velocity / stats.measures.max_velocity
                  << " > measures/parallel flow tolerance = " << prm.parallel_flow_tolerance
                  << "): a shear-banding instability of the rate-independent law, which the "
                     "couple stress regularizes only where the mesh resolves the grain radius "
                     "(smallest cell / a = "
                  << GridTools::minimal_cell_diameter(triangulation) / std::sqrt(double(dim)) /
                       prm.grain_radius
                  << "); refine the mesh or raise the grain radius";
                stats.success = false;
                stats.message = s.str();
                solution      = old_solution;
                break;
              }
            older_solution = old_solution;
            old_solution   = solution;
            stepper.accept(outcome);
            time = stepper.time();

            const double       energy = kinetic_energy();
            std::ostringstream row;
            row.precision(10);
            row << step << ',' << time << ',' << outcome.dt << ',' << energy << ','
                << r.nonlinear_iterations << ',' << r.linear_iterations << ',' << elapsed();
            csv_measures(row, stats.measures, stats.slab_acceleration);
            csv << row.str();
            append_csv(row.str());
            if (write && fields_output && prm.vtu_interval > 0 && step % prm.vtu_interval == 0)
              output_results(output_directory, index++, time);
            if (prm.progress)
              {
                const double left = elapsed() / time * (end - time);
                pcout << "step " << std::setw(5) << step << "  t = " << std::setw(10) << time
                      << "  dt = " << std::setw(10) << outcome.dt << "  nonlinear "
                      << r.nonlinear_iterations << "  linear " << r.linear_iterations;
                if (outcome.cuts > 0)
                  pcout << "  cuts " << outcome.cuts << " (" << stepper.total_cuts() << " in "
                        << step << " steps)";
                if (prm.print_timings)
                  pcout << "  elapsed " << std::fixed << std::setprecision(1) << elapsed()
                        << " s  left ~" << left << " s" << std::defaultfloat
                        << std::setprecision(6);
                pcout << std::endl;
              }
            if (Interruption::requested(mpi_communicator))
              {
                if (checkpoints)
                  {
                    save_checkpoint(checkpoint_folder, saved_loop_state());
                    write_csv();
                  }
                stats.interrupted = true;
                stats.message     = Interruption::signal_name() + " after step " +
                                std::to_string(step) + " (t = " + to_text(time) + ")" +
                                (checkpoints ? ": checkpoint written; continue with "
                                               "micropolar --resume"
                                             : "");
                break;
              }
            if (checkpoints && !stepper.finished())
              {
                const bool due = Utilities::MPI::broadcast(
                  mpi_communicator, prm.checkpoint.due(step, last_checkpoint), 0);
                if (due)
                  {
                    save_checkpoint(checkpoint_folder, saved_loop_state());
                    write_csv();
                    last_checkpoint = std::chrono::steady_clock::now();
                  }
              }
          }
        stats.steps     = stepper.steps();
        stats.step_cuts = stepper.total_cuts();
        stats.warnings  = stepper.warnings();
        if (dim == 3 && prm.equations == Equations::fast_flow &&
            prm.linear_solver == LinearSolverType::fgmres_block_amg &&
            stats.max_courant_number > 2.)
          stats.warnings.push_back(
            "the largest Courant number dt |v|max / h of the steps was " +
            to_text(stats.max_courant_number) +
            ": in 3D the FGMRES iterations of the fast regime grow in proportion to it above "
            "about 1; take a time step near advective_time_step_limit of summary.json, set "
            "time stepping/max courant number = 1, or linear solver/type = direct "
            "(doc/verification_fast.md, \"Solvers\")");
        for (const auto &warning : stats.warnings)
          pcout << "warning: " << warning << std::endl;
      }
    stats.jacobian_difference           = jacobian_difference;
    stats.preconditioner_builds         = preconditioner_builds;
    stats.kept_preconditioners_given_up = kept_preconditioners_given_up;
    stats.final_time                    = time;
    current_time                        = time;
    stats.kinetic_energy                = kinetic_energy();
    stats.spin_l2_norm                  = spin_norm();
    for (const auto &[id, force] : wall_forces)
      for (unsigned int d = 0; d < dim; ++d)
        stats.wall_forces[id][d] = force[d];
    if (prm.fast_state != FastStateKind::none)
      stats.fast_state = compute_fast_state_errors(stats.initial_mass);
    if (write && fields_output && stats.success && !stats.interrupted &&
        (prm.time_scheme == TimeScheme::steady || prm.vtu_interval == 0 ||
         stats.steps % prm.vtu_interval != 0))
      output_results(output_directory, index++, time);
    write_csv();

    const auto &times = timer.get_summary_data(TimerOutput::total_wall_time);
    auto        get   = [&](const std::string &name) {
      const auto it = times.find(name);
      return it == times.end() ? 0. : it->second;
    };
    stats.setup_time    = get("setup");
    stats.assembly_time = get("assembly");
    stats.solve_time    = get("solve");
    // a section inside "solve"
    stats.preconditioner_time = get("preconditioner");
    stats.output_time         = get("output");
    return stats;
  }

  template double MicropolarProblem<2>::check_jacobian(const TrilinosWrappers::MPI::BlockVector &,
                                                       double,
                                                       double,
                                                       const std::array<double, 3> &);
  template double MicropolarProblem<3>::check_jacobian(const TrilinosWrappers::MPI::BlockVector &,
                                                       double,
                                                       double,
                                                       const std::array<double, 3> &);
  template unsigned int MicropolarProblem<2>::solve_linear_system();
  template unsigned int MicropolarProblem<3>::solve_linear_system();
  template MicropolarProblem<2>::StepResult
  MicropolarProblem<2>::solve_step(double, double, const std::array<double, 3> &);
  template MicropolarProblem<3>::StepResult
  MicropolarProblem<3>::solve_step(double, double, const std::array<double, 3> &);
  template RunStatistics MicropolarProblem<2>::run(const std::string &);
  template RunStatistics MicropolarProblem<3>::run(const std::string &);
  template RunStatistics MicropolarProblem<2>::run(const std::string &, const std::string &);
  template RunStatistics MicropolarProblem<3>::run(const std::string &, const std::string &);
} // namespace micropolar
