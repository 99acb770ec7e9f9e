#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <micropolar/continuum/kinematics.h>
#include <micropolar/continuum/problem.h>

#include "quadrature_fields.h"

#include <limits>
#include <sstream>
#include <stdexcept>

namespace micropolar
{
  using internal::embed;

  namespace
  {
    /// The role of a shape function in the incompressible equations.
    enum class Role
    {
      velocity,
      spin,
      pressure
    };

    /// The role of each field the incompressible assembly has terms for;
    /// any other field is an error (no field is assembled as another).
    template <int dim>
    Role role_of(const FieldLayout<dim> &layout, const unsigned int component)
    {
      const FieldKind kind = layout.kind_of_component(component);
      switch (kind)
        {
          case FieldKind::velocity:
            return Role::velocity;
          case FieldKind::spin:
            return Role::spin;
          case FieldKind::pressure:
            return Role::pressure;
          default:
            throw std::logic_error("the incompressible micropolar assembly has no term for the "
                                   "field " +
                                   field_name(kind));
        }
    }

    /**
     * What the weak form needs at one quadrature point from the current
     * iterate: the law's response, the dissipation features of the state,
     * and the loads of the momentum and angular-momentum balances (inertia
     * and body loads, everything but the stresses).
     */
    template <int dim>
    struct PointState
    {
      LawResponse         law;
      DissipationFeatures features;
      Tensor<1, dim>      momentum; ///< rho (dv/dt + (grad v) v - b)
      Tensor<1, 3>        angular;  ///< 2/5 a^2 rho (dw/dt + (grad w) v) - rho l
      bool                chi_varies = false;
      /// the bulk density at the point (the law's, if it is dilatant) and
      /// the spin inertia 2/5 a^2 rho
      double rho = 0., spin_inertia = 0.;
      /// a dilatant law in a Newton step: the loads above over rho enter
      /// the tangent with the derivatives of rho
      bool           density_varies = false;
      Tensor<1, dim> momentum_per_density;
      Tensor<1, 3>   angular_per_density;
    };

    /// The per-shape-function data at one quadrature point.
    struct ShapeData
    {
      std::vector<DissipationFeatures> features;
      std::vector<double> value, advective, pressure_value, divergence, form_with_state;
      explicit ShapeData(const unsigned int n)
          : features(n)
          , value(n)
          , advective(n)
          , pressure_value(n)
          , divergence(n)
          , form_with_state(n)
      {
      }
    };

    /// The constants of the weak form of one assembly.
    struct FormConstants
    {
      bool   transient, newton, convective, micropolar, direct;
      double a, coupling, rho, spin_inertia, inv_dt;
    };

    /**
     * The pointwise kernel: the state of the iterate at quadrature point q,
     * its law response and the inertial and body loads.
     */
    template <int dim>
    PointState<dim> point_state(const FormConstants                   &k,
                                const ConstitutiveLaw                 &law,
                                const internal::QuadratureFields<dim> &f,
                                const unsigned int                     q,
                                const std::array<double, 3>           &bdf,
                                const Tensor<1, dim>                  &b,
                                const Tensor<1, 3>                    &l,
                                const bool                             newton)
    {
      PointState<dim> s;
      RateMeasures state = rate_measures(embed_velocity_gradient(f.grad_v[q]), f.w[q], f.grad_w[q]);
      if (!k.micropolar)
        state.relative_spin = Tensor<1, 3>();
      LawState law_state;
      law_state.omega_hat_squared = omega_hat_squared(k.a, state, k.coupling);
      law_state.pressure          = f.p[q];
      law_state.density           = k.rho;
      law_state.grain_radius      = k.a;
      s.law                       = law.evaluate(law_state);
      const bool dilatant         = law.is_dilatant();
      s.rho                       = dilatant ? s.law.density : k.rho;
      s.spin_inertia              = 0.4 * k.a * k.a * s.rho;

      // the loads per unit density: inertia minus the body force (and couple)
      Tensor<1, dim> momentum = -b;
      Tensor<1, 3>   angular  = -l;
      if (k.transient)
        {
          momentum += k.inv_dt * (bdf[0] * f.v[q] + bdf[1] * f.v_old[q] + bdf[2] * f.v_older[q]);
          angular += 0.4 * k.a * k.a * k.inv_dt *
                     (bdf[0] * f.w[q] + bdf[1] * f.w_old[q] + bdf[2] * f.w_older[q]);
        }
      if (k.convective)
        {
          momentum += f.grad_v[q] * f.v[q];
          angular += 0.4 * k.a * k.a * (f.grad_w[q] * embed(f.v[q]));
        }
      s.momentum = s.rho * momentum;
      s.angular  = s.rho * angular;
      s.density_varies =
        newton && dilatant &&
        (s.law.d_density_d_omega_hat_squared != 0. || s.law.d_density_d_pressure != 0.);
      s.momentum_per_density = momentum;
      s.angular_per_density  = angular;
      s.features             = dissipation_features(k.a, state, k.coupling);
      s.chi_varies =
        newton && (s.law.d_chi_d_omega_hat_squared != 0. || s.law.d_chi_d_pressure != 0.);
      return s;
    }

