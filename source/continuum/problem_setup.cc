#include <deal.II/base/function_parser.h>
#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_renumbering.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/block_sparsity_pattern.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/numerics/vector_tools.h>

#include <micropolar/continuum/expression_field.h>
#include <micropolar/continuum/mesh.h>
#include <micropolar/continuum/problem.h>
#include <micropolar/core/input_error.h>

#include <fstream>
#include <limits>

namespace micropolar
{
  namespace
  {
    /**
     * The axis normal to the boundary @p id: the coordinate that every
     * vertex of each of its faces shares (a free-slip wall is a plane, or
     * a staircase of faces, normal to x, y or z); throws naming the
     * boundary otherwise. Collective.
     */
    template <int dim>
    unsigned int normal_axis(const Triangulation<dim> &triangulation,
                             const types::boundary_id  id,
                             const MPI_Comm            communicator)
    {
      std::vector<double> spread(dim, 0.);
      double              faces = 0.;
      for (const auto &cell : triangulation.active_cell_iterators())
        if (cell->is_locally_owned())
          for (const unsigned int f : cell->face_indices())
            if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == id)
              {
                faces += 1.;
                for (unsigned int d = 0; d < dim; ++d)
                  {
                    double low = std::numeric_limits<double>::max(), high = -low;
                    for (const unsigned int v : cell->face(f)->vertex_indices())
                      {
                        low  = std::min(low, cell->face(f)->vertex(v)[d]);
                        high = std::max(high, cell->face(f)->vertex(v)[d]);
                      }
                    spread[d] = std::max(spread[d], (high - low) / cell->diameter());
                  }
              }
      Utilities::MPI::max(spread, communicator, spread);
      faces = Utilities::MPI::sum(faces, communicator);
      for (unsigned int d = 0; d < dim; ++d)
        if (faces > 0. && spread[d] < 1e-10)
          return d;
      // every rank reaches this (the counts are reduced): an input error
      throw InputError::with_message(
        "boundary conditions/velocity",
        "boundary conditions/velocity: free-slip on boundary id " + std::to_string(id) +
          (faces > 0. ? " needs a boundary made of faces normal to x, y" +
                          std::string(dim == 3 ? " or z" : "")
                      : " names a boundary the mesh does not have"));
    }
  } // namespace

  template <int dim>
  MicropolarProblem<dim>::MicropolarProblem(const Parameters &parameters, MPI_Comm communicator)
      : prm(parameters)
      , mpi_communicator(communicator)
      , pcout(std::cout, Utilities::MPI::this_mpi_process(communicator) == 0)
      , triangulation(communicator)
      , layout(FieldLayout<dim>::of_scene(parameters))
      , fe(layout.make_finite_element())
      , dof_handler(triangulation)
      , n_spin(layout.n_components(FieldKind::spin))
      , spin_component(n_spin > 0 ? layout.first_component(FieldKind::spin) : 0)
      , pressure_component(layout.first_component(FieldKind::pressure))
      , pinned_pressure_dof(numbers::invalid_dof_index)
      , timer(communicator, pcout, TimerOutput::never, TimerOutput::wall_times)
  {
    exact_solution = create_exact_solution<dim>(prm, layout);
    body_force     = std::make_unique<FieldExpressions<dim>>(
      layout, prm.body_force, prm.body_couple, prm.function_constants);
    if (!prm.hydrostatic_body_force.empty())
      hydrostatic_force = std::make_unique<FieldExpressions<dim>>(
        layout, prm.hydrostatic_body_force, "", prm.function_constants);
    initial_values = std::make_unique<FieldExpressions<dim>>(
      layout, prm.initial_velocity, prm.initial_spin, prm.function_constants, prm.initial_pressure);
    prescribed_values = std::make_unique<FieldExpressions<dim>>(
      layout, prm.prescribed_velocity, prm.prescribed_spin, prm.function_constants);
  }

  template <int dim>
  MicropolarProblem<dim>::~MicropolarProblem()
  {
    dof_handler.clear();
  }

  template <int dim>
  void MicropolarProblem<dim>::make_mesh(const unsigned int extra_refinements)
  {
    TimerOutput::Scope scope(timer, "setup");
    make_coarse_mesh();
    triangulation.refine_global(prm.global_refinements + extra_refinements);
  }

  template <int dim>
  void MicropolarProblem<dim>::make_coarse_mesh()
  {
    micropolar::make_coarse_mesh(prm, triangulation);
  }

  namespace
  {
    /**
     * ln g for the component of ln eps, from the expression g of a
     * prescribed fluctuation energy (fluctuation energy/prescribed value);
     * g <= 0 at a boundary point is an input error naming the entry.
     */
    template <int dim>
    class LogarithmOfValue : public Function<dim>
    {
    public:
      LogarithmOfValue(const unsigned int                   n_components,
                       const unsigned int                   component,
                       const std::string                   &expression,
                       const std::map<std::string, double> &constants,
                       const double                         time)
          : Function<dim>(n_components)
          , component(component)
          , expression(expression)
          , parsed(make_expression_field<dim>(expression, 1, constants))
      {
        if (parsed)
          parsed->set_time(time);
      }

      double value(const Point<dim> &x, const unsigned int c) const override
      {
        if (c != component)
          return 0.;
        const double g = parsed ? parsed->value(x) : 0.;
        require(g > 0. && std::isfinite(g),
                "fluctuation energy/prescribed value",
                expression,
                "an expression > 0 on its boundary with scene/equations = fast (the unknown "
                "is ln eps)");
        return std::log(g);
      }

    private:
      const unsigned int                   component;
      const std::string                    expression;
      std::unique_ptr<FunctionParser<dim>> parsed;
    };
  } // namespace

  template <int dim>
  void MicropolarProblem<dim>::setup_constraints(const double time, const bool with_homogeneous)
  {
    const ComponentMask velocity_mask = layout.mask(FieldKind::velocity);
    const ComponentMask spin_mask     = layout.mask(FieldKind::spin);

    if (exact_solution)
      exact_solution->set_time(time);
    prescribed_values->set_time(time);
    const Functions::ZeroFunction<dim> zero(fe->n_components());

    for (const bool homogeneous : {true, false})
      {
        if (homogeneous && !with_homogeneous)
          continue; // the homogeneous constraints do not depend on time
        AffineConstraints<double> &c = homogeneous ? zero_constraints : boundary_value_constraints;
        c.clear();
        c.reinit(locally_relevant_dofs);
        DoFTools::make_hanging_node_constraints(dof_handler, c);
        for (const auto &pair : prm.periodic_pairs)
          DoFTools::make_periodicity_constraints(
            dof_handler, pair.first, pair.second, pair.direction, c);

        auto function_for = [&](const bool no_motion, const bool exact) -> const Function<dim> & {
          if (homogeneous || no_motion)
            return zero;
          if (exact)
            return *exact_solution;
          return *prescribed_values;
        };
        for (const auto &[id, condition] : prm.velocity_conditions)
          if (condition == VelocityCondition::free_slip)
            {
              std::vector<bool> normal(fe->n_components(), false);
              normal[layout.first_component(FieldKind::velocity) +
                     normal_axis(triangulation, id, mpi_communicator)] = true;
              VectorTools::interpolate_boundary_values(
                dof_handler, id, zero, c, ComponentMask(normal));
            }
          else if (condition != VelocityCondition::traction_free)
            VectorTools::interpolate_boundary_values(
              dof_handler,
              id,
              function_for(condition == VelocityCondition::no_slip,
                           condition == VelocityCondition::exact),
              c,
              velocity_mask);
        for (const auto &[id, condition] : prm.spin_conditions)
          if (condition != SpinCondition::couple_traction_free)
            VectorTools::interpolate_boundary_values(
              dof_handler,
              id,
              function_for(condition == SpinCondition::no_spin, condition == SpinCondition::exact),
              c,
              spin_mask);
        if (layout.has(FieldKind::fluctuation_energy))
          for (const auto &[id, expression] : prm.energy_values)
            {
              // fluctuation energy/prescribed value: eps = g > 0 on the
              // wall, imposed on the unknown ln eps
              const ComponentMask energy_mask = layout.mask(FieldKind::fluctuation_energy);
              if (homogeneous)
                VectorTools::interpolate_boundary_values(dof_handler, id, zero, c, energy_mask);
              else
                VectorTools::interpolate_boundary_values(
                  dof_handler,
                  id,
                  LogarithmOfValue<dim>(fe->n_components(),
                                        layout.first_component(FieldKind::fluctuation_energy),
                                        expression,
                                        prm.function_constants,
                                        time),
                  c,
                  energy_mask);
            }
        if (pinned_pressure_dof != numbers::invalid_dof_index &&
            locally_relevant_dofs.is_element(pinned_pressure_dof))
          {
            c.add_line(pinned_pressure_dof);
            if (!homogeneous)
              c.set_inhomogeneity(pinned_pressure_dof, prm.pressure_level); // slow flow: p itself
          }
        impose_in_domain(c, homogeneous, time);
        c.close();
      }
  }

  template <int dim>
  void MicropolarProblem<dim>::impose_in_domain(AffineConstraints<double> &c,
                                                const bool                 homogeneous,
                                                const double               time) const
  {
    // boundary conditions/imposed velocity component and imposed spin: the
    // value at every node that no boundary, periodicity or hanging node
    // already constrains
    const int component = prm.imposed_velocity_component;
    if (component < 0 && prm.imposed_spin.empty())
      return;
    const std::string   names = FunctionParser<dim>::default_variable_names() + ",t";
    FunctionParser<dim> velocity(1), spin(dim == 3 ? 3 : 1);
    if (component >= 0)
      velocity.initialize(names, prm.imposed_velocity, prm.function_constants, true);
    if (!prm.imposed_spin.empty())
      spin.initialize(names, prm.imposed_spin, prm.function_constants, true);
    velocity.set_time(time);
    spin.set_time(time);
    const unsigned int             velocity_component = layout.first_component(FieldKind::velocity);
    const std::vector<Point<dim>> &unit_points        = fe->get_unit_support_points();
    std::vector<types::global_dof_index> dofs(fe->n_dofs_per_cell());
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        {
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < dofs.size(); ++i)
            {
              const unsigned int k        = fe->system_to_component_index(i).first;
              const bool imposed_velocity = component >= 0 && k == velocity_component + component;
              const bool imposed_spin     = !prm.imposed_spin.empty() && n_spin > 0 &&
                                        k >= spin_component && k < spin_component + n_spin;
              if ((!imposed_velocity && !imposed_spin) || c.is_constrained(dofs[i]) ||
                  !locally_relevant_dofs.is_element(dofs[i]))
                continue;
              const Point<dim> x =
                StaticMappingQ1<dim>::mapping.transform_unit_to_real_cell(cell, unit_points[i]);
              c.add_line(dofs[i]);
              if (!homogeneous)
                c.set_inhomogeneity(dofs[i],
                                    imposed_velocity ? velocity.value(x)
                                                     : spin.value(x, k - spin_component));
            }
        }
  }

  template <int dim>
  void MicropolarProblem<dim>::setup_system()
  {
    TimerOutput::Scope scope(timer, "setup");
    fast_preconditioners.reset(); // they refer to the matrices set up here
    dof_handler.distribute_dofs(*fe);
    DoFRenumbering::Cuthill_McKee(dof_handler);
    const std::vector<unsigned int> block_component = layout.block_of_each_component();
    DoFRenumbering::component_wise(dof_handler, block_component);

    const std::vector<types::global_dof_index> dofs_per_block =
      DoFTools::count_dofs_per_fe_block(dof_handler, block_component);

    locally_owned_dofs = dof_handler.locally_owned_dofs();
    DoFTools::extract_locally_relevant_dofs(dof_handler, locally_relevant_dofs);
    owned_partitioning.clear();
    relevant_partitioning.clear();
    types::global_dof_index block_start = 0;
    for (const auto n : dofs_per_block)
      {
        owned_partitioning.push_back(locally_owned_dofs.get_view(block_start, block_start + n));
        relevant_partitioning.push_back(
          locally_relevant_dofs.get_view(block_start, block_start + n));
        block_start += n;
      }

    // Pin one pressure unknown when no boundary fixes the pressure level:
    // the unconstrained pressure dof at the lexicographically smallest
    // support point, a choice independent of the partition into ranks.
    pinned_pressure_dof = numbers::invalid_dof_index;
    setup_constraints(0.);
    if (prm.pin_pressure)
      {
        std::map<types::global_dof_index, Point<dim>> support_points;
        DoFTools::map_dofs_to_support_points(StaticMappingQ1<dim>::mapping,
                                             dof_handler,
                                             support_points,
                                             layout.mask(FieldKind::pressure));
        auto smaller = [](const Point<dim> &x, const Point<dim> &y) {
          for (unsigned int d = 0; d < dim; ++d)
            if (std::abs(x[d] - y[d]) > 1e-12 * (1. + std::abs(y[d])))
              return x[d] < y[d];
          return false;
        };
        std::pair<Point<dim>, types::global_dof_index> best(Point<dim>(),
                                                            numbers::invalid_dof_index);
        for (const auto &[dof, point] : support_points)
          if (locally_owned_dofs.is_element(dof) && !zero_constraints.is_constrained(dof) &&
              (best.second == numbers::invalid_dof_index || smaller(point, best.first)))
            best = {point, dof};
        const auto all = Utilities::MPI::all_gather(mpi_communicator, best);
        for (const auto &candidate : all)
          if (candidate.second != numbers::invalid_dof_index &&
              (pinned_pressure_dof == numbers::invalid_dof_index ||
               smaller(candidate.first, best.first)))
            {
              best                = candidate;
              pinned_pressure_dof = candidate.second;
            }
        setup_constraints(0.);
      }

    wall_velocity_dofs.clear();
    if (prm.equations == Equations::fast_flow)
      for (const auto &[id, condition] : prm.velocity_conditions)
        if (condition != VelocityCondition::traction_free)
          wall_velocity_dofs[id] =
            DoFTools::extract_boundary_dofs(dof_handler, layout.mask(FieldKind::velocity), {id});

    Table<2, DoFTools::Coupling> coupling(fe->n_components(), fe->n_components());
    for (unsigned int c = 0; c < fe->n_components(); ++c)
      for (unsigned int d = 0; d < fe->n_components(); ++d)
        coupling[c][d] = layout.couples(c, d) ? DoFTools::always : DoFTools::none;

    block_matrix.clear();
    monolithic_matrix.clear();
    preconditioner_matrix.clear();
    if (prm.linear_solver == LinearSolverType::direct)
      {
        DynamicSparsityPattern dsp(locally_relevant_dofs);
        DoFTools::make_sparsity_pattern(dof_handler, coupling, dsp, zero_constraints, false);
        SparsityTools::distribute_sparsity_pattern(
          dsp, locally_owned_dofs, mpi_communicator, locally_relevant_dofs);
        monolithic_matrix.reinit(locally_owned_dofs, locally_owned_dofs, dsp, mpi_communicator);
      }
    else
      {
        {
          BlockDynamicSparsityPattern dsp(relevant_partitioning);
          DoFTools::make_sparsity_pattern(dof_handler, coupling, dsp, zero_constraints, false);
          SparsityTools::distribute_sparsity_pattern(
            dsp, locally_owned_dofs, mpi_communicator, locally_relevant_dofs);
          block_matrix.reinit(owned_partitioning, dsp, mpi_communicator);
        }
        {
          Table<2, DoFTools::Coupling> mass_coupling(fe->n_components(), fe->n_components());
          for (unsigned int c = 0; c < fe->n_components(); ++c)
            for (unsigned int d = 0; d < fe->n_components(); ++d)
              mass_coupling[c][d] = (c == pressure_component && d == pressure_component)
                                      ? DoFTools::always
                                      : DoFTools::none; // the Schur approximation
          BlockDynamicSparsityPattern dsp(relevant_partitioning);
          DoFTools::make_sparsity_pattern(dof_handler, mass_coupling, dsp, zero_constraints, false);
          SparsityTools::distribute_sparsity_pattern(
            dsp, locally_owned_dofs, mpi_communicator, locally_relevant_dofs);
          preconditioner_matrix.reinit(owned_partitioning, dsp, mpi_communicator);
        }
      }

    for (auto *v : {&solution, &old_solution, &older_solution})
      v->reinit(owned_partitioning, relevant_partitioning, mpi_communicator);
    system_rhs.reinit(owned_partitioning, mpi_communicator);
    newton_update.reinit(owned_partitioning, mpi_communicator);
  }

  template <int dim>
  void MicropolarProblem<dim>::apply_boundary_values(const double                        time,
                                                     TrilinosWrappers::MPI::BlockVector &owned)
  {
    setup_constraints(time, false);
    boundary_value_constraints.distribute(owned);
  }

  template <int dim>
  void MicropolarProblem<dim>::set_initial_state()
  {
    TrilinosWrappers::MPI::BlockVector owned(owned_partitioning, mpi_communicator);
    if (exact_solution)
      {
        exact_solution->set_time(0.);
        VectorTools::interpolate(dof_handler, *exact_solution, owned);
      }
    else
      {
        initial_values->set_time(0.);
        VectorTools::interpolate(dof_handler, *initial_values, owned);
      }
    apply_boundary_values(0., owned);
    if (prm.equations == Equations::fast_flow)
      {
        set_equation_of_state_pressure(owned);
        // a prescribed fluctuation energy holds on its wall from the start
        boundary_value_constraints.distribute(owned);
      }
    solution       = owned;
    old_solution   = owned;
    older_solution = owned;
  }

  template <int dim>
  types::global_dof_index MicropolarProblem<dim>::n_dofs() const
  {
    return dof_handler.n_dofs();
  }

  template <int dim>
  double MicropolarProblem<dim>::mesh_size() const
  {
    return GridTools::maximal_cell_diameter(triangulation);
  }

  template <int dim>
  unsigned int MicropolarProblem<dim>::n_cells() const
  {
    return triangulation.n_global_active_cells();
  }

  template class MicropolarProblem<2>;
  template class MicropolarProblem<3>;
} // namespace micropolar
