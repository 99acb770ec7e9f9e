// The errors of a fast-regime solution against the exact fast states of
// model.md: the steady fast chute (4.6) and the thermally dilated layer
// under a lid (4.4). The exact state is built from the law's constants,
// the slope and magnitude of the scene's body force and the scene's mass
// per unit base area, so that a solution is compared with the state of
// its own mass: nothing of the exact state is typed into the file.
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>

#include <micropolar/continuum/fast_flow_solutions.h>
#include <micropolar/continuum/kinematics.h>
#include <micropolar/continuum/laws/collisional_law.h>
#include <micropolar/continuum/problem.h>

#include "quadrature_fields.h"

#include <cmath>
#include <limits>

namespace micropolar
{
  template <int dim>
  FastStateErrors MicropolarProblem<dim>::compute_fast_state_errors(const double initial_mass) const
  {
    FastStateErrors result;
    const auto     *law = dynamic_cast<const CollisionalLaw *>(prm.law.get());
    AssertThrow(law != nullptr,
                ExcMessage("verification/fast state needs material/law = collisional"));
    const CollisionalLaw::Constants &constants = law->law_constants();

    // the extent of the domain in y and its volume
    double low = std::numeric_limits<double>::max(), high = -low, volume = 0.;
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          volume += cell->measure();
          for (const unsigned int v : cell->vertex_indices())
            {
              low  = std::min(low, cell->vertex(v)[1]);
              high = std::max(high, cell->vertex(v)[1]);
            }
        }
    low                        = Utilities::MPI::min(low, mpi_communicator);
    high                       = Utilities::MPI::max(high, mpi_communicator);
    volume                     = Utilities::MPI::sum(volume, mpi_communicator);
    const double mass_per_area = initial_mass / (volume / (high - low));

    // gravity and slope from the body force, b = g (sin theta, -cos theta)
    Point<dim> centre;
    centre[1] = 0.5 * (low + high);
    Vector<double> load(fe->n_components());
    body_force->set_time(current_time);
    body_force->vector_value(centre, load);
    const unsigned int velocity = layout.first_component(FieldKind::velocity);
    const double       along = load[velocity], normal = -load[velocity + 1];
    const double       gravity = std::hypot(along, normal), slope = std::atan2(along, normal);
    AssertThrow(normal > 0.,
                ExcMessage("verification/fast state: the body force must point down the y axis "
                           "(b_y < 0) for a layer on a base at the bottom of the domain"));

    const QGauss<dim>               quadrature(fe->degree + 1);
    FEValues<dim>                   fe_values(*fe,
                            quadrature,
                            update_values | update_gradients | update_quadrature_points |
                              update_JxW_values);
    const unsigned int              n_q = quadrature.size();
    internal::QuadratureFields<dim> fields(n_q);
    const double                    band_from = std::max(prm.fast_state_from, low),
                 band_to                      = std::min(prm.fast_state_to, high);

