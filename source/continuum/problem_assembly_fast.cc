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
// which conserves the mass int rho exactly for q = 1.
//
// Every term of the residual is a flux at the quadrature point times the
// value or the gradient of the test function, and the fluxes depend on the
// point's state only: the values and gradients of the fields (the point
// state U, 15 numbers in 2D and 32 in 3D). The Newton tangent is therefore
// the point Jacobian dF/dU, taken by forward automatic differentiation
// (Sacado, with U as the independent variables), contracted with the shape
// functions: K_ij = sum_q JxW S_i^T (dF/dU) S_j. The law's response enters
// through its value and partial derivatives, so the derivatives are the
// law's own; differentiating at the point instead of the cell makes the
// cost of the tangent grow as n^2 instead of n^3 in the n unknowns of a
// cell.
#include <deal.II/base/function_parser.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/differentiation/ad.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <micropolar/continuum/expression_field.h>
#include <micropolar/continuum/kinematics.h>
#include <micropolar/continuum/problem.h>

#include "quadrature_fields.h"

#include <sstream>

namespace micropolar
{
  namespace
  {
    /**
     * Where each field's value and gradient sit in the point state U: one
     * block of 1 + dim entries (value, then the gradient) per velocity
     * component, per spin row (the z row only in 2D), for ln p and for
     * ln eps.
     */
    template <int dim>
    struct PointLayout
    {
      static constexpr unsigned int width       = 1 + dim;
      static constexpr unsigned int n_spin_rows = dim == 2 ? 1 : 3;
      static constexpr unsigned int pressure    = dim + n_spin_rows;
      static constexpr unsigned int energy      = pressure + 1;
      static constexpr unsigned int n_blocks    = energy + 1;
      static constexpr unsigned int size        = n_blocks * width;
      /// the spin row of the 3D form of block b
      static constexpr unsigned int spin_row(const unsigned int b)
      {
        return dim == 2 ? 2 : b - dim;
      }
    };

    template <int dim>
    using PointNumber = Sacado::Fad::SFad<double, PointLayout<dim>::size>;

    inline double value_of(const double x)
    {
      return x;
    }
    template <int n>
    inline double value_of(const Sacado::Fad::SFad<double, n> &x)
    {
      return x.val();
    }

    /**
     * The dissipation features as a linear map of the point state: the
     * nonzero entries (column of U, weight) of each feature k, built once
     * from dissipation_features() of unit velocity gradients, spins and
     * spin gradients.
     */
    template <int dim>
    struct FeatureMap
    {
      std::array<std::vector<std::pair<unsigned int, double>>, 22> entries;

      FeatureMap(const double a, const double coupling, const bool micropolar)
      {
        using L = PointLayout<dim>;
        for (unsigned int b = 0; b < L::pressure; ++b)
          {
            if (b >= dim && !micropolar)
              continue;
            for (unsigned int k = 0; k < L::width; ++k)
              {
                Tensor<2, 3> velocity_gradient, spin_gradient;
                Tensor<1, 3> spin;
                if (b < dim)
                  {
                    if (k == 0)
                      continue; // the velocity itself does no work
                    velocity_gradient[b][k - 1] = 1.;
                  }
                else if (k == 0)
                  spin[L::spin_row(b)] = 1.;
                else
                  spin_gradient[L::spin_row(b)][k - 1] = 1.;
                const DissipationFeatures f = dissipation_features(
                  a, rate_measures(velocity_gradient, spin, spin_gradient), coupling);
                for (unsigned int i = 0; i < f.size(); ++i)
                  if (f[i] != 0.)
                    entries[i].emplace_back(b * L::width + k, f[i]);
              }
          }
      }
    };

    /// The fields and the law's response at one quadrature point.
    template <int dim, typename Number>
    struct FastPoint
    {
      Tensor<1, dim, Number> v;
      Tensor<2, dim, Number> grad_v;
      Tensor<1, 3, Number>   w;
      Tensor<2, 3, Number>   grad_w;
      Number                 p   = 0.;
      Number                 eps = 0.; ///< fluctuation energy (from its unknown ln eps)
      Tensor<1, dim, Number> grad_log_eps;
      std::array<Number, 22> features{};
      Number                 omega_hat_squared = 0.;
      Number                 density           = 0.;
      Number                 chi               = 0.;
    };

