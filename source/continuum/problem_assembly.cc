#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <micropolar/continuum/kinematics.h>
#include <micropolar/continuum/problem.h>

#include "quadrature_fields.h"

#include <sstream>

namespace micropolar
{

  using internal::embed;

  template <int dim>
  void MicropolarProblem<dim>::assemble(const TrilinosWrappers::MPI::BlockVector &iterate,
                                        const bool                                with_matrix,
                                        const double                              time,
                                        const double                              dt,
                                        const std::array<double, 3>              &bdf)
  {
    TimerOutput::Scope scope(timer, "assembly");
    const bool         direct = prm.linear_solver == LinearSolverType::direct;
    if (with_matrix)
      {
        if (direct)
          monolithic_matrix = 0.;
        else
          {
            block_matrix         = 0.;
            pressure_mass_matrix = 0.;
          }
      }
    system_rhs = 0.;
    non_finite_location.clear();

    const QGauss<dim>  quadrature(fe->degree + 1);
    FEValues<dim>      fe_values(*fe,
                            quadrature,
                            update_values | update_gradients | update_quadrature_points |
                              update_JxW_values);
    const unsigned int dofs_per_cell = fe->n_dofs_per_cell();
    const unsigned int n_q           = quadrature.size();

    FullMatrix<double>                   cell_matrix(dofs_per_cell, dofs_per_cell);
    FullMatrix<double>                   cell_mass(dofs_per_cell, dofs_per_cell);
    Vector<double>                       cell_rhs(dofs_per_cell);
    std::vector<types::global_dof_index> dof_indices(dofs_per_cell);


    const bool   transient    = prm.time_scheme != TimeScheme::steady;
    const bool   newton       = prm.nonlinear_method == NonlinearMethod::newton;
    const bool   convective   = prm.convective_inertia;
    const bool   micropolar   = n_spin > 0;
    const double a            = prm.grain_radius;
    const double coupling     = prm.rotational_coupling;
    const double rho          = prm.density;
    const double spin_inertia = 0.4 * a * a * rho;
    const double inv_dt       = transient ? 1. / dt : 0.;
    // Schur complement B A^-1 B^T on gradient fields: the deviatoric
    // operator -div(3/10 chi E) maps grad phi to -chi/5 grad lap phi
    const double viscosity_factor = 0.2;

    if (exact_solution)
      exact_solution->set_time(time);
    body_force->set_time(time);

    // current iterate and history at the quadrature points
    internal::QuadratureFields<dim> fields(n_q);
    const auto &[v, v_old, v_older, grad_v, p, div_v, w, w_old, w_older, grad_w] = fields;
    std::vector<Vector<double>> load_values(n_q, Vector<double>(fe->n_components()));

    // shape function data at one quadrature point
    std::vector<DissipationFeatures> features(dofs_per_cell);
    std::vector<double>              value_shape(dofs_per_cell), advective(dofs_per_cell),
      q_shape(dofs_per_cell), div_phi(dofs_per_cell), form_with_state(dofs_per_cell);
    std::vector<unsigned int> component(dofs_per_cell), spin_row(dofs_per_cell, 0);
    for (unsigned int i = 0; i < dofs_per_cell; ++i)
      {
        component[i] = fe->system_to_component_index(i).first;
        if (component[i] >= dim && component[i] < dim + n_spin)
          spin_row[i] = dim == 2 ? 2 : component[i] - dim; // row of the 3D spin
      }

    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        fe_values.reinit(cell);
        cell_matrix = 0.;
        cell_mass   = 0.;
        cell_rhs    = 0.;

        fields.reinit(fe_values,
                      iterate,
                      old_solution,
                      older_solution,
                      pressure_component,
                      transient,
                      micropolar);
        if (!exact_solution)
          body_force->vector_value_list(fe_values.get_quadrature_points(), load_values);

        for (unsigned int q = 0; q < n_q; ++q)
          {
            const double      JxW = fe_values.JxW(q);
            const Point<dim> &x   = fe_values.quadrature_point(q);

            RateMeasures state = rate_measures(embed_velocity_gradient(grad_v[q]), w[q], grad_w[q]);
            if (!micropolar)
              state.relative_spin = Tensor<1, 3>();
            const double omega_hat_sq = omega_hat_squared(a, state, coupling);
            LawState     law_state;
            law_state.omega_hat_squared = omega_hat_sq;
            law_state.pressure          = p[q];
            const LawResponse law       = prm.law->evaluate(law_state);

            Tensor<1, dim> b;
            Tensor<1, 3>   l;
            internal::loads_at(exact_solution.get(), x, load_values[q], n_spin, b, l);

            // inertia: rho (dv/dt + (grad v) v - b), spin inertia likewise
            Tensor<1, dim> momentum = -rho * b;
            Tensor<1, 3>   angular  = -rho * l;
            if (transient)
              {
                momentum +=
                  rho * inv_dt * (bdf[0] * v[q] + bdf[1] * v_old[q] + bdf[2] * v_older[q]);
                angular +=
                  spin_inertia * inv_dt * (bdf[0] * w[q] + bdf[1] * w_old[q] + bdf[2] * w_older[q]);
              }
            if (convective)
              {
                momentum += rho * (grad_v[q] * v[q]);
                angular += spin_inertia * (grad_w[q] * embed(v[q]));
              }

            const DissipationFeatures state_features = dissipation_features(a, state, coupling);
            const bool                chi_varies =
              newton && (law.d_chi_d_omega_hat_squared != 0. || law.d_chi_d_pressure != 0.);

            // shape function data: each shape function has one non-zero
            // component; its dissipation features live in a known range
            for (unsigned int i = 0; i < dofs_per_cell; ++i)
              {
                const unsigned int   c  = component[i];
                const double         N  = fe_values.shape_value(i, q);
                const Tensor<1, dim> dN = fe_values.shape_grad(i, q);
                value_shape[i]          = N;
                advective[i]            = dN * v[q];
                div_phi[i]              = 0.;
                q_shape[i]              = 0.;
                form_with_state[i]      = 0.;
                if (c == pressure_component)
                  {
                    q_shape[i] = N;
                    continue;
                  }
                Tensor<2, 3> grad_field;
                Tensor<1, 3> field;
                if (c < dim)
                  {
                    for (unsigned int d = 0; d < dim; ++d)
                      grad_field[c][d] = dN[d];
                    div_phi[i] = dN[c];
                    const RateMeasures m =
                      rate_measures(grad_field, Tensor<1, 3>(), Tensor<2, 3>());
                    features[i] = dissipation_features(a, m, micropolar ? coupling : 0.);
                  }
                else
                  {
                    const unsigned int s = spin_row[i];
                    field[s]             = N;
                    for (unsigned int d = 0; d < dim; ++d)
                      grad_field[s][d] = dN[d];
                    const RateMeasures m = rate_measures(Tensor<2, 3>(), field, grad_field);
                    features[i]          = dissipation_features(a, m, coupling);
                  }
                const unsigned int first = c < dim ? 0 : 6, last = c < dim ? 9 : 21;
                double             form = 0.;
                for (unsigned int k = first; k < last; ++k)
                  form += state_features[k] * features[i][k];
                if (c >= dim)
                  form -= state_features[21] * features[i][21];
                form_with_state[i] = form;
              }

            for (unsigned int i = 0; i < dofs_per_cell; ++i)
              {
                const unsigned int c = component[i];
                double             test_load;
                if (c < dim)
                  test_load = momentum[c] * value_shape[i];
                else if (c < dim + n_spin)
                  test_load = angular[spin_row[i]] * value_shape[i];
                else
                  test_load = 0.;
                const double residual = test_load + law.chi * form_with_state[i] -
                                        p[q] * div_phi[i] - q_shape[i] * div_v[q];
                cell_rhs(i) -= residual * JxW;
              }
            if (!with_matrix)
              continue;

            const double mass_factor      = transient ? rho * inv_dt * bdf[0] : 0.;
            const double spin_mass_factor = transient ? spin_inertia * inv_dt * bdf[0] : 0.;
            for (unsigned int i = 0; i < dofs_per_cell; ++i)
              {
                const unsigned int ci = component[i];
                if (ci == pressure_component)
                  {
                    for (unsigned int j = 0; j < dofs_per_cell; ++j)
                      {
                        if (component[j] < dim)
                          cell_matrix(i, j) -= q_shape[i] * div_phi[j] * JxW;
                        else if (component[j] == pressure_component && !direct)
                          cell_mass(i, j) +=
                            q_shape[i] * q_shape[j] / (viscosity_factor * law.chi) * JxW;
                      }
                    continue;
                  }
                const bool   i_velocity = ci < dim;
                const double Ni         = value_shape[i];
                for (unsigned int j = 0; j < dofs_per_cell; ++j)
                  {
                    const unsigned int cj = component[j];
                    if (cj == pressure_component)
                      {
                        double value = -q_shape[j] * div_phi[i];
                        if (chi_varies)
                          value += law.d_chi_d_pressure * q_shape[j] * form_with_state[i];
                        cell_matrix(i, j) += value * JxW;
                        continue;
                      }
                    const bool j_velocity = cj < dim;
                    // dissipation of the pair over the entries both can have
                    double form = 0.;
                    if (i_velocity && j_velocity)
                      {
                        const unsigned int last = micropolar ? 9 : 6;
                        for (unsigned int k = 0; k < last; ++k)
                          form += features[j][k] * features[i][k];
                      }
                    else if (i_velocity || j_velocity)
                      {
                        for (unsigned int k = 6; k < 9; ++k)
                          form += features[j][k] * features[i][k];
                      }
                    else
                      {
                        for (unsigned int k = 6; k < 21; ++k)
                          form += features[j][k] * features[i][k];
                        form -= features[j][21] * features[i][21];
                      }
                    double value = law.chi * form;
                    if (chi_varies)
                      value += 2. * law.d_chi_d_omega_hat_squared * form_with_state[j] *
                               form_with_state[i];
                    if (i_velocity)
                      {
                        if (ci == cj)
                          value += (mass_factor * value_shape[j] +
                                    (convective ? rho * advective[j] : 0.)) *
                                   Ni;
                        if (convective && newton && j_velocity)
                          value += rho * grad_v[q][ci][cj] * value_shape[j] * Ni;
                      }
                    else
                      {
                        if (ci == cj)
                          value += (spin_mass_factor * value_shape[j] +
                                    (convective ? spin_inertia * advective[j] : 0.)) *
                                   Ni;
                        if (convective && newton && j_velocity)
                          value += spin_inertia * grad_w[q][spin_row[i]][cj] * value_shape[j] * Ni;
                      }
                    cell_matrix(i, j) += value * JxW;
                  }
              }
          }

        if (!std::isfinite(cell_rhs.l2_norm()) && non_finite_location.empty())
          {
            std::ostringstream where;
            where << "cell centred at (" << cell->center() << ")";
            non_finite_location = where.str();
          }
        cell->get_dof_indices(dof_indices);
        zero_constraints.distribute_local_to_global(cell_rhs, dof_indices, system_rhs);
        if (with_matrix)
          {
            if (direct)
              zero_constraints.distribute_local_to_global(
                cell_matrix, dof_indices, monolithic_matrix);
            else
              {
                zero_constraints.distribute_local_to_global(cell_matrix, dof_indices, block_matrix);
                zero_constraints.distribute_local_to_global(
                  cell_mass, dof_indices, pressure_mass_matrix);
              }
          }
      }

    system_rhs.compress(VectorOperation::add);
    if (with_matrix)
      {
        if (direct)
          monolithic_matrix.compress(VectorOperation::add);
        else
          {
            block_matrix.compress(VectorOperation::add);
            pressure_mass_matrix.compress(VectorOperation::add);
          }
      }
  }

  template void MicropolarProblem<2>::assemble(const TrilinosWrappers::MPI::BlockVector &,
                                               bool,
                                               double,
                                               double,
                                               const std::array<double, 3> &);
  template void MicropolarProblem<3>::assemble(const TrilinosWrappers::MPI::BlockVector &,
                                               bool,
                                               double,
                                               double,
                                               const std::array<double, 3> &);
} // namespace micropolar