    /**
     * The shape functions at q: values, divergences, their dissipation
     * features (each has one non-zero component, so its features live in a
     * known range) and their dissipation form with the state.
     */
    template <int dim>
    void shape_data(const FormConstants             &k,
                    const FEValues<dim>             &fe_values,
                    const unsigned int               q,
                    const std::vector<Role>         &role,
                    const std::vector<unsigned int> &row,
                    const Tensor<1, dim>            &velocity,
                    const DissipationFeatures       &state_features,
                    ShapeData                       &d)
    {
      for (unsigned int i = 0; i < role.size(); ++i)
        {
          const double         N  = fe_values.shape_value(i, q);
          const Tensor<1, dim> dN = fe_values.shape_grad(i, q);
          d.value[i]              = N;
          d.advective[i]          = dN * velocity;
          d.divergence[i]         = 0.;
          d.pressure_value[i]     = 0.;
          d.form_with_state[i]    = 0.;
          if (role[i] == Role::pressure)
            {
              d.pressure_value[i] = N;
              continue;
            }
          Tensor<2, 3> grad_field;
          Tensor<1, 3> field;
          if (role[i] == Role::velocity)
            {
              for (unsigned int e = 0; e < dim; ++e)
                grad_field[row[i]][e] = dN[e];
              d.divergence[i]      = dN[row[i]];
              const RateMeasures m = rate_measures(grad_field, Tensor<1, 3>(), Tensor<2, 3>());
              d.features[i]        = dissipation_features(k.a, m, k.micropolar ? k.coupling : 0.);
            }
          else
            {
              field[row[i]] = N;
              for (unsigned int e = 0; e < dim; ++e)
                grad_field[row[i]][e] = dN[e];
              const RateMeasures m = rate_measures(Tensor<2, 3>(), field, grad_field);
              d.features[i]        = dissipation_features(k.a, m, k.coupling);
            }
          const bool         v     = role[i] == Role::velocity;
          const unsigned int first = v ? 0 : 6, last = v ? 9 : 21;
          double             form = 0.;
          for (unsigned int e = first; e < last; ++e)
            form += state_features[e] * d.features[i][e];
          if (!v)
            form -= state_features[21] * d.features[i][21];
          d.form_with_state[i] = form;
        }
    }

    /// The residual of the weak form tested with every shape function,
    /// added (negated, as the right-hand side) to @p cell_rhs.
    template <int dim>
    void add_residual(const PointState<dim>           &s,
                      const ShapeData                 &d,
                      const std::vector<Role>         &role,
                      const std::vector<unsigned int> &row,
                      const double                     pressure,
                      const double                     divergence,
                      const double                     JxW,
                      Vector<double>                  &cell_rhs)
    {
      for (unsigned int i = 0; i < role.size(); ++i)
        {
          double test_load = 0.;
          if (role[i] == Role::velocity)
            test_load = s.momentum[row[i]] * d.value[i];
          else if (role[i] == Role::spin)
            test_load = s.angular[row[i]] * d.value[i];
          const double residual = test_load + s.law.chi * d.form_with_state[i] -
                                  pressure * d.divergence[i] - d.pressure_value[i] * divergence;
          cell_rhs(i) -= residual * JxW;
        }
    }