    // the mean shear rate d v_x/dy: the imposed one of the dilated layer
    // (the chute's is its own and needs no mean)
    double shear_rate_sum = 0.;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned() && prm.fast_state == FastStateKind::dilated_layer)
        {
          fe_values.reinit(cell);
          fields.reinit(fe_values, solution, old_solution, older_solution, layout, false);
          for (unsigned int q = 0; q < n_q; ++q)
            shear_rate_sum += fields.grad_v[q][0][1] * fe_values.JxW(q);
        }
    const double shear_rate = Utilities::MPI::sum(shear_rate_sum, mpi_communicator) / volume;

    std::unique_ptr<FastChute>    chute;
    std::unique_ptr<DilatedLayer> layer;
    double                        hydrostatic_scale = 0.; // p = hydrostatic_scale * s in the layer
    if (prm.fast_state == FastStateKind::chute)
      {
        chute = std::make_unique<FastChute>(
          FastChute::of_law(constants, prm.grain_radius, slope, gravity, mass_per_area));
        result.exact_density = chute->density();
        result.exact_depth   = chute->depth();
      }
    else
      {
        const double h0    = mass_per_area / constants.close_packing;
        const double alpha = DilatedLayer::alpha(
          constants.partition_constant, prm.grain_radius, shear_rate, gravity, h0, slope);
        layer = std::make_unique<DilatedLayer>(alpha, constants.close_packing, h0, high - low);
        result.exact_density = layer->density(0.);
        result.exact_depth   = h0;
        hydrostatic_scale    = constants.close_packing * alpha * h0 * gravity * std::cos(slope);
      }

    // relative L2 errors over the band
    // [rho error^2, rho^2, p error^2, p^2, rate error^2, rate^2, eps error^2, eps^2]
    std::vector<double> sums(8, 0.);
    const bool          with_fluctuation_energy = law->has_fluctuation_energy();
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          fields.reinit(fe_values, solution, old_solution, older_solution, layout, false);
          for (unsigned int q = 0; q < n_q; ++q)
            {
              const double y = fe_values.quadrature_point(q)[1];
              if (y < band_from || y > band_to)
                continue;
              const double depth = y - low;
              LawState     state;
              state.omega_hat_squared = omega_hat_squared(
                prm.grain_radius,
                rate_measures(
                  embed_velocity_gradient(fields.grad_v[q]), fields.w[q], fields.grad_w[q]),
                n_spin > 0 ? prm.rotational_coupling : 0.);
              state.pressure           = internal::pressure_of_unknown(layout, fields.p[q]);
              state.grain_radius       = prm.grain_radius;
              state.fluctuation_energy = fields.eps[q];
              const double rho         = internal::density_at(prm, state);
              double       exact_rho, exact_p, exact_rate;
              if (chute)
                {
                  exact_rho  = chute->density();
                  exact_p    = chute->pressure(depth);
                  exact_rate = chute->shear_rate(depth);
                }
              else
                {
                  exact_rho = layer->density(depth);
                  exact_p   = hydrostatic_scale * exact_rho / (constants.close_packing - exact_rho);
                  exact_rate = shear_rate;
                }
              const double JxW  = fe_values.JxW(q);
              const double rate = fields.grad_v[q][0][1];
              sums[0] += (rho - exact_rho) * (rho - exact_rho) * JxW;
              sums[1] += exact_rho * exact_rho * JxW;
              sums[2] += (state.pressure - exact_p) * (state.pressure - exact_p) * JxW;
              sums[3] += exact_p * exact_p * JxW;
              sums[4] += (rate - exact_rate) * (rate - exact_rate) * JxW;
              sums[5] += exact_rate * exact_rate * JxW;
              if (with_fluctuation_energy)
                {
                  // eps_eq = T_e a^2 omega_hat^2 / 5 with omega_hat^2 = 3/20 gamma_dot^2 (R = 0)
                  const double exact_eps = 3. / 100. * constants.partition_constant *
                                           prm.grain_radius * prm.grain_radius * exact_rate *
                                           exact_rate;
                  sums[6] += (fields.eps[q] - exact_eps) * (fields.eps[q] - exact_eps) * JxW;
                  sums[7] += exact_eps * exact_eps * JxW;
                }
            }
        }
    Utilities::MPI::sum(sums, mpi_communicator, sums);

    // the mean pressure on the lid (the top of the domain)
    const QGauss<dim - 1> face_quadrature(fe->degree + 1);
    FEFaceValues<dim>     face_values(*fe, face_quadrature, update_values | update_JxW_values);
    const FEValuesExtractors::Scalar pressure(pressure_component);
    std::vector<double>              face_pressure(face_quadrature.size());
    std::vector<double>              lid(2, 0.);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary() &&
              std::abs(cell->face(f)->center()[1] - high) < 1e-10 * (high - low))
            {
              face_values.reinit(cell, f);
              face_values[pressure].get_function_values(solution, face_pressure);
              for (unsigned int q = 0; q < face_quadrature.size(); ++q)
                {
                  lid[0] +=
                    internal::pressure_of_unknown(layout, face_pressure[q]) * face_values.JxW(q);
                  lid[1] += face_values.JxW(q);
                }
            }
    Utilities::MPI::sum(lid, mpi_communicator, lid);

    result.measured         = true;
    result.density_error    = std::sqrt(sums[0] / sums[1]);
    result.pressure_error   = std::sqrt(sums[2] / sums[3]);
    result.shear_rate_error = std::sqrt(sums[4] / sums[5]);
    if (with_fluctuation_energy)
      result.fluctuation_energy_error = std::sqrt(sums[6] / sums[7]);
    result.lid_pressure = lid[1] > 0. ? lid[0] / lid[1] : 0.;
    result.band_from    = band_from;
    result.band_to      = band_to;
    return result;
  }

  template FastStateErrors MicropolarProblem<2>::compute_fast_state_errors(double) const;
  template FastStateErrors MicropolarProblem<3>::compute_fast_state_errors(double) const;
} // namespace micropolar
