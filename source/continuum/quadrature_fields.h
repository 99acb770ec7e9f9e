#pragma once

// Values of the fields at quadrature points in the 3D form the kinematics
// use; shared by the translation units of MicropolarProblem (not installed).

#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/trilinos_parallel_block_vector.h>

#include <micropolar/continuum/fields.h>
#include <micropolar/continuum/kinematics.h>
#include <micropolar/continuum/parameters.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace micropolar
{
  using namespace dealii;

  namespace internal
  {
    /// The spin of a dim-dimensional scene at the quadrature points, in 3D form.
    template <int dim>
    inline void spin_in_3d(const FEValues<dim>                      &fe_values,
                           const TrilinosWrappers::MPI::BlockVector &vector,
                           const unsigned int                        first_spin_component,
                           std::vector<Tensor<1, 3>>                &values,
                           std::vector<Tensor<2, 3>>                *gradients)
    {
      const unsigned int n_q = fe_values.n_quadrature_points;
      values.assign(n_q, Tensor<1, 3>());
      if (gradients)
        gradients->assign(n_q, Tensor<2, 3>());
      if constexpr (dim == 2)
        {
          const FEValuesExtractors::Scalar spin(first_spin_component);
          std::vector<double>              w(n_q);
          fe_values[spin].get_function_values(vector, w);
          for (unsigned int q = 0; q < n_q; ++q)
            values[q][2] = w[q];
          if (gradients)
            {
              std::vector<Tensor<1, 2>> g(n_q);
              fe_values[spin].get_function_gradients(vector, g);
              for (unsigned int q = 0; q < n_q; ++q)
                for (unsigned int d = 0; d < 2; ++d)
                  (*gradients)[q][2][d] = g[q][d];
            }
        }
      else
        {
          const FEValuesExtractors::Vector spin(first_spin_component);
          std::vector<Tensor<1, 3>>        w(n_q);
          fe_values[spin].get_function_values(vector, w);
          for (unsigned int q = 0; q < n_q; ++q)
            values[q] = w[q];
          if (gradients)
            {
              std::vector<Tensor<2, 3>> g(n_q);
              fe_values[spin].get_function_gradients(vector, g);
              for (unsigned int q = 0; q < n_q; ++q)
                (*gradients)[q] = g[q];
            }
        }
    }

    /**
     * The viscosity that scales the pressure Schur complement's mass-matrix
     * approximation, in both regimes: B A^-1 B^T on gradient fields. The
     * deviatoric operator -div(3/10 chi E) maps grad phi to -chi/5 grad lap
     * phi, so S^-1 ~ (chi/5) M_p^-1 where dissipation dominates. Where
     * inertia dominates (chi -> 0, as at p = 0 in the frictional law) A ~
     * rho c0/dt M and S^-1 ~ (rho c0/dt) L_p^-1, which on the scale of the
     * cell h is rho c0 h^2/dt M_p^-1 (Cahouet-Chabard). The sum, finite
     * wherever the step is; @p inertia_rate is rho c0/dt (0 for a steady
     * solve).
     */
    inline double
    schur_viscosity(const double chi, const double inertia_rate, const double cell_size)
    {
      return std::max(0.2 * chi + inertia_rate * cell_size * cell_size,
                      std::numeric_limits<double>::min());
    }

    template <int dim>
    inline Tensor<1, 3> embed(const Tensor<1, dim> &v)
    {
      Tensor<1, 3> e;
      for (unsigned int d = 0; d < dim; ++d)
        e[d] = v[d];
      return e;
    }

    /// The force components of the values of a load expression at a point.
    template <int dim>
    inline Tensor<1, dim> force_of(const Vector<double>   &load_values,
                                   const FieldLayout<dim> &layout)
    {
      Tensor<1, dim>     b;
      const unsigned int v = layout.first_component(FieldKind::velocity);
      for (unsigned int d = 0; d < dim; ++d)
        b[d] = load_values[v + d];
      return b;
    }

    /**
     * The body force b and body couple l (3D form) at a quadrature point:
     * from the exact solution if there is one, else from the values of the
     * load expressions there (force components first, then the couple).
     */
    template <int dim, typename ExactSolutionType>
    inline void loads_at(const ExactSolutionType *exact,
                         const Point<dim>        &x,
                         const Vector<double>    &load_values,
                         const FieldLayout<dim>  &layout,
                         Tensor<1, dim>          &b,
                         Tensor<1, 3>            &l)
    {
      b = Tensor<1, dim>();
      l = Tensor<1, 3>();
      if (exact)
        {
          b = exact->body_force(x);
          l = exact->body_couple(x);
          return;
        }
      b = force_of(load_values, layout);
      if (layout.has(FieldKind::spin))
        {
          const unsigned int w = layout.first_component(FieldKind::spin);
          for (unsigned int s = 0; s < layout.n_components(FieldKind::spin); ++s)
            l[dim == 2 ? 2 : s] = load_values[w + s];
        }
    }

    /**
     * The rate measures at a point from the values and gradients of all the
     * components there (the spin relative to the flow is zero in a scene
     * without spin).
     */
    template <int dim>
    inline RateMeasures point_rate_measures(const FieldLayout<dim>            &layout,
                                            const Vector<double>              &values,
                                            const std::vector<Tensor<1, dim>> &gradients)
    {
      Tensor<2, 3>       L, G;
      Tensor<1, 3>       w;
      const unsigned int v      = layout.first_component(FieldKind::velocity);
      const unsigned int n_spin = layout.n_components(FieldKind::spin);
      for (unsigned int i = 0; i < dim; ++i)
        for (unsigned int j = 0; j < dim; ++j)
          L[i][j] = gradients[v + i][j];
      for (unsigned int s = 0; s < n_spin; ++s)
        {
          const unsigned int row = n_spin == 1 ? 2 : s;
          const unsigned int c   = layout.first_component(FieldKind::spin) + s;
          w[row]                 = values[c];
          for (unsigned int j = 0; j < dim; ++j)
            G[row][j] = gradients[c][j];
        }
      RateMeasures m = rate_measures(L, w, G);
      if (n_spin == 0)
        m.relative_spin = Tensor<1, 3>();
      return m;
    }

    /// The pressure from the unknown of the pressure field: itself, or
    /// exp of it where the unknown is ln p (the fast regime).
    template <int dim>
    inline double pressure_of_unknown(const FieldLayout<dim> &layout, const double unknown)
    {
      return layout.field(FieldKind::pressure).logarithmic ? std::exp(unknown) : unknown;
    }

    /// The fluctuation energy of the fast regime's field at a point from
    /// all component values (exp of its unknown ln eps); 0 without it.
    template <int dim>
    inline double fluctuation_energy_of(const FieldLayout<dim> &layout,
                                        const Vector<double>   &values)
    {
      return layout.has(FieldKind::fluctuation_energy)
               ? std::exp(values[layout.first_component(FieldKind::fluctuation_energy)])
               : 0.;
    }

    /// The density at a state: material/density, or the law's at the
    /// pressure in the fast regime.
    inline double density_at(const Parameters &prm, const LawState &state)
    {
      if (prm.equations == Equations::fast_flow)
        return prm.law->density_at_pressure(state).density;
      return prm.law->is_dilatant() ? prm.law->evaluate(state).density : prm.density;
    }

    /**
     * The fields of a solution and its two predecessors at the quadrature
     * points of a cell, as the assembly and the measures both need them:
     * velocity (value, gradient, divergence), pressure, spin in 3D form
     * (value, gradient), and the history values of velocity and spin for
     * the BDF time derivative (only if @p transient).
     */
    template <int dim>
    struct QuadratureFields
    {
      explicit QuadratureFields(const unsigned int n_q)
          : v(n_q)
          , v_old(n_q)
          , v_older(n_q)
          , grad_v(n_q)
          , p(n_q)
          , eps(n_q)
          , div_v(n_q)
          , w(n_q)
          , w_old(n_q)
          , w_older(n_q)
          , grad_w(n_q)
      {
      }

      void reinit(const FEValues<dim>                      &fe_values,
                  const TrilinosWrappers::MPI::BlockVector &current,
                  const TrilinosWrappers::MPI::BlockVector &old,
                  const TrilinosWrappers::MPI::BlockVector &older,
                  const FieldLayout<dim>                   &layout,
                  const bool                                transient)
      {
        const FEValuesExtractors::Vector velocity(layout.first_component(FieldKind::velocity));
        const FEValuesExtractors::Scalar pressure(layout.first_component(FieldKind::pressure));
        const bool                       micropolar = layout.has(FieldKind::spin);
        const unsigned int spin = micropolar ? layout.first_component(FieldKind::spin) : 0;
        fe_values[velocity].get_function_values(current, v);
        fe_values[velocity].get_function_gradients(current, grad_v);
        fe_values[velocity].get_function_divergences(current, div_v);
        fe_values[pressure].get_function_values(current, p);
        if (layout.has(FieldKind::fluctuation_energy))
          {
            const FEValuesExtractors::Scalar energy(
              layout.first_component(FieldKind::fluctuation_energy));
            fe_values[energy].get_function_values(current, eps);
            for (double &e : eps)
              e = std::exp(e);
          }
        else
          std::fill(eps.begin(), eps.end(), 0.);
        if (transient)
          {
            fe_values[velocity].get_function_values(old, v_old);
            fe_values[velocity].get_function_values(older, v_older);
          }
        if (micropolar)
          {
            spin_in_3d(fe_values, current, spin, w, &grad_w);
            if (transient)
              {
                spin_in_3d<dim>(fe_values, old, spin, w_old, nullptr);
                spin_in_3d<dim>(fe_values, older, spin, w_older, nullptr);
              }
          }
      }

      std::vector<Tensor<1, dim>> v, v_old, v_older;
      std::vector<Tensor<2, dim>> grad_v;
      std::vector<double>         p, eps, div_v; // eps: the fluctuation energy (0 without it)
      std::vector<Tensor<1, 3>>   w, w_old, w_older;
      std::vector<Tensor<2, 3>>   grad_w;
    };
  } // namespace internal
} // namespace micropolar