    /**
     * The Newton tangent (or the Picard matrix) of the residual, and the
     * pressure mass matrix of the Schur approximation weighted by
     * 1 / @p schur_viscosity.
     */
    template <int dim>
    void add_tangent(const FormConstants             &k,
                     const PointState<dim>           &s,
                     const ShapeData                 &d,
                     const std::vector<Role>         &role,
                     const std::vector<unsigned int> &row,
                     const Tensor<2, dim>            &grad_v,
                     const Tensor<2, 3>              &grad_w,
                     const std::array<double, 3>     &bdf,
                     const double                     schur_viscosity,
                     const double                     JxW,
                     FullMatrix<double>              &cell_matrix,
                     FullMatrix<double>              &cell_mass)
    {
      const unsigned int n                = role.size();
      const double       mass_factor      = k.transient ? s.rho * k.inv_dt * bdf[0] : 0.;
      const double       spin_mass_factor = k.transient ? s.spin_inertia * k.inv_dt * bdf[0] : 0.;
      for (unsigned int i = 0; i < n; ++i)
        {
          if (role[i] == Role::pressure)
            {
              for (unsigned int j = 0; j < n; ++j)
                {
                  if (role[j] == Role::velocity)
                    cell_matrix(i, j) -= d.pressure_value[i] * d.divergence[j] * JxW;
                  else if (role[j] == Role::pressure && !k.direct)
                    cell_mass(i, j) +=
                      d.pressure_value[i] * d.pressure_value[j] / schur_viscosity * JxW;
                }
              continue;
            }
          const bool   i_velocity = role[i] == Role::velocity;
          const double Ni         = d.value[i];
          // a dilatant law: the load of row i per unit density, times the
          // derivative of rho in the direction of shape function j
          const double load_per_density =
            s.density_varies
              ? (i_velocity ? s.momentum_per_density[row[i]] : s.angular_per_density[row[i]]) * Ni
              : 0.;
          for (unsigned int j = 0; j < n; ++j)
            {
              if (role[j] == Role::pressure)
                {
                  double value = -d.pressure_value[j] * d.divergence[i];
                  if (s.chi_varies)
                    value += s.law.d_chi_d_pressure * d.pressure_value[j] * d.form_with_state[i];
                  if (s.density_varies)
                    value += load_per_density * s.law.d_density_d_pressure * d.pressure_value[j];
                  cell_matrix(i, j) += value * JxW;
                  continue;
                }
              const bool j_velocity = role[j] == Role::velocity;
              // dissipation of the pair over the entries both can have
              double form = 0.;
              if (i_velocity && j_velocity)
                {
                  const unsigned int last = k.micropolar ? 9 : 6;
                  for (unsigned int e = 0; e < last; ++e)
                    form += d.features[j][e] * d.features[i][e];
                }
              else if (i_velocity || j_velocity)
                {
                  for (unsigned int e = 6; e < 9; ++e)
                    form += d.features[j][e] * d.features[i][e];
                }
              else
                {
                  for (unsigned int e = 6; e < 21; ++e)
                    form += d.features[j][e] * d.features[i][e];
                  form -= d.features[j][21] * d.features[i][21];
                }
              double value = s.law.chi * form;
              if (s.chi_varies)
                value += 2. * s.law.d_chi_d_omega_hat_squared * d.form_with_state[j] *
                         d.form_with_state[i];
              if (s.density_varies)
                value += load_per_density * 2. * s.law.d_density_d_omega_hat_squared *
                         d.form_with_state[j];
              const bool same = role[i] == role[j] && row[i] == row[j];
              if (i_velocity)
                {
                  if (same)
                    value +=
                      (mass_factor * d.value[j] + (k.convective ? s.rho * d.advective[j] : 0.)) *
                      Ni;
                  if (k.convective && k.newton && j_velocity)
                    value += s.rho * grad_v[row[i]][row[j]] * d.value[j] * Ni;
                }
              else
                {
                  if (same)
                    value += (spin_mass_factor * d.value[j] +
                              (k.convective ? s.spin_inertia * d.advective[j] : 0.)) *
                             Ni;
                  if (k.convective && k.newton && j_velocity)
                    value += s.spin_inertia * grad_w[row[i]][row[j]] * d.value[j] * Ni;
                }
              cell_matrix(i, j) += value * JxW;
            }
        }
    }
  } // namespace

