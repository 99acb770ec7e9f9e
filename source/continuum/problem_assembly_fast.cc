// The assembly of the fast regime (scene/equations = fast): the balances
// of model.md section 2 with a density that varies. The unknowns are the
// velocity, the spin and the logarithm of the pressure (p > 0 by
// construction, and an exponentially thinning layer is linear in ln p);
// the density follows from the
// pressure by the law's equation of state (model.md 4.7), so that
// 0 <= rho < rho0 holds wherever p >= 0, and the mass balance
//   d rho/dt + div(rho v) = 0
// is the equation of the pressure, tested in its conservative form
//   int q (c0 rho + c1 rho_n + c2 rho_n-1)/dt - int rho v . grad q = 0
// (the boundary flux vanishes on walls with v.n = 0 and periodic faces),
// which conserves the mass int rho exactly for q = 1. The Newton tangent
// is the derivative of the cell residual by forward automatic
// differentiation (Sacado through deal.II); the law's response enters
// through its value and partial derivatives, so the derivatives are the
// law's own.
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/differentiation/ad.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <micropolar/continuum/kinematics.h>
#include <micropolar/continuum/problem.h>

#include "quadrature_fields.h"

#include <sstream>

namespace micropolar
{
  namespace
  {
    using ADHelper =
      Differentiation::AD::ResidualLinearization<Differentiation::AD::NumberTypes::sacado_dfad,
                                                 double>;
    using ADNumber = typename ADHelper::ad_type;

    inline double value_of(const double x)
    {
      return x;
    }
    inline double value_of(const ADNumber &x)
    {
      return x.val();
    }

    /// The fields at one quadrature point from the cell's dof values
    /// (Number: double for the history, ADNumber for the iterate).
    template <int dim, typename Number>
    struct FastPoint
    {
      Tensor<1, dim, Number> v;
      Tensor<2, dim, Number> grad_v;
      Tensor<1, 3, Number>   w;
      Tensor<2, 3, Number>   grad_w;
      Number                 log_p   = 0.; ///< the unknown: ln p
      Number                 p       = 0.;
      Number                 log_eps = 0.; ///< the unknown of the fluctuation energy: ln eps
      Number                 eps     = 0.;
      Tensor<1, dim, Number> grad_log_eps;
      std::array<Number, 22> features{};
      Number                 omega_hat_squared = 0.;
      Number                 density           = 0.;
      Number                 chi               = 0.;
    };

    /// What each shape function is at one quadrature point.
    struct ShapeAtPoint
    {
      int                 role = 0; // 0 velocity, 1 spin, 2 pressure, 3 fluctuation energy
      unsigned int        row  = 0; // its row in the 3D form of its field
      DissipationFeatures features{};
    };

