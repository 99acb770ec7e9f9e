#include <deal.II/base/bounding_box.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>
#include <deal.II/numerics/vector_tools.h>

#include <micropolar/continuum/kinematics.h>
#include <micropolar/continuum/problem.h>
#include <micropolar/continuum/vtu_output.h>
#include <micropolar/core/summary.h>

#include "quadrature_fields.h"

#include <sstream>

namespace micropolar
{
  namespace
  {
    /**
     * What the fields give at one point beyond themselves: omega_hat, chi of
     * the law, the spin relative to the flow r = 1/2 curl v - w, and the
     * shear stress T_xy = chi (3/10 E_xy - c/2 r_z) (the x component of the
     * traction on a plane normal to y: across the depth of a chute) with its
     * ratio to the pressure.
     */
    struct PointQuantities
    {
      double       omega_hat = 0., chi = 0., shear_stress = 0., stress_ratio = 0.;
      double       density = 0.; ///< material/density, or the law's in the fast regime
      Tensor<1, 3> relative_spin;
    };

    template <int dim>
    PointQuantities point_quantities(const Parameters                  &prm,
                                     const FieldLayout<dim>            &layout,
                                     const Vector<double>              &values,
                                     const std::vector<Tensor<1, dim>> &gradients)
    {
      const RateMeasures m        = internal::point_rate_measures(layout, values, gradients);
      const unsigned int n_spin   = layout.n_components(FieldKind::spin);
      const double       coupling = n_spin > 0 ? prm.rotational_coupling : 0.;
      LawState           state;
      state.omega_hat_squared = omega_hat_squared(prm.grain_radius, m, coupling);
      state.pressure =
        internal::pressure_of_unknown(layout, values[layout.first_component(FieldKind::pressure)]);
      state.grain_radius       = prm.grain_radius;
      state.fluctuation_energy = internal::fluctuation_energy_of(layout, values);
      state.density            = internal::density_at(prm, state);
      PointQuantities result;
      result.omega_hat     = std::sqrt(state.omega_hat_squared);
      result.density       = state.density;
      result.chi           = prm.law->evaluate(state).chi;
      result.relative_spin = m.relative_spin;
      result.shear_stress =
        result.chi * (0.3 * m.deviatoric_strain_rate[0][1] - 0.5 * coupling * m.relative_spin[2]);
      result.stress_ratio = state.pressure != 0. ? result.shear_stress / state.pressure : 0.;
      return result;
    }

    /// The names of the PointQuantities columns, relative spin last.
    std::vector<std::string> point_quantity_names(const unsigned int n_spin)
    {
      std::vector<std::string> names = {"omega_hat", "chi", "shear_stress", "stress_ratio"};
      for (unsigned int d = 0; d < n_spin; ++d)
        names.emplace_back(n_spin == 1 ? "relative_spin"
                                       : std::string("relative_spin_") + "xyz"[d]);
      names.emplace_back("density");
      return names;
    }

    /// The derived fields of PointQuantities for ParaView.
    template <int dim>
    class DerivedFields : public DataPostprocessor<dim>
    {
    public:
      DerivedFields(const Parameters &prm, const FieldLayout<dim> &layout)
          : prm(prm)
          , layout(layout)
          , n_spin(layout.n_components(FieldKind::spin))
      {
      }

      std::vector<std::string> get_names() const override
      {
        auto names = point_quantity_names(n_spin);
        for (unsigned int d = 0; d < n_spin; ++d)
          names[4 + d] = "relative_spin"; // one vector in 3D
        return names;
      }

      std::vector<DataComponentInterpretation::DataComponentInterpretation>
      get_data_component_interpretation() const override
      {
        std::vector<DataComponentInterpretation::DataComponentInterpretation> kinds(
          4, DataComponentInterpretation::component_is_scalar);
        for (unsigned int d = 0; d < n_spin; ++d)
          kinds.push_back(n_spin == 1 ? DataComponentInterpretation::component_is_scalar
                                      : DataComponentInterpretation::component_is_part_of_vector);
        kinds.push_back(DataComponentInterpretation::component_is_scalar); // density
        return kinds;
      }