    /**
     * The state at a point from the point state U: fields, the dissipation
     * features, omega_hat^2, the density of the law at the pressure and
     * chi, each carried with its derivatives when Number is an AD type: a
     * response r(x) of the law with partials r_k enters as
     * r + sum_k r_k (x_k - value(x_k)).
     */
    template <int dim, typename Number>
    FastPoint<dim, Number> fast_point(const std::array<Number, PointLayout<dim>::size> &U,
                                      const FeatureMap<dim>                            &map,
                                      const ConstitutiveLaw                            &law,
                                      const double                                      a,
                                      bool                                             &admissible)
    {
      using L = PointLayout<dim>;
      FastPoint<dim, Number> s;
      for (unsigned int d = 0; d < dim; ++d)
        {
          s.v[d] = U[d * L::width];
          for (unsigned int e = 0; e < dim; ++e)
            s.grad_v[d][e] = U[d * L::width + 1 + e];
        }
      for (unsigned int b = dim; b < L::pressure; ++b)
        {
          s.w[L::spin_row(b)] = U[b * L::width];
          for (unsigned int e = 0; e < dim; ++e)
            s.grad_w[L::spin_row(b)][e] = U[b * L::width + 1 + e];
        }
      for (unsigned int e = 0; e < dim; ++e)
        s.grad_log_eps[e] = U[L::energy * L::width + 1 + e];
      for (unsigned int k = 0; k < 22; ++k)
        for (const auto &[column, weight] : map.entries[k])
          s.features[k] += weight * U[column];

      using std::exp;
      s.p = exp(U[L::pressure * L::width]);
      if (law.has_fluctuation_energy())
        s.eps = exp(U[L::energy * L::width]);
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

    /// What the fluxes at a point need besides the states.
    struct FluxConstants
    {
      std::array<double, 3> bdf{};
      double                inv_dt             = 0.;
      double                spin_inertia       = 0.; ///< 2/5 a^2, per unit mass
      bool                  convective         = false;
      bool                  micropolar         = false;
      bool                  with_energy        = false;
      double                conductivity       = 0.;
      double                relaxation         = 0.;
      double                equilibrium_factor = 0.; ///< eps_eq / omega_hat^2
    };

    /**
     * The fluxes F conjugate to the point state: the residual of a shape
     * function whose point state is S is sum_m F_m S_m.
     *  - velocity value: rho (Dv/Dt - b); velocity gradient: chi times the
     *    dissipation form's derivative minus p I;
     *  - spin value: 2/5 a^2 rho Dw/Dt - rho l plus its dissipation part;
     *    spin gradient: the couple stress (the dissipation part);
     *  - ln p value: d rho/dt; ln p gradient: -rho v (the mass flux);
     *  - ln eps value: rho D eps/Dt + p div v + rho lambda (eps - eps_eq);
     *    ln eps gradient: the conductive flux kappa grad eps.
     */
    template <int dim, typename Number>
    std::array<Number, PointLayout<dim>::size> point_fluxes(const FastPoint<dim, Number> &s,
                                                            const FastPoint<dim, double> &s1,
                                                            const FastPoint<dim, double> &s2,
                                                            const Tensor<1, dim>         &b,
                                                            const Tensor<1, 3>           &l,
                                                            const FeatureMap<dim>        &map,
                                                            const FluxConstants          &k)
    {
      using L = PointLayout<dim>;
      std::array<Number, L::size> F;
      for (auto &f : F)
        f = 0.;
      // chi times the derivative of omega_hat^2 / 2 by each entry of U
      for (unsigned int i = 0; i < 22; ++i)
        {
          const Number chi_f = (i == 21 ? -1. : 1.) * s.chi * s.features[i];
          for (const auto &[column, weight] : map.entries[i])
            F[column] += weight * chi_f;
        }
      for (unsigned int d = 0; d < dim; ++d)
        {
          Number momentum =
            (k.bdf[0] * s.v[d] + k.bdf[1] * s1.v[d] + k.bdf[2] * s2.v[d]) * k.inv_dt - b[d];
          if (k.convective)
            for (unsigned int e = 0; e < dim; ++e)
              momentum += s.grad_v[d][e] * s.v[e];
          F[d * L::width] += s.density * momentum;
          F[d * L::width + 1 + d] -= s.p;
        }
      if (k.micropolar)
        for (unsigned int block = dim; block < L::pressure; ++block)
          {
            const unsigned int r       = L::spin_row(block);
            Number             angular = k.spin_inertia *
                               (k.bdf[0] * s.w[r] + k.bdf[1] * s1.w[r] + k.bdf[2] * s2.w[r]) *
                               k.inv_dt -
                             l[r];
            if (k.convective)
              for (unsigned int e = 0; e < dim; ++e)
                angular += k.spin_inertia * s.grad_w[r][e] * s.v[e];
            F[block * L::width] += s.density * angular;
          }
      F[L::pressure * L::width] =
        (k.bdf[0] * s.density + k.bdf[1] * s1.density + k.bdf[2] * s2.density) * k.inv_dt;
      for (unsigned int e = 0; e < dim; ++e)
        F[L::pressure * L::width + 1 + e] = -s.density * s.v[e];
      if (k.with_energy)
        {
          Number divergence = 0., advection = 0.;
          for (unsigned int e = 0; e < dim; ++e)
            {
              divergence += s.grad_v[e][e];
              advection += s.v[e] * s.grad_log_eps[e];
            }
          F[L::energy * L::width] =
            s.density * ((k.bdf[0] * s.eps + k.bdf[1] * s1.eps + k.bdf[2] * s2.eps) * k.inv_dt +
                         s.eps * advection +
                         k.relaxation * (s.eps - k.equilibrium_factor * s.omega_hat_squared)) +
            s.p * divergence;
          for (unsigned int e = 0; e < dim; ++e)
            F[L::energy * L::width + 1 + e] = k.conductivity * s.eps * s.grad_log_eps[e];
        }
      return F;
    }

    /// The point state of a shape function: its block and its value and gradient.
    template <int dim>
    struct ShapeAtPoint
    {
      unsigned int                                block = 0;
      std::array<double, PointLayout<dim>::width> state{};
    };
  } // namespace