    /**
     * The state at a point from the local dof values @p u: fields, the
     * dissipation features (linear in the fields), omega_hat^2, the density
     * of the law at the pressure and chi, each carried with its derivatives
     * when Number is an AD type: a response r(x) of the law with partials
     * r_k enters as r + sum_k r_k (x_k - value(x_k)).
     */
    template <int dim, typename Number>
    FastPoint<dim, Number> fast_point(const FEValues<dim>             &fe_values,
                                      const unsigned int               q,
                                      const std::vector<ShapeAtPoint> &shapes,
                                      const std::vector<Number>       &u,
                                      const ConstitutiveLaw           &law,
                                      const double                     a,
                                      bool                            &admissible)
    {
      FastPoint<dim, Number> s;
      for (unsigned int j = 0; j < u.size(); ++j)
        {
          const ShapeAtPoint  &shape = shapes[j];
          const double         N     = fe_values.shape_value(j, q);
          const Tensor<1, dim> dN    = fe_values.shape_grad(j, q);
          if (shape.role == 2)
            {
              s.log_p += u[j] * N;
              continue;
            }
          if (shape.role == 3)
            {
              s.log_eps += u[j] * N;
              for (unsigned int e = 0; e < dim; ++e)
                s.grad_log_eps[e] += u[j] * dN[e];
              continue;
            }
          for (unsigned int k = shape.role == 0 ? 0 : 6; k < (shape.role == 0 ? 9 : 22); ++k)
            s.features[k] += u[j] * shape.features[k];
          if (shape.role == 0)
            {
              s.v[shape.row] += u[j] * N;
              for (unsigned int e = 0; e < dim; ++e)
                s.grad_v[shape.row][e] += u[j] * dN[e];
            }
          else
            {
              s.w[shape.row] += u[j] * N;
              for (unsigned int e = 0; e < dim; ++e)
                s.grad_w[shape.row][e] += u[j] * dN[e];
            }
        }
      using std::exp;
      s.p = exp(s.log_p);
      if (law.has_fluctuation_energy())
        s.eps = exp(s.log_eps);
      for (unsigned int k = 0; k < 21; ++k)
        s.omega_hat_squared += s.features[k] * s.features[k];
      s.omega_hat_squared -= s.features[21] * s.features[21];

      LawState state;
      state.omega_hat_squared    = value_of(s.omega_hat_squared);
      state.pressure             = value_of(s.p);
      state.grain_radius         = a;
      state.fluctuation_energy   = value_of(s.eps);
      const DensityResponse rho  = law.density_at_pressure(state);
      state.density              = rho.density;
      const LawResponse response = law.evaluate(state);
      admissible = admissible && std::isfinite(rho.density) && std::isfinite(response.chi);
      const Number d_omega    = s.omega_hat_squared - state.omega_hat_squared;
      const Number d_pressure = s.p - state.pressure;
      const Number d_energy   = s.eps - state.fluctuation_energy;
      s.density               = rho.density + rho.d_density_d_pressure * d_pressure +
                  rho.d_density_d_omega_hat_squared * d_omega +
                  rho.d_density_d_fluctuation_energy * d_energy;
      s.chi = response.chi + response.d_chi_d_omega_hat_squared * d_omega +
              response.d_chi_d_pressure * d_pressure +
              response.d_chi_d_density * (s.density - rho.density) +
              response.d_chi_d_fluctuation_energy * d_energy;
      return s;
    }
  } // namespace