  template <int dim>
  void MicropolarProblem<dim>::assemble(const TrilinosWrappers::MPI::BlockVector &iterate,
                                        const bool                                with_matrix,
                                        const double                              time,
                                        const double                              dt,
                                        const std::array<double, 3>              &bdf)
  {
    if (prm.equations == Equations::fast_flow)
      return assemble_fast(iterate, with_matrix, time, dt, bdf);
    TimerOutput::Scope scope(timer, "assembly");
    FormConstants      k;
    k.direct = prm.linear_solver == LinearSolverType::direct;
    if (with_matrix)
      {
        if (k.direct)
          monolithic_matrix = 0.;
        else
          {
            block_matrix          = 0.;
            preconditioner_matrix = 0.;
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

    k.transient    = prm.time_scheme != TimeScheme::steady;
    k.newton       = prm.nonlinear_method == NonlinearMethod::newton;
    k.convective   = prm.convective_inertia;
    k.micropolar   = n_spin > 0;
    k.a            = prm.grain_radius;
    k.coupling     = prm.rotational_coupling;
    k.rho          = prm.density;
    k.spin_inertia = 0.4 * k.a * k.a * k.rho;
    k.inv_dt       = k.transient ? 1. / dt : 0.;
    // the weight of the pressure mass matrix in the Schur approximation is
    // the inverse of internal::schur_viscosity
    const double velocity_degree = layout.field(FieldKind::velocity).degree;

    if (exact_solution)
      exact_solution->set_time(time);
    body_force->set_time(time);
    if (hydrostatic_force)
      hydrostatic_force->set_time(time);

    // current iterate and history at the quadrature points
    internal::QuadratureFields<dim> fields(n_q);
    std::vector<Vector<double>>     load_values(n_q, Vector<double>(fe->n_components()));
    std::vector<Vector<double>>     hydrostatic_values(n_q, Vector<double>(fe->n_components()));

    // the role of every shape function and its row in the 3D form of its
    // field (the 2D spin is the z row)
    std::vector<Role>         role(dofs_per_cell);
    std::vector<unsigned int> row(dofs_per_cell, 0);
    for (unsigned int i = 0; i < dofs_per_cell; ++i)
      {
        const unsigned int c = fe->system_to_component_index(i).first;
        role[i]              = role_of(layout, c);
        if (role[i] == Role::velocity)
          row[i] = c - layout.first_component(FieldKind::velocity);
        else if (role[i] == Role::spin)
          row[i] = dim == 2 ? 2 : c - spin_component;
      }
    ShapeData shapes(dofs_per_cell);

    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        fe_values.reinit(cell);
        const double cell_size    = cell->minimum_vertex_distance() / velocity_degree;
        const double inertia_rate = k.transient ? k.rho * bdf[0] * k.inv_dt : 0.;
        cell_matrix               = 0.;
        cell_mass                 = 0.;
        cell_rhs                  = 0.;

        fields.reinit(fe_values, iterate, old_solution, older_solution, layout, k.transient);
        if (!exact_solution)
          body_force->vector_value_list(fe_values.get_quadrature_points(), load_values);
        if (hydrostatic_force)
          hydrostatic_force->vector_value_list(fe_values.get_quadrature_points(),
                                               hydrostatic_values);

        for (unsigned int q = 0; q < n_q; ++q)
          {
            const double   JxW = fe_values.JxW(q);
            Tensor<1, dim> b;
            Tensor<1, 3>   l;
            internal::loads_at(
              exact_solution.get(), fe_values.quadrature_point(q), load_values[q], layout, b, l);
            PointState<dim> s = point_state(k, *prm.law, fields, q, bdf, b, l, k.newton);
            if (hydrostatic_force)
              // the load rho b - rho_f b_h: the fluid's hydrostatic part out
              // of the residual (it does not depend on the unknowns)
              s.momentum +=
                prm.hydrostatic_density * internal::force_of(hydrostatic_values[q], layout);
            shape_data(k, fe_values, q, role, row, fields.v[q], s.features, shapes);
            add_residual(s, shapes, role, row, fields.p[q], fields.div_v[q], JxW, cell_rhs);
            if (with_matrix)
              add_tangent(k,
                          s,
                          shapes,
                          role,
                          row,
                          fields.grad_v[q],
                          fields.grad_w[q],
                          bdf,
                          internal::schur_viscosity(s.law.chi, inertia_rate, cell_size),
                          JxW,
                          cell_matrix,
                          cell_mass);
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
            if (k.direct)
              zero_constraints.distribute_local_to_global(
                cell_matrix, dof_indices, monolithic_matrix);
            else
              {
                zero_constraints.distribute_local_to_global(cell_matrix, dof_indices, block_matrix);
                zero_constraints.distribute_local_to_global(
                  cell_mass, dof_indices, preconditioner_matrix);
              }
          }
      }

    system_rhs.compress(VectorOperation::add);
    if (with_matrix)
      {
        if (k.direct)
          monolithic_matrix.compress(VectorOperation::add);
        else
          {
            block_matrix.compress(VectorOperation::add);
            preconditioner_matrix.compress(VectorOperation::add);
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