      UpdateFlags get_needed_update_flags() const override
      {
        return update_values | update_gradients;
      }

      void evaluate_vector_field(const DataPostprocessorInputs::Vector<dim> &inputs,
                                 std::vector<Vector<double>> &computed) const override
      {
        for (unsigned int q = 0; q < inputs.solution_values.size(); ++q)
          {
            const PointQuantities r = point_quantities<dim>(
              prm, layout, inputs.solution_values[q], inputs.solution_gradients[q]);
            computed[q](0) = r.omega_hat;
            computed[q](1) = r.chi;
            computed[q](2) = r.shear_stress;
            computed[q](3) = r.stress_ratio;
            for (unsigned int s = 0; s < n_spin; ++s)
              computed[q](4 + s) = r.relative_spin[n_spin == 1 ? 2 : s];
            computed[q](4 + n_spin) = r.density;
          }
      }

    private:
      const Parameters       &prm;
      const FieldLayout<dim> &layout;
      const unsigned int      n_spin;
    };
  } // namespace

  template <int dim>
  void MicropolarProblem<dim>::output_results(const std::string &directory,
                                              const unsigned int index,
                                              const double       time)
  {
    TimerOutput::Scope scope(timer, "output");
    const auto         names = layout.output_names();
    const auto         kinds = layout.output_interpretations();

    if (prm.write_vtu)
      {
        const DerivedFields<dim> derived(prm, layout);
        DataOut<dim>             data_out;
        data_out.attach_dof_handler(dof_handler);
        data_out.add_data_vector(solution, names, DataOut<dim>::type_dof_data, kinds);
        data_out.add_data_vector(solution, derived);
        Vector<float> subdomain(triangulation.n_active_cells());
        subdomain = static_cast<float>(triangulation.locally_owned_subdomain());
        data_out.add_data_vector(subdomain, "subdomain");
        data_out.build_patches(fe->degree);

        write_solution_vtu(data_out, directory, index, time, mpi_communicator, vtu_records);
      }
    if (prm.profile_points > 0)
      write_profile(directory, index, time);
  }