  template <int dim>
  void MicropolarProblem<dim>::assemble_fast(const TrilinosWrappers::MPI::BlockVector &iterate,
                                             const bool                                with_matrix,
                                             const double                              time,
                                             const double                              dt,
                                             const std::array<double, 3>              &bdf)
  {
    TimerOutput::Scope scope(timer, "assembly");
    if (with_matrix)
      monolithic_matrix = 0.;
    system_rhs = 0.;
    non_finite_location.clear();

    const QGauss<dim>  quadrature(fe->degree + 1);
    FEValues<dim>      fe_values(*fe,
                            quadrature,
                            update_values | update_gradients | update_quadrature_points |
                              update_JxW_values);
    const unsigned int n            = fe->n_dofs_per_cell();
    const unsigned int n_q          = quadrature.size();
    const bool         micropolar   = n_spin > 0;
    const double       a            = prm.grain_radius;
    const double       coupling     = micropolar ? prm.rotational_coupling : 0.;
    const double       inv_dt       = 1. / dt;
    const double       inertia      = 0.4 * a * a; // spin inertia per unit mass
    const unsigned int velocity     = layout.first_component(FieldKind::velocity);
    const bool         with_energy  = layout.has(FieldKind::fluctuation_energy);
    const double       conductivity = prm.conductivity, relaxation = prm.relaxation_rate;
    // eps_eq = T_e a^2 omega_hat^2 / 5 is linear in omega_hat^2
    double equilibrium_factor = 0.;
    if (with_energy)
      {
        LawState unit;
        unit.omega_hat_squared = 1.;
        unit.grain_radius      = a;
        equilibrium_factor     = prm.law->equilibrium_fluctuation_energy(unit);
      }

    body_force->set_time(time);
    std::vector<Vector<double>> load_values(n_q, Vector<double>(fe->n_components()));

    // the role and row of every shape function (the 2D spin is the z row)
    std::vector<ShapeAtPoint> shape_role(n);
    for (unsigned int i = 0; i < n; ++i)
      {
        const unsigned int c = fe->system_to_component_index(i).first;
        const FieldKind    f = layout.kind_of_component(c);
        shape_role[i].role   = f == FieldKind::velocity   ? 0
                               : f == FieldKind::spin     ? 1
                               : f == FieldKind::pressure ? 2
                                                          : 3;
        shape_role[i].row    = f == FieldKind::velocity ? c - velocity
                               : f == FieldKind::spin   ? (dim == 2 ? 2 : c - spin_component)
                                                        : 0;
      }
    std::vector<std::vector<ShapeAtPoint>> shapes(n_q, shape_role);

    std::vector<types::global_dof_index> dofs(n);
    Vector<double>                       local(n), local_old(n), local_older(n), cell_rhs(n);
    std::map<types::boundary_id, Tensor<1, dim>> forces;
    for (const auto &[id, wall_dofs] : wall_velocity_dofs)
      forces[id] = Tensor<1, dim>();
    FullMatrix<double> cell_matrix(n, n);

    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        fe_values.reinit(cell);
        cell->get_dof_indices(dofs);
        for (unsigned int j = 0; j < n; ++j)
          {
            local[j]       = iterate(dofs[j]);
            local_old[j]   = old_solution(dofs[j]);
            local_older[j] = older_solution(dofs[j]);
          }
        body_force->vector_value_list(fe_values.get_quadrature_points(), load_values);
        // the dissipation features of every shape function at every point
        for (unsigned int q = 0; q < n_q; ++q)
          for (unsigned int i = 0; i < n; ++i)
            {
              ShapeAtPoint &shape = shapes[q][i];
              if (shape.role >= 2)
                continue;
              Tensor<2, 3>         gradient;
              Tensor<1, 3>         value;
              const Tensor<1, dim> dN = fe_values.shape_grad(i, q);
              for (unsigned int e = 0; e < dim; ++e)
                gradient[shape.row][e] = dN[e];
              if (shape.role == 0)
                shape.features =
                  dissipation_features(a, rate_measures(gradient, value, Tensor<2, 3>()), coupling);
              else
                {
                  value[shape.row] = fe_values.shape_value(i, q);
                  shape.features   = dissipation_features(
                    a, rate_measures(Tensor<2, 3>(), value, gradient), coupling);
                }
            }

        ADHelper ad(n, n);
        ad.register_dof_values(std::vector<double>(local.begin(), local.end()));
        const std::vector<ADNumber> &u = ad.get_sensitive_dof_values();
        std::vector<ADNumber>        residual(n, ADNumber(0.));
        const std::vector<double>    u_old(local_old.begin(), local_old.end());
        const std::vector<double>    u_older(local_older.begin(), local_older.end());
        bool                         admissible = true;

        for (unsigned int q = 0; q < n_q; ++q)
          {
            const double JxW = fe_values.JxW(q);
            const auto   s =
              fast_point<dim, ADNumber>(fe_values, q, shapes[q], u, *prm.law, a, admissible);
            const auto s1 =
              fast_point<dim, double>(fe_values, q, shapes[q], u_old, *prm.law, a, admissible);
            const auto s2 =
              fast_point<dim, double>(fe_values, q, shapes[q], u_older, *prm.law, a, admissible);

            Tensor<1, dim> b;
            Tensor<1, 3>   l;
            internal::loads_at<dim, ExactSolution<dim>>(
              nullptr, fe_values.quadrature_point(q), load_values[q], layout, b, l);

            // rho (Dv/Dt - b) and 2/5 a^2 rho Dw/Dt - rho l
            Tensor<1, dim, ADNumber> momentum;
            Tensor<1, 3, ADNumber>   angular;
            for (unsigned int d = 0; d < dim; ++d)
              {
                momentum[d] =
                  (bdf[0] * s.v[d] + bdf[1] * s1.v[d] + bdf[2] * s2.v[d]) * inv_dt - b[d];
                if (prm.convective_inertia)
                  for (unsigned int e = 0; e < dim; ++e)
                    momentum[d] += s.grad_v[d][e] * s.v[e];
                momentum[d] *= s.density;
              }
            if (micropolar)
              for (unsigned int d = 0; d < 3; ++d)
                {
                  angular[d] =
                    inertia * (bdf[0] * s.w[d] + bdf[1] * s1.w[d] + bdf[2] * s2.w[d]) * inv_dt -
                    l[d];
                  if (prm.convective_inertia)
                    for (unsigned int e = 0; e < dim; ++e)
                      angular[d] += inertia * s.grad_w[d][e] * s.v[e];
                  angular[d] *= s.density;
                }
            const ADNumber density_rate =
              (bdf[0] * s.density + bdf[1] * s1.density + bdf[2] * s2.density) * inv_dt;
            // the fluctuation-energy balance (model.md section 3) at this point:
            // rho D eps/Dt + p div v + rho lambda (eps - eps_eq) and the
            // conductive flux kappa grad eps = kappa eps grad ln eps
            ADNumber                 energy_source = 0.;
            Tensor<1, dim, ADNumber> energy_flux;
            if (with_energy)
              {
                ADNumber divergence = 0., advection = 0.;
                for (unsigned int e = 0; e < dim; ++e)
                  {
                    divergence += s.grad_v[e][e];
                    advection += s.v[e] * s.grad_log_eps[e];
                  }
                energy_source =
                  s.density * ((bdf[0] * s.eps + bdf[1] * s1.eps + bdf[2] * s2.eps) * inv_dt +
                               s.eps * advection +
                               relaxation * (s.eps - equilibrium_factor * s.omega_hat_squared)) +
                  s.p * divergence;
                for (unsigned int e = 0; e < dim; ++e)
                  energy_flux[e] = conductivity * s.eps * s.grad_log_eps[e];
              }

            for (unsigned int i = 0; i < n; ++i)
              {
                const ShapeAtPoint  &shape = shapes[q][i];
                const double         N     = fe_values.shape_value(i, q);
                const Tensor<1, dim> dN    = fe_values.shape_grad(i, q);
                if (shape.role == 3)
                  {
                    ADNumber conduction = 0.;
                    for (unsigned int e = 0; e < dim; ++e)
                      conduction += energy_flux[e] * dN[e];
                    residual[i] += (energy_source * N + conduction) * JxW;
                    continue;
                  }
                if (shape.role == 2)
                  {
                    ADNumber flux = 0.;
                    for (unsigned int e = 0; e < dim; ++e)
                      flux += s.v[e] * dN[e];
                    residual[i] += (density_rate * N - s.density * flux) * JxW;
                    continue;
                  }
                // chi times the dissipation form of the state with the shape function
                ADNumber form = 0.;
                for (unsigned int k = shape.role == 0 ? 0 : 6; k < (shape.role == 0 ? 9 : 21); ++k)
                  form += s.features[k] * shape.features[k];
                if (shape.role == 1)
                  form -= s.features[21] * shape.features[21];
                if (shape.role == 0)
                  residual[i] +=
                    (momentum[shape.row] * N + s.chi * form - s.p * dN[shape.row]) * JxW;
                else
                  residual[i] += (angular[shape.row] * N + s.chi * form) * JxW;
              }
          }
        if (!admissible && non_finite_location.empty())
          {
            std::ostringstream where;
            where << "cell centred at (" << cell->center()
                  << "): a pressure below zero or a density at or beyond close packing";
            non_finite_location = where.str();
          }
        ad.register_residual_vector(residual);
        ad.compute_residual(cell_rhs);
        // the reaction on the walls: the residual of a constrained velocity
        // unknown is what the wall's traction must balance, and the wall's
        // shape functions sum to one on it, so the sum of these residuals
        // over the wall is the force the material exerts on it
        if (cell->at_boundary())
          for (auto &[id, wall_dofs] : wall_velocity_dofs)
            for (unsigned int i = 0; i < n; ++i)
              if (shape_role[i].role == 0 && wall_dofs.is_element(dofs[i]))
                forces[id][shape_role[i].row] += cell_rhs[i];
        cell_rhs *= -1.;
        if (!admissible)
          cell_rhs = std::numeric_limits<double>::quiet_NaN();
        zero_constraints.distribute_local_to_global(cell_rhs, dofs, system_rhs);
        if (with_matrix)
          {
            ad.compute_linearization(cell_matrix);
            zero_constraints.distribute_local_to_global(cell_matrix, dofs, monolithic_matrix);
          }
      }
    system_rhs.compress(VectorOperation::add);
    if (with_matrix)
      monolithic_matrix.compress(VectorOperation::add);
    for (auto &[id, force] : forces)
      wall_forces[id] = Utilities::MPI::sum(force, mpi_communicator);
  }

  template <int dim>
  void MicropolarProblem<dim>::set_equation_of_state_pressure(
    TrilinosWrappers::MPI::BlockVector &owned) const
  {
    // p = p(rho0(x), omega_hat^2 of the initial flow) at the pressure's
    // support points: the initial density of the scene as the law's state
    std::ostringstream uniform;
    uniform.precision(17);
    uniform << prm.density;
    const std::string   density = prm.initial_density.empty() ? uniform.str() : prm.initial_density;
    FunctionParser<dim> initial_density(1), initial_energy(1);
    initial_density.initialize(
      FunctionParser<dim>::default_variable_names() + ",t", density, prm.function_constants, true);
    const bool with_energy = layout.has(FieldKind::fluctuation_energy);
    if (with_energy)
      initial_energy.initialize(FunctionParser<dim>::default_variable_names() + ",t",
                                prm.initial_energy,
                                prm.function_constants,
                                true);
    // ln eps at the support points of its element (eps > 0 required)
    if (with_energy)
      {
        const unsigned int energy_component = layout.first_component(FieldKind::fluctuation_energy);
        const Quadrature<dim> energy_support(
          fe->base_element(fe->component_to_base_index(energy_component).first)
            .get_unit_support_points());
        FEValues<dim> energy_values(*fe, energy_support, update_quadrature_points);
        std::vector<types::global_dof_index> dofs(fe->n_dofs_per_cell());
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              energy_values.reinit(cell);
              cell->get_dof_indices(dofs);
              for (unsigned int i = 0; i < dofs.size(); ++i)
                {
                  if (fe->system_to_component_index(i).first != energy_component ||
                      !locally_owned_dofs.is_element(dofs[i]))
                    continue;
                  const double eps = initial_energy.value(
                    energy_values.quadrature_point(fe->system_to_base_index(i).second));
                  AssertThrow(eps > 0. && std::isfinite(eps),
                              ExcMessage("fluctuation energy/initial value " + prm.initial_energy +
                                         " is not > 0 at a point: the fast regime's unknown is "
                                         "ln eps"));
                  owned(dofs[i]) = std::log(eps);
                }
            }
      }
    TrilinosWrappers::MPI::BlockVector relevant(
      owned_partitioning, relevant_partitioning, mpi_communicator);
    relevant = owned;
    const Quadrature<dim> support(
      fe->base_element(fe->component_to_base_index(pressure_component).first)
        .get_unit_support_points());
    FEValues<dim> fe_values(
      *fe, support, update_values | update_gradients | update_quadrature_points);
    const unsigned int                   n = fe->n_dofs_per_cell();
    std::vector<types::global_dof_index> dofs(n);
    std::vector<Vector<double>>          values(support.size(), Vector<double>(fe->n_components()));
    std::vector<std::vector<Tensor<1, dim>>> gradients(
      support.size(), std::vector<Tensor<1, dim>>(fe->n_components()));
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          fe_values.get_function_values(relevant, values);
          fe_values.get_function_gradients(relevant, gradients);
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < n; ++i)
            {
              const auto component = fe->system_to_component_index(i);
              if (component.first != pressure_component || !locally_owned_dofs.is_element(dofs[i]))
                continue;
              const unsigned int q = fe->system_to_base_index(i).second;
              const RateMeasures m = internal::point_rate_measures(layout, values[q], gradients[q]);
              LawState           state;
              state.omega_hat_squared =
                omega_hat_squared(prm.grain_radius, m, n_spin > 0 ? prm.rotational_coupling : 0.);
              state.density      = initial_density.value(fe_values.quadrature_point(q));
              state.grain_radius = prm.grain_radius;
              if (with_energy)
                state.fluctuation_energy = initial_energy.value(fe_values.quadrature_point(q));
              const double p = prm.law->evaluate(state).pressure;
              AssertThrow(p > 0. && std::isfinite(p),
                          ExcMessage("the initial density " + density +
                                     " gives no positive "
                                     "pressure at a point: initial state/density must be > 0 and "
                                     "below close packing everywhere (a near-empty region "
                                     "has a small positive density)"));
              owned(dofs[i]) = std::log(p);
            }
        }
    owned.compress(VectorOperation::insert);
  }

  template void MicropolarProblem<2>::assemble_fast(const TrilinosWrappers::MPI::BlockVector &,
                                                    bool,
                                                    double,
                                                    double,
                                                    const std::array<double, 3> &);
  template void MicropolarProblem<3>::assemble_fast(const TrilinosWrappers::MPI::BlockVector &,
                                                    bool,
                                                    double,
                                                    double,
                                                    const std::array<double, 3> &);
  template void
  MicropolarProblem<2>::set_equation_of_state_pressure(TrilinosWrappers::MPI::BlockVector &) const;
  template void
  MicropolarProblem<3>::set_equation_of_state_pressure(TrilinosWrappers::MPI::BlockVector &) const;
} // namespace micropolar
