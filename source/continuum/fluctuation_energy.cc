#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/utilities.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>
#include <deal.II/numerics/vector_tools.h>

#include <micropolar/continuum/expression_field.h>
#include <micropolar/continuum/fluctuation_energy.h>
#include <micropolar/continuum/kinematics.h>
#include <micropolar/continuum/mesh.h>
#include <micropolar/continuum/time_stepper.h>
#include <micropolar/continuum/vtu_output.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/summary.h>

#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace micropolar
{
  namespace
  {
    /// The law's pressure factor P = dp/d eps and eps_eq at a point of the flow.
    struct Closure
    {
      double pressure_factor = 0.;
      double equilibrium     = 0.;
    };

    Closure closure_at(const Parameters &prm, const double omega_hat_squared)
    {
      LawState state;
      state.omega_hat_squared    = omega_hat_squared;
      state.density              = prm.density;
      state.fluctuation_energy   = 1.;
      state.grain_radius         = prm.grain_radius;
      const LawResponse response = prm.law->evaluate(state);
      return {response.d_pressure_d_fluctuation_energy,
              prm.law->equilibrium_fluctuation_energy(state)};
    }

    /// eps_eq and the pressure p = P eps for the VTU output.
    template <int dim>
    class EnergyPostprocessor : public DataPostprocessor<dim>
    {
    public:
      EnergyPostprocessor(const FluctuationEnergyProblem<dim> &problem, const Parameters &prm)
          : problem(problem)
          , prm(prm)
      {
      }

      void evaluate_scalar_field(const DataPostprocessorInputs::Scalar<dim> &inputs,
                                 std::vector<Vector<double>> &computed) const override
      {
        for (unsigned int q = 0; q < inputs.solution_values.size(); ++q)
          {
            const auto    flow = problem.flow_at(inputs.evaluation_points[q]);
            const Closure c    = closure_at(prm, flow.omega_hat_squared);
            computed[q](0)     = c.equilibrium;
            computed[q](1)     = c.pressure_factor * inputs.solution_values[q];
          }
      }

      std::vector<std::string> get_names() const override
      {
        return {"equilibrium_fluctuation_energy", "pressure"};
      }

      std::vector<DataComponentInterpretation::DataComponentInterpretation>
      get_data_component_interpretation() const override
      {
        return {2, DataComponentInterpretation::component_is_scalar};
      }

      UpdateFlags get_needed_update_flags() const override
      {
        return update_values | update_quadrature_points;
      }

    private:
      const FluctuationEnergyProblem<dim> &problem;
      const Parameters                    &prm;
    };

    double seconds_since(const std::chrono::steady_clock::time_point start)
    {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
  } // namespace

  template <int dim>
  FluctuationEnergyProblem<dim>::FluctuationEnergyProblem(const Parameters &parameters,
                                                          MPI_Comm          communicator)
      : prm(parameters)
      , mpi_communicator(communicator)
      , pcout(std::cout, Utilities::MPI::this_mpi_process(communicator) == 0)
      , triangulation(communicator)
      , fe(parameters.energy_degree)
      , dof_handler(triangulation)
  {
    const auto &c = prm.function_constants;
    flow_velocity = make_expression_field<dim>(prm.flow_velocity, dim, c);
    flow_spin     = make_expression_field<dim>(prm.flow_spin, dim == 2 ? 1 : 3, c);
    initial_value = make_expression_field<dim>(prm.initial_energy, 1, c);
    exact_value   = make_expression_field<dim>(prm.exact_energy, 1, c);
    for (const auto &[id, g] : prm.energy_values)
      prescribed[id] = make_expression_field<dim>(g, 1, c);
    for (const auto &[id, q] : prm.energy_fluxes)
      inflow[id] = make_expression_field<dim>(q, 1, c);
  }

  template <int dim>
  FluctuationEnergyProblem<dim>::~FluctuationEnergyProblem()
  {
    dof_handler.clear();
  }

  template <int dim>
  void FluctuationEnergyProblem<dim>::make_mesh(const unsigned int extra_refinements)
  {
    make_coarse_mesh(prm, triangulation);
    triangulation.refine_global(prm.global_refinements + extra_refinements);
    volume = GridTools::volume(triangulation);
  }

  template <int dim>
  types::global_dof_index FluctuationEnergyProblem<dim>::n_dofs() const
  {
    return dof_handler.n_dofs();
  }

  template <int dim>
  double FluctuationEnergyProblem<dim>::mesh_size() const
  {
    double h = 0.;
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        h = std::max(h, cell->diameter());
    return Utilities::MPI::max(h, mpi_communicator) / std::sqrt(double(dim));
  }

  template <int dim>
  Tensor<1, dim> FluctuationEnergyProblem<dim>::velocity_at(const Point<dim> &point) const
  {
    Tensor<1, dim> v;
    if (flow_velocity)
      for (unsigned int i = 0; i < dim; ++i)
        v[i] = flow_velocity->value(point, i);
    return v;
  }

  template <int dim>
  typename FluctuationEnergyProblem<dim>::FlowPoint
  FluctuationEnergyProblem<dim>::flow_at(const Point<dim> &point) const
  {
    FlowPoint      flow;
    Tensor<2, dim> velocity_gradient;
    if (flow_velocity)
      for (unsigned int i = 0; i < dim; ++i)
        {
          flow.velocity[i]     = flow_velocity->value(point, i);
          velocity_gradient[i] = flow_velocity->gradient(point, i);
        }
    Tensor<1, 3> spin;
    Tensor<2, 3> spin_gradient;
    if (flow_spin)
      {
        const unsigned int first = dim == 2 ? 2 : 0; // plane flow: w = omega e_z
        for (unsigned int i = first; i < 3; ++i)
          {
            spin[i]                  = flow_spin->value(point, i - first);
            const Tensor<1, dim> row = flow_spin->gradient(point, i - first);
            for (unsigned int j = 0; j < dim; ++j)
              spin_gradient[i][j] = row[j];
          }
      }
    const RateMeasures x =
      rate_measures(embed_velocity_gradient<dim>(velocity_gradient), spin, spin_gradient);
    flow.omega_hat_squared = omega_hat_squared(prm.grain_radius, x, prm.rotational_coupling);
    flow.divergence        = trace(velocity_gradient);
    return flow;
  }

  template <int dim>
  void FluctuationEnergyProblem<dim>::setup_constraints(const double time)
  {
    constraints.clear();
    constraints.reinit(locally_relevant_dofs);
    DoFTools::make_hanging_node_constraints(dof_handler, constraints);
    for (const auto &pair : prm.periodic_pairs)
      DoFTools::make_periodicity_constraints(
        dof_handler, pair.first, pair.second, pair.direction, constraints);
    for (auto &[id, g] : prescribed)
      {
        g->set_time(time);
        VectorTools::interpolate_boundary_values(dof_handler, id, *g, constraints);
      }
    constraints.close();
  }

  template <int dim>
  void FluctuationEnergyProblem<dim>::setup_system()
  {
    const auto start = std::chrono::steady_clock::now();
    dof_handler.distribute_dofs(fe);
    locally_owned_dofs = dof_handler.locally_owned_dofs();
    DoFTools::extract_locally_relevant_dofs(dof_handler, locally_relevant_dofs);
    setup_constraints(0.);

    DynamicSparsityPattern dsp(locally_relevant_dofs);
    DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
    SparsityTools::distribute_sparsity_pattern(
      dsp, locally_owned_dofs, mpi_communicator, locally_relevant_dofs);
    system_matrix.reinit(locally_owned_dofs, locally_owned_dofs, dsp, mpi_communicator);

    for (auto *v : {&solution, &old_solution, &older_solution, &system_rhs})
      v->reinit(locally_owned_dofs, mpi_communicator);
    for (auto *v : {&relevant, &old_relevant, &older_relevant})
      v->reinit(locally_owned_dofs, locally_relevant_dofs, mpi_communicator);
    stats.setup_time += seconds_since(start);
  }

  template <int dim>
  void FluctuationEnergyProblem<dim>::assemble(const double                 time,
                                               const double                 dt,
                                               const std::array<double, 3> &bdf)
  {
    const auto start = std::chrono::steady_clock::now();
    setup_constraints(time);
    system_matrix  = 0.;
    system_rhs     = 0.;
    old_relevant   = old_solution;
    older_relevant = older_solution;

    const unsigned int degree = fe.degree;
    const QGauss<dim>  gauss(degree + 1);
    // the time-derivative, relaxation and compression terms: at the nodes
    // (lumped, a diagonal matrix) or with the Gauss rule
    const Quadrature<dim> nodal =
      prm.lumped_mass ? Quadrature<dim>(QGaussLobatto<dim>(degree + 1)) : Quadrature<dim>(gauss);
    FEValues<dim> fe_gauss(
      fe, gauss, update_values | update_gradients | update_quadrature_points | update_JxW_values);
    FEValues<dim> fe_nodal(fe, nodal, update_values | update_quadrature_points | update_JxW_values);
    FEFaceValues<dim> fe_face(fe,
                              QGauss<dim - 1>(degree + 1),
                              update_values | update_quadrature_points | update_JxW_values);

    const unsigned int                   n = fe.n_dofs_per_cell();
    FullMatrix<double>                   cell_matrix(n, n);
    Vector<double>                       cell_rhs(n);
    std::vector<types::global_dof_index> dofs(n);
    std::vector<double>                  old_values(nodal.size()), older_values(nodal.size());
    const double                         rho    = prm.density;
    const double                         lambda = prm.relaxation_rate;
    const double                         kappa  = prm.conductivity;
    if (flow_velocity)
      flow_velocity->set_time(time);
    if (flow_spin)
      flow_spin->set_time(time);
    for (auto &[id, q] : inflow)
      q->set_time(time);

    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          cell_matrix = 0.;
          cell_rhs    = 0.;
          fe_gauss.reinit(cell);
          for (unsigned int q = 0; q < gauss.size(); ++q)
            {
              const Tensor<1, dim> v  = velocity_at(fe_gauss.quadrature_point(q));
              const double         dx = fe_gauss.JxW(q);
              for (unsigned int i = 0; i < n; ++i)
                for (unsigned int j = 0; j < n; ++j)
                  cell_matrix(i, j) +=
                    (kappa * fe_gauss.shape_grad(i, q) * fe_gauss.shape_grad(j, q) +
                     rho * (v * fe_gauss.shape_grad(j, q)) * fe_gauss.shape_value(i, q)) *
                    dx;
            }
          fe_nodal.reinit(cell);
          fe_nodal.get_function_values(old_relevant, old_values);
          fe_nodal.get_function_values(older_relevant, older_values);
          for (unsigned int q = 0; q < nodal.size(); ++q)
            {
              const auto    flow = flow_at(fe_nodal.quadrature_point(q));
              const Closure c    = closure_at(prm, flow.omega_hat_squared);
              const double  dx   = fe_nodal.JxW(q);
              // rho (c0 eps + c1 eps_n + c2 eps_n-1)/dt + P eps div v + rho lambda (eps - eps_eq)
              const double reaction =
                rho * (bdf[0] / dt + lambda) + c.pressure_factor * flow.divergence;
              const double source =
                rho *
                (lambda * c.equilibrium - (bdf[1] * old_values[q] + bdf[2] * older_values[q]) / dt);
              for (unsigned int i = 0; i < n; ++i)
                {
                  const double phi_i = fe_nodal.shape_value(i, q);
                  for (unsigned int j = 0; j < n; ++j)
                    cell_matrix(i, j) += reaction * phi_i * fe_nodal.shape_value(j, q) * dx;
                  cell_rhs(i) += source * phi_i * dx;
                }
            }
          for (const auto f : cell->face_indices())
            if (cell->at_boundary(f))
              {
                const auto it = inflow.find(cell->face(f)->boundary_id());
                if (it == inflow.end())
                  continue;
                fe_face.reinit(cell, f);
                for (unsigned int q = 0; q < fe_face.n_quadrature_points; ++q)
                  {
                    const double flux = it->second->value(fe_face.quadrature_point(q));
                    for (unsigned int i = 0; i < n; ++i)
                      cell_rhs(i) += flux * fe_face.shape_value(i, q) * fe_face.JxW(q);
                  }
              }
          cell->get_dof_indices(dofs);
          constraints.distribute_local_to_global(
            cell_matrix, cell_rhs, dofs, system_matrix, system_rhs);
        }
    system_matrix.compress(VectorOperation::add);
    system_rhs.compress(VectorOperation::add);
    stats.assembly_time += seconds_since(start);
  }

  template <int dim>
  unsigned int FluctuationEnergyProblem<dim>::solve_linear_system()
  {
    const auto   start      = std::chrono::steady_clock::now();
    unsigned int iterations = 0;
    if (prm.linear_solver == LinearSolverType::direct)
      {
        SolverControl                  control(1, 0.);
        TrilinosWrappers::SolverDirect solver(
          control, TrilinosWrappers::SolverDirect::AdditionalData(false, "Amesos_Mumps"));
        solver.solve(system_matrix, solution, system_rhs);
      }
    else
      {
        TrilinosWrappers::PreconditionAMG                 amg;
        TrilinosWrappers::PreconditionAMG::AdditionalData data;
        data.elliptic = prm.conductivity > 0.;
        amg.initialize(system_matrix, data);
        SolverControl                              control(prm.max_linear_iterations,
                              prm.linear_tolerance * system_rhs.l2_norm());
        SolverGMRES<TrilinosWrappers::MPI::Vector> solver(
          control, SolverGMRES<TrilinosWrappers::MPI::Vector>::AdditionalData(prm.krylov_restart));
        solver.solve(system_matrix, solution, system_rhs, amg);
        iterations = control.last_step();
      }
    constraints.distribute(solution);
    stats.solve_time += seconds_since(start);
    return iterations;
  }

  template <int dim>
  std::pair<double, Point<dim>> FluctuationEnergyProblem<dim>::minimum_at_quadrature_points() const
  {
    double     minimum = std::numeric_limits<double>::infinity();
    Point<dim> where;
    // the Gauss points of the assembly and the nodes
    for (const Quadrature<dim> &rule : {Quadrature<dim>(QGauss<dim>(fe.degree + 1)),
                                        Quadrature<dim>(QGaussLobatto<dim>(fe.degree + 1))})
      {
        FEValues<dim>       values(fe, rule, update_values | update_quadrature_points);
        std::vector<double> eps(rule.size());
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              values.reinit(cell);
              values.get_function_values(relevant, eps);
              for (unsigned int q = 0; q < rule.size(); ++q)
                if (!(eps[q] >= minimum)) // a NaN is the smallest of all
                  {
                    minimum =
                      std::isnan(eps[q]) ? -std::numeric_limits<double>::infinity() : eps[q];
                    where = values.quadrature_point(q);
                  }
            }
      }
    // the smallest over the ranks, with its point
    const auto all = Utilities::MPI::all_gather(mpi_communicator, std::make_pair(minimum, where));
    std::pair<double, Point<dim>> result = all[0];
    for (const auto &item : all)
      if (item.first < result.first)
        result = item;
    return result;
  }

  template <int dim>
  std::array<double, 4> FluctuationEnergyProblem<dim>::integrals(const double time) const
  {
    const QGauss<dim> rule(fe.degree + 2);
    FEValues<dim> values(fe, rule, update_values | update_quadrature_points | update_JxW_values);
    std::vector<double>   eps(rule.size());
    std::array<double, 4> sum{{0., 0., 0., 0.}};
    if (exact_value)
      exact_value->set_time(time);
    if (flow_velocity)
      flow_velocity->set_time(time);
    if (flow_spin)
      flow_spin->set_time(time);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          values.reinit(cell);
          values.get_function_values(relevant, eps);
          for (unsigned int q = 0; q < rule.size(); ++q)
            {
              const Point<dim> &x  = values.quadrature_point(q);
              const double      dx = values.JxW(q);
              sum[0] += eps[q] * dx;
              sum[1] += closure_at(prm, flow_at(x).omega_hat_squared).equilibrium * dx;
              if (exact_value)
                {
                  const double exact = exact_value->value(x);
                  sum[2] += (eps[q] - exact) * (eps[q] - exact) * dx;
                  sum[3] += exact * exact * dx;
                }
            }
        }
    for (auto &s : sum)
      s = Utilities::MPI::sum(s, mpi_communicator);
    sum[0] /= volume;
    sum[1] /= volume;
    return sum;
  }

  template <int dim>
  void FluctuationEnergyProblem<dim>::output_results(const std::string &directory,
                                                     const unsigned int index,
                                                     const double       time)
  {
    const auto start = std::chrono::steady_clock::now();
    if (flow_velocity)
      flow_velocity->set_time(time);
    if (flow_spin)
      flow_spin->set_time(time);
    const EnergyPostprocessor<dim> derived(*this, prm);
    DataOut<dim>                   data_out;
    data_out.attach_dof_handler(dof_handler);
    data_out.add_data_vector(relevant, "fluctuation_energy");
    data_out.add_data_vector(relevant, derived);
    data_out.build_patches(fe.degree);
    write_solution_vtu(data_out, directory, index, time, mpi_communicator, vtu_records);
    stats.output_time += seconds_since(start);
  }

  template <int dim>
  FluctuationEnergyStatistics
  FluctuationEnergyProblem<dim>::run(const std::string &output_directory)
  {
    const bool   write = !output_directory.empty() && prm.write_vtu;
    unsigned int index = 0;

    // the initial state, with the prescribed values of t = 0
    if (initial_value)
      {
        initial_value->set_time(0.);
        VectorTools::interpolate(dof_handler, *initial_value, solution);
      }
    setup_constraints(0.);
    constraints.distribute(solution);
    old_solution               = solution;
    older_solution             = solution;
    relevant                   = solution;
    const auto initial_minimum = minimum_at_quadrature_points();
    stats.minimum_energy       = initial_minimum.first;
    if (prm.time_scheme != TimeScheme::steady && initial_minimum.first < 0.)
      {
        // a steady solve does not start from it
        std::ostringstream s;
        s << "fluctuation energy/initial value = '" << prm.initial_energy
          << "' (with the prescribed values) gives a negative fluctuation energy ("
          << initial_minimum.first << " at " << initial_minimum.second
          << ") on this mesh; it must be >= 0 at every quadrature point";
        stats.success = false;
        stats.message = s.str();
        return stats;
      }
    if (prm.time_scheme == TimeScheme::steady)
      stats.minimum_energy = std::numeric_limits<double>::infinity();
    if (write && prm.time_scheme != TimeScheme::steady)
      output_results(output_directory, index++, 0.);

    // an accepted state has eps >= 0 at every quadrature point; round-off
    // below zero (1e-12 of the largest value) is not a violation
    // the minimum of the last state checked (record() takes it, not a second evaluation)
    double last_minimum = initial_minimum.first;
    auto   check_state  = [&](const double time) -> TimeStepper::Attempt {
      relevant               = solution;
      const auto minimum     = minimum_at_quadrature_points();
      last_minimum           = minimum.first;
      const double magnitude = std::max(solution.linfty_norm(), 1e-300);
      if (minimum.first >= -1e-12 * magnitude)
        return {true, ""};
      std::ostringstream s;
      s << (std::isinf(minimum.first) ? "a fluctuation energy that is not a number"
                                         : "a negative fluctuation energy")
        << " (" << minimum.first << ") at " << minimum.second << ", t = " << time;
      return {false, s.str()};
    };
    // the measures of an accepted state; sums keeps those of the last one
    std::array<double, 4> sums{{0., 0., 0., 0.}};
    bool                  recorded = false;
    auto                  record   = [&](const double time) {
      stats.minimum_energy = std::min(stats.minimum_energy, last_minimum);
      sums                 = integrals(time);
      recorded             = true;
      if (exact_value && sums[3] > 0.)
        stats.max_relative_l2_error =
          std::max(stats.max_relative_l2_error, std::sqrt(sums[2] / sums[3]));
    };

    if (prm.time_scheme == TimeScheme::steady)
      {
        assemble(0., 1., {{0., 0., 0.}});
        const unsigned int iterations = solve_linear_system();
        stats.linear_iterations       = iterations;
        stats.max_linear_iterations   = iterations;
        const auto check              = check_state(0.);
        if (!check.converged)
          {
            stats.success = false;
            stats.message = "the steady solve gave " + check.reason;
          }
        stats.steps = 1;
        record(0.);
      }
    else
      {
        TimeStepper::Settings control;
        control.second_order = prm.time_scheme == TimeScheme::bdf2;
        control.time_step    = prm.time_step;
        control.end_time     = prm.end_time;
        control.cut_factor   = prm.step_cut_factor;
        control.max_cuts     = prm.max_step_cuts;
        TimeStepper stepper(control);
        while (!stepper.finished())
          {
            unsigned int iterations = 0;
            const auto   outcome    = stepper.advance(
              [&](const double t, const double dt, const std::array<double, 3> &bdf) {
                assemble(t, dt, bdf);
                iterations = solve_linear_system();
                stats.linear_iterations += iterations;
                const auto check = check_state(t);
                if (!check.converged)
                  solution = old_solution;
                return check;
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
                relevant      = solution;
                break;
              }
            stats.max_linear_iterations = std::max(stats.max_linear_iterations, iterations);
            older_solution              = old_solution;
            old_solution                = solution;
            stepper.accept(outcome);
            record(stepper.time());
            if (write && prm.vtu_interval > 0 && step % prm.vtu_interval == 0)
              output_results(output_directory, index++, stepper.time());
            if (prm.progress)
              pcout << "step " << std::setw(5) << step << "  t = " << std::setw(10)
                    << stepper.time() << "  dt = " << std::setw(10) << outcome.dt << "  linear "
                    << iterations
                    << (outcome.cuts > 0 ? "  cuts " + std::to_string(outcome.cuts) : "")
                    << std::endl;
          }
        stats.steps      = stepper.steps();
        stats.step_cuts  = stepper.total_cuts();
        stats.final_time = stepper.time();
        stats.warnings   = stepper.warnings();
      }
    relevant = solution;
    if (!recorded) // a run whose first step failed: the initial state
      {
        last_minimum = minimum_at_quadrature_points().first;
        record(stats.final_time);
      }
    stats.mean_energy             = sums[0];
    stats.mean_equilibrium_energy = sums[1];
    stats.l2_error                = std::sqrt(sums[2]);
    stats.l2_norm                 = std::sqrt(sums[3]);
    if (write && (prm.time_scheme == TimeScheme::steady || prm.vtu_interval == 0 ||
                  stats.steps % prm.vtu_interval != 0 || !stats.success))
      output_results(output_directory, index++, stats.final_time);
    return stats;
  }

  template class FluctuationEnergyProblem<2>;
  template class FluctuationEnergyProblem<3>;
} // namespace micropolar