  template <int dim>
  void MicropolarProblem<dim>::write_profile(const std::string &directory,
                                             const unsigned int index,
                                             const double       time) const
  {
    Point<dim> start, end;
    for (unsigned int d = 0; d < dim; ++d)
      {
        start[d] = prm.profile_start[d];
        end[d]   = prm.profile_end[d];
      }
    const unsigned int n_points     = prm.profile_points;
    const unsigned int n_components = fe->n_components();
    const unsigned int n_derived    = 5 + n_spin;
    const unsigned int n_columns    = n_components + n_derived;
    // each rank evaluates the points in its own cells; a point on a
    // partition boundary is averaged over the ranks that found it
    std::vector<double>     values(n_points * (n_columns + 1), 0.);
    std::vector<Point<dim>> points(n_points);
    for (unsigned int k = 0; k < n_points; ++k)
      points[k] = start + (end - start) * (double(k) / (n_points - 1));
    std::vector<bool>                        found(n_points, false);
    std::vector<Vector<double>>              value(1, Vector<double>(n_components));
    std::vector<std::vector<Tensor<1, dim>>> gradient(1, std::vector<Tensor<1, dim>>(n_components));
    const auto                              &mapping = StaticMappingQ1<dim>::mapping;
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        const BoundingBox<dim> box = cell->bounding_box();
        for (unsigned int k = 0; k < n_points; ++k)
          {
            if (found[k] || !box.point_inside(points[k], 1e-10))
              continue;
            Point<dim> unit;
            try
              {
                unit = mapping.transform_real_to_unit_cell(cell, points[k]);
              }
            catch (...)
              {
                continue;
              }
            if (!GeometryInfo<dim>::is_inside_unit_cell(unit, 1e-10))
              continue;
            const Quadrature<dim> point(GeometryInfo<dim>::project_to_unit_cell(unit));
            FEValues<dim>         fe_values(mapping, *fe, point, update_values | update_gradients);
            fe_values.reinit(cell);
            fe_values.get_function_values(solution, value);
            fe_values.get_function_gradients(solution, gradient);
            double *row = &values[k * (n_columns + 1)];
            for (unsigned int c = 0; c < n_components; ++c)
              row[c] = value[0][c];
            const PointQuantities derived =
              point_quantities<dim>(prm, layout, value[0], gradient[0]);
            row[n_components]     = derived.omega_hat;
            row[n_components + 1] = derived.chi;
            row[n_components + 2] = derived.shear_stress;
            row[n_components + 3] = derived.stress_ratio;
            for (unsigned int s = 0; s < n_spin; ++s)
              row[n_components + 4 + s] = derived.relative_spin[n_spin == 1 ? 2 : s];
            row[n_components + 4 + n_spin] = derived.density;
            row[n_columns]                 = 1.;
            found[k]                       = true;
          }
      }
    Utilities::MPI::sum(values, mpi_communicator, values);
    if (Utilities::MPI::this_mpi_process(mpi_communicator) != 0)
      return;
    std::ostringstream csv;
    csv << "# time = " << time << "\ns";
    const char *axes[] = {"x", "y", "z"};
    for (unsigned int d = 0; d < dim; ++d)
      csv << ',' << axes[d];
    for (const auto &name : layout.column_names())
      csv << ',' << name;
    for (const auto &name : point_quantity_names(n_spin))
      csv << ',' << name;
    csv << '\n';
    csv.precision(12);
    for (unsigned int k = 0; k < n_points; ++k)
      {
        const double      weight = values[k * (n_columns + 1) + n_columns];
        const Point<dim> &x      = points[k];
        if (weight == 0.)
          continue; // outside the mesh
        csv << (x - start).norm();
        for (unsigned int d = 0; d < dim; ++d)
          csv << ',' << x[d];
        for (unsigned int c = 0; c < n_columns; ++c)
          csv << ',' << values[k * (n_columns + 1) + c] / weight;
        csv << '\n';
      }
    write_file_atomically(directory + "/profile_" + Utilities::int_to_string(index, 4) + ".csv",
                          csv.str());
  }

  template <int dim>
  SolutionErrors MicropolarProblem<dim>::compute_errors() const
  {
    SolutionErrors errors;
    if (!exact_solution)
      return errors;
    exact_solution->set_time(current_time);
    const QGauss<dim> quadrature(fe->degree + 2);

    TrilinosWrappers::MPI::BlockVector zero(
      owned_partitioning, relevant_partitioning, mpi_communicator);
    Vector<double> cellwise(triangulation.n_active_cells());
    auto           norm = [&](const TrilinosWrappers::MPI::BlockVector &u,
                    const unsigned int                        first,
                    const unsigned int                        last,
                    const VectorTools::NormType               type) {
      const ComponentSelectFunction<dim> mask(std::make_pair(first, last), fe->n_components());
      VectorTools::integrate_difference(
        dof_handler, u, *exact_solution, cellwise, quadrature, type, &mask);
      return VectorTools::compute_global_error(triangulation, cellwise, type);
    };
    // the component range of each field from the layout
    auto range = [&](const FieldKind kind) {
      const unsigned int first = layout.first_component(kind);
      return std::make_pair(first, first + layout.n_components(kind));
    };
    const auto v = range(FieldKind::velocity), p = range(FieldKind::pressure);

    // the pressure level is free (or pinned at one point): the discrete
    // pressure is compared after a shift to the mean of the exact one
    // (deal.II 9.4 integrates exact minus discrete for the 'mean' norm, so
    // against the zero vector it is the integral of the exact pressure)
    const double exact_mean =
      norm(zero, p.first, p.second, VectorTools::mean) / GridTools::volume(triangulation);
    TrilinosWrappers::MPI::BlockVector shifted(owned_partitioning, mpi_communicator);
    shifted = solution;
    const double mean_pressure =
      VectorTools::compute_mean_value(dof_handler, quadrature, solution, pressure_component);
    shifted.block(layout.field(FieldKind::pressure).block).add(exact_mean - mean_pressure);
    TrilinosWrappers::MPI::BlockVector ghosted(
      owned_partitioning, relevant_partitioning, mpi_communicator);
    ghosted = shifted;

    errors.velocity_l2      = norm(ghosted, v.first, v.second, VectorTools::L2_norm);
    errors.velocity_h1      = norm(ghosted, v.first, v.second, VectorTools::H1_seminorm);
    errors.pressure_l2      = norm(ghosted, p.first, p.second, VectorTools::L2_norm);
    errors.velocity_l2_norm = norm(zero, v.first, v.second, VectorTools::L2_norm);
    errors.velocity_h1_norm = norm(zero, v.first, v.second, VectorTools::H1_seminorm);
    errors.pressure_l2_norm = norm(zero, p.first, p.second, VectorTools::L2_norm);
    if (layout.has(FieldKind::spin))
      {
        const auto w        = range(FieldKind::spin);
        errors.spin_l2      = norm(ghosted, w.first, w.second, VectorTools::L2_norm);
        errors.spin_l2_norm = norm(zero, w.first, w.second, VectorTools::L2_norm);
      }
    return errors;
  }

  template <int dim>
  double MicropolarProblem<dim>::kinetic_energy() const
  {
    const QGauss<dim> quadrature(fe->degree + 1);
    FEValues<dim> fe_values(*fe, quadrature, update_values | update_gradients | update_JxW_values);
    std::vector<Vector<double>> values(quadrature.size(), Vector<double>(fe->n_components()));
    std::vector<std::vector<Tensor<1, dim>>> gradients(
      quadrature.size(), std::vector<Tensor<1, dim>>(fe->n_components()));
    const bool   fast         = prm.equations == Equations::fast_flow;
    const double spin_inertia = 0.4 * prm.grain_radius * prm.grain_radius;
    double       energy       = 0.;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          fe_values.get_function_values(solution, values);
          if (fast)
            fe_values.get_function_gradients(solution, gradients);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              double             e = 0.;
              const unsigned int v = layout.first_component(FieldKind::velocity);
              for (unsigned int d = 0; d < dim; ++d)
                e += values[q][v + d] * values[q][v + d];
              for (unsigned int s = 0; s < n_spin; ++s)
                e += spin_inertia * values[q][spin_component + s] * values[q][spin_component + s];
              const double rho =
                fast ? point_quantities<dim>(prm, layout, values[q], gradients[q]).density
                     : prm.density;
              energy += 0.5 * rho * e * fe_values.JxW(q);
            }
        }
    return Utilities::MPI::sum(energy, mpi_communicator);
  }

  template <int dim>
  double MicropolarProblem<dim>::spin_norm() const
  {
    if (n_spin == 0)
      return 0.;
    const QGauss<dim>                  quadrature(fe->degree + 2);
    Vector<double>                     cellwise(triangulation.n_active_cells());
    const ComponentSelectFunction<dim> mask(std::make_pair(spin_component, spin_component + n_spin),
                                            fe->n_components());
    VectorTools::integrate_difference(dof_handler,
                                      solution,
                                      Functions::ZeroFunction<dim>(fe->n_components()),
                                      cellwise,
                                      quadrature,
                                      VectorTools::L2_norm,
                                      &mask);
    return VectorTools::compute_global_error(triangulation, cellwise, VectorTools::L2_norm);
  }

  template void MicropolarProblem<2>::output_results(const std::string &, unsigned int, double);
  template void MicropolarProblem<3>::output_results(const std::string &, unsigned int, double);
  template void
  MicropolarProblem<2>::write_profile(const std::string &, unsigned int, double) const;
  template void
  MicropolarProblem<3>::write_profile(const std::string &, unsigned int, double) const;
  template SolutionErrors MicropolarProblem<2>::compute_errors() const;
  template SolutionErrors MicropolarProblem<3>::compute_errors() const;
  template double         MicropolarProblem<2>::kinetic_energy() const;
  template double         MicropolarProblem<3>::kinetic_energy() const;
  template double         MicropolarProblem<2>::spin_norm() const;
  template double         MicropolarProblem<3>::spin_norm() const;
} // namespace micropolar