  template <int dim>
  void MicropolarProblem<dim>::assemble_fast(const TrilinosWrappers::MPI::BlockVector &iterate,
                                             const bool                                with_matrix,
                                             const double                              time,
                                             const double                              dt,
                                             const std::array<double, 3>              &bdf)
  {
    TimerOutput::Scope scope(timer, "assembly");
    using L           = PointLayout<dim>;
    const bool direct = prm.linear_solver == LinearSolverType::direct;
    if (with_matrix)
      {
        if (direct)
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
    const unsigned int n               = fe->n_dofs_per_cell();
    const unsigned int n_q             = quadrature.size();
    const bool         micropolar      = n_spin > 0;
    const double       a               = prm.grain_radius;
    const double       coupling        = micropolar ? prm.rotational_coupling : 0.;
    const unsigned int velocity        = layout.first_component(FieldKind::velocity);
    const double       velocity_degree = layout.field(FieldKind::velocity).degree;

    FluxConstants k;
    k.bdf          = bdf;
    k.inv_dt       = 1. / dt;
    k.spin_inertia = 0.4 * a * a;
    k.convective   = prm.convective_inertia;
    k.micropolar   = micropolar;
    k.with_energy  = layout.has(FieldKind::fluctuation_energy);
    k.conductivity = prm.conductivity;
    k.relaxation   = prm.relaxation_rate;
    // eps_eq = T_e a^2 omega_hat^2 / 5 is linear in omega_hat^2
    if (k.with_energy)
      {
        LawState unit;
        unit.omega_hat_squared = 1.;
        unit.grain_radius      = a;
        k.equilibrium_factor   = prm.law->equilibrium_fluctuation_energy(unit);
      }
    const FeatureMap<dim> map(a, coupling, micropolar);

    // fluctuation energy/inflow: the conducted flux q = kappa d eps/dn into
    // the material on its walls, the boundary term -int q psi of the
    // energy balance (q is given, so it adds nothing to the tangent)
    const QGauss<dim - 1> face_quadrature(fe->degree + 1);
    FEFaceValues<dim>     face_values(
      *fe, face_quadrature, update_values | update_quadrature_points | update_JxW_values);
    std::map<types::boundary_id, std::unique_ptr<FunctionParser<dim>>> inflow;
    if (k.with_energy)
      for (const auto &[id, expression] : prm.energy_fluxes)
        if (auto q = make_expression_field<dim>(expression, 1, prm.function_constants))
          {
            q->set_time(time);
            inflow[id] = std::move(q);
          }

    body_force->set_time(time);
    std::vector<Vector<double>> load_values(n_q, Vector<double>(fe->n_components()));

    // the block of every shape function in the point state (a velocity's
    // block is its component, the row of a wall force), and which shape
    // functions are those of ln p and of ln eps
    std::vector<ShapeAtPoint<dim>> shapes(n);
    std::vector<unsigned int>      pressure_shapes, energy_shapes;
    for (unsigned int i = 0; i < n; ++i)
      {
        const unsigned int c = fe->system_to_component_index(i).first;
        const FieldKind    f = layout.kind_of_component(c);
        shapes[i].block      = f == FieldKind::velocity   ? c - velocity
                               : f == FieldKind::spin     ? dim + (c - spin_component)
                               : f == FieldKind::pressure ? L::pressure
                                                          : L::energy;
        if (f == FieldKind::pressure)
          pressure_shapes.push_back(i);
        else if (f == FieldKind::fluctuation_energy)
          energy_shapes.push_back(i);
      }

    std::vector<types::global_dof_index> dofs(n);
    Vector<double>                       local(n), local_old(n), local_older(n), cell_rhs(n);
    std::map<types::boundary_id, Tensor<1, dim>> forces;
    for (const auto &[id, wall_dofs] : wall_velocity_dofs)
      forces[id] = Tensor<1, dim>();
    FullMatrix<double> cell_matrix(n, n), cell_mass(n, n);
    // the point Jacobian and its product with one shape function
    std::vector<std::array<double, L::size>> jacobian(L::size);
    std::array<double, L::size>              column;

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
        const double cell_size = cell->minimum_vertex_distance() / velocity_degree;
        cell_rhs               = 0.;
        cell_matrix            = 0.;
        cell_mass              = 0.;
        bool admissible        = true;

        for (unsigned int q = 0; q < n_q; ++q)
          {
            const double                JxW = fe_values.JxW(q);
            std::array<double, L::size> U{}, U_old{}, U_older{};
            for (unsigned int j = 0; j < n; ++j)
              {
                ShapeAtPoint<dim> &shape = shapes[j];
                shape.state[0]           = fe_values.shape_value(j, q);
                const Tensor<1, dim> dN  = fe_values.shape_grad(j, q);
                for (unsigned int e = 0; e < dim; ++e)
                  shape.state[1 + e] = dN[e];
                const unsigned int first = shape.block * L::width;
                for (unsigned int m = 0; m < L::width; ++m)
                  {
                    U[first + m] += local[j] * shape.state[m];
                    U_old[first + m] += local_old[j] * shape.state[m];
                    U_older[first + m] += local_older[j] * shape.state[m];
                  }
              }
            std::array<PointNumber<dim>, L::size> U_ad;
            for (unsigned int m = 0; m < L::size; ++m)
              U_ad[m] = PointNumber<dim>(L::size, m, U[m]);
            const auto s  = fast_point<dim>(U_ad, map, *prm.law, a, admissible);
            const auto s1 = fast_point<dim>(U_old, map, *prm.law, a, admissible);
            const auto s2 = fast_point<dim>(U_older, map, *prm.law, a, admissible);

            Tensor<1, dim> b;
            Tensor<1, 3>   l;
            internal::loads_at<dim, ExactSolution<dim>>(
              nullptr, fe_values.quadrature_point(q), load_values[q], layout, b, l);
            const auto F = point_fluxes<dim>(s, s1, s2, b, l, map, k);

            for (unsigned int i = 0; i < n; ++i)
              {
                const unsigned int first = shapes[i].block * L::width;
                double             value = 0.;
                for (unsigned int m = 0; m < L::width; ++m)
                  value += F[first + m].val() * shapes[i].state[m];
                cell_rhs(i) += value * JxW;
              }
            if (!with_matrix)
              continue;
            for (unsigned int m = 0; m < L::size; ++m)
              for (unsigned int c = 0; c < L::size; ++c)
                jacobian[m][c] = F[m].fastAccessDx(c);
            for (unsigned int j = 0; j < n; ++j)
              {
                const unsigned int first = shapes[j].block * L::width;
                for (unsigned int m = 0; m < L::size; ++m)
                  {
                    double sum = 0.;
                    for (unsigned int c = 0; c < L::width; ++c)
                      sum += jacobian[m][first + c] * shapes[j].state[c];
                    column[m] = sum * JxW;
                  }
                for (unsigned int i = 0; i < n; ++i)
                  {
                    const unsigned int row_first = shapes[i].block * L::width;
                    double             value     = 0.;
                    for (unsigned int c = 0; c < L::width; ++c)
                      value += shapes[i].state[c] * column[row_first + c];
                    cell_matrix(i, j) += value;
                  }
              }
            if (!direct)
              {
                // the Schur complement of the pressure, C - B' A^-1 B^T: its
                // own block C (assembled below: the storage c0/dt d rho/d ln p
                // and the advection of the density) plus rho p / eta times
                // the mass matrix, eta the slow regime's Schur viscosity
                const double viscosity = internal::schur_viscosity(
                  s.chi.val(), s.density.val() * bdf[0] * k.inv_dt, cell_size);
                const double weight = s.density.val() * s.p.val() / viscosity * JxW;
                for (const unsigned int i : pressure_shapes)
                  for (const unsigned int j : pressure_shapes)
                    cell_mass(i, j) += weight * shapes[i].state[0] * shapes[j].state[0];
              }
          }
        if (!inflow.empty() && cell->at_boundary())
          for (const auto &face : cell->face_iterators())
            {
              if (!face->at_boundary() || inflow.count(face->boundary_id()) == 0)
                continue;
              face_values.reinit(cell, face);
              const FunctionParser<dim> &q = *inflow[face->boundary_id()];
              for (unsigned int p = 0; p < face_quadrature.size(); ++p)
                {
                  const double flux = q.value(face_values.quadrature_point(p));
                  for (const unsigned int i : energy_shapes)
                    cell_rhs(i) -= flux * face_values.shape_value(i, p) * face_values.JxW(p);
                }
            }
        if (!admissible && non_finite_location.empty())
          {
            std::ostringstream where;
            where << "cell centred at (" << cell->center()
                  << "): a pressure below zero or a density at or beyond close packing";
            non_finite_location = where.str();
          }
        if (with_matrix && !direct)
          for (const unsigned int i : pressure_shapes)
            for (const unsigned int j : pressure_shapes)
              cell_mass(i, j) += cell_matrix(i, j);
        // the reaction on the walls: the residual of a constrained velocity
        // unknown is what the wall's traction must balance, and the wall's
        // shape functions sum to one on it, so the sum of these residuals
        // over the wall is the force the material exerts on it
        if (cell->at_boundary())
          for (auto &[id, wall_dofs] : wall_velocity_dofs)
            for (unsigned int i = 0; i < n; ++i)
              if (shapes[i].block < dim && wall_dofs.is_element(dofs[i]))
                forces[id][shapes[i].block] += cell_rhs[i];
        cell_rhs *= -1.;
        if (!admissible)
          cell_rhs = std::numeric_limits<double>::quiet_NaN();
        zero_constraints.distribute_local_to_global(cell_rhs, dofs, system_rhs);
        if (with_matrix)
          {
            if (direct)
              zero_constraints.distribute_local_to_global(cell_matrix, dofs, monolithic_matrix);
            else
              {
                zero_constraints.distribute_local_to_global(cell_matrix, dofs, block_matrix);
                zero_constraints.distribute_local_to_global(cell_mass, dofs, preconditioner_matrix);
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
            preconditioner_matrix.compress(VectorOperation::add);
          }
      }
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
    // omega_hat^2 of the initial flow at each owned pressure support point,
    // averaged over the cells that share it (its gradient jumps between
    // cells): every such cell is owned or a ghost of the dof's owner, so
    // the initial state does not depend on the partition into ranks
    std::map<types::global_dof_index, std::pair<Point<dim>, std::pair<double, unsigned int>>>
      omega_at_dof;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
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
              auto              &entry = omega_at_dof[dofs[i]];
              entry.first              = fe_values.quadrature_point(q);
              entry.second.first +=
                omega_hat_squared(prm.grain_radius, m, n_spin > 0 ? prm.rotational_coupling : 0.);
              entry.second.second += 1;
            }
        }
    for (const auto &[dof, entry] : omega_at_dof)
      {
        const Point<dim> &x = entry.first;
        LawState          state;
        state.omega_hat_squared = entry.second.first / entry.second.second;
        state.density           = initial_density.value(x);
        state.grain_radius      = prm.grain_radius;
        if (with_energy)
          state.fluctuation_energy = initial_energy.value(x);
        const double p = prm.law->evaluate(state).pressure;
        AssertThrow(p > 0. && std::isfinite(p),
                    ExcMessage("the initial density " + density +
                               " gives no positive "
                               "pressure at a point: initial state/density must be > 0 and "
                               "below close packing everywhere (a near-empty region "
                               "has a small positive density)"));
        owned(dof) = std::log(p);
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
