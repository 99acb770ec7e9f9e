#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>

#include <micropolar/continuum/expression_field.h>
#include <micropolar/continuum/kinematics.h>
#include <micropolar/continuum/problem.h>

#include "quadrature_fields.h"

#include <limits>

namespace micropolar
{
  template <int dim>
  FlowMeasures MicropolarProblem<dim>::compute_flow_measures(const double                 time,
                                                             const double                 dt,
                                                             const std::array<double, 3> &bdf)
  {
    // the quadrature of the assembly, so that the power balance holds to
    // the tolerance of the solver
    const QGauss<dim>  quadrature(fe->degree + 1);
    FEValues<dim>      fe_values(*fe,
                            quadrature,
                            update_values | update_gradients | update_quadrature_points |
                              update_JxW_values);
    const unsigned int n_q = quadrature.size();

    const bool   transient   = prm.time_scheme != TimeScheme::steady && dt > 0;
    const bool   micropolar  = n_spin > 0;
    const double a           = prm.grain_radius;
    double       min_density = std::numeric_limits<double>::max(), max_density = 0.;

    if (exact_solution)
      exact_solution->set_time(time);
    body_force->set_time(time);
    if (hydrostatic_force)
      hydrostatic_force->set_time(time);

    internal::QuadratureFields<dim> fields(n_q);
    const auto &[v, v_old, v_older, grad_v, p, eps, div_v, w, w_old, w_older, grad_w] = fields;
    std::vector<Vector<double>> load_values(n_q, Vector<double>(fe->n_components()));
    std::vector<Vector<double>> hydrostatic_values(n_q, Vector<double>(fe->n_components()));

    // [slab velocity integral, slab volume, external, inertial, dissipation, plastic, pressure]
    // [..., mass]
    // [..., mass, volume, pressure, shear stress T_xy, shear rate d v_x/dy]
    // [..., eps error^2, exact eps^2] against fluctuation energy/exact value
    std::vector<double>                  sums(14, 0.);
    std::unique_ptr<FunctionParser<dim>> exact_energy;
    if (layout.has(FieldKind::fluctuation_energy))
      exact_energy = make_expression_field<dim>(prm.exact_energy, 1, prm.function_constants);
    if (exact_energy)
      exact_energy->set_time(time);
    double       explicit_step  = std::numeric_limits<double>::max();
    double       advective_step = std::numeric_limits<double>::max();
    double       max_normal = 0., max_speed = 0.;
    const double velocity_degree = fe->base_element(0).degree;
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        fe_values.reinit(cell);
        const double h = cell->minimum_vertex_distance() / velocity_degree;
        fields.reinit(fe_values, solution, old_solution, older_solution, layout, transient);
        if (!exact_solution)
          body_force->vector_value_list(fe_values.get_quadrature_points(), load_values);
        if (hydrostatic_force)
          hydrostatic_force->vector_value_list(fe_values.get_quadrature_points(),
                                               hydrostatic_values);

        for (unsigned int q = 0; q < n_q; ++q)
          {
            const double      JxW = fe_values.JxW(q);
            const Point<dim> &x   = fe_values.quadrature_point(q);

            Tensor<1, dim> b;
            Tensor<1, 3>   l;
            internal::loads_at(exact_solution.get(), x, load_values[q], layout, b, l);
            // the hydrostatic load per unit fluid mass
            const Tensor<1, dim> b_h = hydrostatic_force
                                         ? internal::force_of(hydrostatic_values[q], layout)
                                         : Tensor<1, dim>();

            RateMeasures state = rate_measures(embed_velocity_gradient(grad_v[q]), w[q], grad_w[q]);
            if (!micropolar)
              state.relative_spin = Tensor<1, 3>();
            LawState law_state;
            law_state.omega_hat_squared =
              omega_hat_squared(a, state, micropolar ? prm.rotational_coupling : 0.);
            const double pressure        = internal::pressure_of_unknown(layout, p[q]);
            law_state.pressure           = pressure;
            law_state.grain_radius       = a;
            law_state.fluctuation_energy = eps[q];
            const double rho             = internal::density_at(prm, law_state);
            const double spin_inertia    = 0.4 * a * a * rho;
            law_state.density            = rho;
            const double chi             = prm.law->evaluate(law_state).chi;
            min_density                  = std::min(min_density, rho);
            max_density                  = std::max(max_density, rho);
            sums[7] += rho * JxW;
            sums[8] += JxW;
            sums[9] += pressure * JxW;
            sums[10] +=
              chi *
              (0.3 * state.deviatoric_strain_rate[0][1] -
               0.5 * (micropolar ? prm.rotational_coupling : 0.) * state.relative_spin[2]) *
              JxW;
            sums[11] += grad_v[q][0][1] * JxW;
            if (exact_energy)
              {
                const double exact = exact_energy->value(x);
                sums[12] += (eps[q] - exact) * (eps[q] - exact) * JxW;
                sums[13] += exact * exact * JxW;
              }
            if (chi > 0)
              explicit_step = std::min(
                explicit_step,
                std::min(rho * h * h / (2. * chi),
                         micropolar ? spin_inertia / chi : std::numeric_limits<double>::max()));

            const double speed = v[q].norm();
            max_normal         = std::max(max_normal, std::abs(v[q][1]));
            max_speed          = std::max(max_speed, speed);
            if (speed > 0.)
              advective_step = std::min(advective_step, h / speed);
            sums[2] += (rho * (b * v[q] + l * w[q]) - prm.hydrostatic_density * b_h * v[q]) * JxW;
            if (transient)
              {
                const Tensor<1, dim> dv =
                  (bdf[0] * v[q] + bdf[1] * v_old[q] + bdf[2] * v_older[q]) / dt;
                const Tensor<1, 3> dw =
                  (bdf[0] * w[q] + bdf[1] * w_old[q] + bdf[2] * w_older[q]) / dt;
                sums[3] += (rho * dv * v[q] + spin_inertia * dw * w[q]) * JxW;
              }
            if (prm.convective_inertia)
              sums[3] += (rho * (grad_v[q] * v[q]) * v[q] +
                          spin_inertia * (grad_w[q] * internal::embed(v[q])) * w[q]) *
                         JxW;
            sums[4] += chi * law_state.omega_hat_squared * JxW;
            sums[5] += prm.law->plastic_dissipation(law_state) * JxW;
            sums[6] += pressure * div_v[q] * JxW;
            if (prm.slab_measures && x[1] > prm.slab_level)
              {
                sums[0] += v[q][0] * JxW;
                sums[1] += JxW;
              }
          }
      }
    Utilities::MPI::sum(sums, mpi_communicator, sums);
    FlowMeasures m;
    m.slab_mean_velocity  = sums[1] > 0 ? sums[0] / sums[1] : 0.;
    m.external_power      = sums[2];
    m.inertial_power      = sums[3];
    m.dissipation         = sums[4];
    m.plastic_dissipation = sums[5];
    m.pressure_power      = sums[6];
    m.explicit_time_step  = Utilities::MPI::min(explicit_step, mpi_communicator);
    m.advective_time_step = Utilities::MPI::min(advective_step, mpi_communicator);
    m.max_normal_velocity = Utilities::MPI::max(max_normal, mpi_communicator);
    m.max_velocity        = Utilities::MPI::max(max_speed, mpi_communicator);
    m.mass                = sums[7];
    m.mean_pressure       = sums[9] / sums[8];
    m.mean_density        = sums[7] / sums[8];
    m.mean_shear_stress   = sums[10] / sums[8];
    m.mean_shear_rate     = sums[11] / sums[8];
    m.min_density         = Utilities::MPI::min(min_density, mpi_communicator);
    m.max_density         = Utilities::MPI::max(max_density, mpi_communicator);
    if (exact_energy)
      m.fluctuation_energy_error = std::sqrt(sums[12] / std::max(sums[13], 1e-300));
    return m;
  }

  template FlowMeasures
  MicropolarProblem<2>::compute_flow_measures(double, double, const std::array<double, 3> &);
  template FlowMeasures
  MicropolarProblem<3>::compute_flow_measures(double, double, const std::array<double, 3> &);
} // namespace micropolar
