#include <micropolar/continuum/exact_solution.h>
#include <micropolar/continuum/kinematics.h>

#include <array>
#include <cmath>

namespace micropolar
{
  template <int dim>
  ExactSolution<dim>::ExactSolution(const FieldLayout<dim> &layout)
      : Function<dim>(layout.n_components())
      , layout(layout)
      , n_spin(layout.n_components(FieldKind::spin))
  {
  }

  template <int dim>
  std::pair<FieldKind, unsigned int> ExactSolution<dim>::component(const unsigned int c) const
  {
    const FieldKind    kind  = layout.kind_of_component(c);
    const unsigned int index = c - layout.first_component(kind);
    return {kind, kind == FieldKind::spin && dim == 2 ? 2 : index};
  }

  // ---------------------------------------------------------------- Poiseuille

  template <int dim>
  PoiseuilleSolution<dim>::PoiseuilleSolution(const Parameters &prm, const FieldLayout<dim> &layout)
      : ExactSolution<dim>(layout)
      , force_per_mass(prm.poiseuille_force / prm.density)
      , half_width(prm.poiseuille_half_width)
      , micropolar(prm.spin)
  {
    const double chi     = prm.law->evaluate(LawState()).chi;
    const double c       = prm.rotational_coupling;
    const double a       = prm.grain_radius;
    const double mu_e    = chi * (3. / 20. - c / 4.);
    const double kappa_e = c * chi / 2.;
    const double gamma_e = 2. * a * a * chi / 5.;
    prefactor            = prm.poiseuille_force / (2. * mu_e + kappa_e);
    if (micropolar && c > 0)
      {
        lambda       = std::sqrt(kappa_e * (2. * mu_e + kappa_e) / (gamma_e * (mu_e + kappa_e)));
        layer_factor = kappa_e * half_width / ((mu_e + kappa_e) * lambda);
      }
    else
      {
        lambda       = 0.;
        layer_factor = 0.;
      }
  }

  template <int dim>
  double PoiseuilleSolution<dim>::velocity(const double y) const
  {
    const double h = half_width;
    if (lambda == 0.)
      return prefactor * (h * h - y * y);
    return prefactor *
           (h * h - y * y -
            layer_factor * (std::cosh(lambda * h) - std::cosh(lambda * y)) / std::sinh(lambda * h));
  }

  template <int dim>
  double PoiseuilleSolution<dim>::velocity_derivative(const double y) const
  {
    if (lambda == 0.)
      return -2. * prefactor * y;
    return prefactor * (-2. * y + layer_factor * lambda * std::sinh(lambda * y) /
                                    std::sinh(lambda * half_width));
  }

  template <int dim>
  double PoiseuilleSolution<dim>::spin(const double y) const
  {
    if (lambda == 0.)
      return 0.;
    return prefactor * (y - half_width * std::sinh(lambda * y) / std::sinh(lambda * half_width));
  }

  template <int dim>
  double PoiseuilleSolution<dim>::spin_derivative(const double y) const
  {
    if (lambda == 0.)
      return 0.;
    return prefactor *
           (1. - half_width * lambda * std::cosh(lambda * y) / std::sinh(lambda * half_width));
  }

  template <int dim>
  double PoiseuilleSolution<dim>::value(const Point<dim> &p, const unsigned int component) const
  {
    const auto [kind, row] = this->component(component);
    if (kind == FieldKind::velocity && row == 0)
      return velocity(p[1]);
    if (kind == FieldKind::spin && row == 2) // spin about z
      return spin(p[1]);
    return 0.;
  }

  template <int dim>
  Tensor<1, dim> PoiseuilleSolution<dim>::gradient(const Point<dim>  &p,
                                                   const unsigned int component) const
  {
    const auto [kind, row] = this->component(component);
    Tensor<1, dim> g;
    if (kind == FieldKind::velocity && row == 0)
      g[1] = velocity_derivative(p[1]);
    else if (kind == FieldKind::spin && row == 2)
      g[1] = spin_derivative(p[1]);
    return g;
  }

  template <int dim>
  Tensor<1, dim> PoiseuilleSolution<dim>::body_force(const Point<dim> &) const
  {
    Tensor<1, dim> b;
    b[0] = force_per_mass;
    return b;
  }

  template <int dim>
  Tensor<1, 3> PoiseuilleSolution<dim>::body_couple(const Point<dim> &) const
  {
    return Tensor<1, 3>();
  }

  // -------------------------------------------------------------- manufactured

  namespace
  {
    /**
     * amplitude * prod_d f_d(pi x_d), f_d = sin or cos, over the first dim
     * coordinates, with exact gradient and Hessian in 3D form (zero in the
     * directions a plane field does not depend on).
     */
    struct TrigProduct
    {
      double              amplitude;
      std::array<bool, 3> cosine;

      template <int dim>
      void evaluate(const Point<dim> &p,
                    double           &value,
                    Tensor<1, 3>     &gradient,
                    Tensor<2, 3>     &hessian) const
      {
        std::array<double, 3> f{{1., 1., 1.}}, df{{0., 0., 0.}}, ddf{{0., 0., 0.}};
        for (unsigned int d = 0; d < dim; ++d)
          {
            const double s = std::sin(M_PI * p[d]), c = std::cos(M_PI * p[d]);
            f[d]   = cosine[d] ? c : s;
            df[d]  = cosine[d] ? -M_PI * s : M_PI * c;
            ddf[d] = -M_PI * M_PI * f[d];
          }
        value    = amplitude * f[0] * f[1] * f[2];
        gradient = Tensor<1, 3>();
        hessian  = Tensor<2, 3>();
        for (unsigned int i = 0; i < dim; ++i)
          {
            double gi = amplitude;
            for (unsigned int d = 0; d < 3; ++d)
              gi *= (d == i ? df[d] : f[d]);
            gradient[i] = gi;
            for (unsigned int j = 0; j < dim; ++j)
              {
                double hij = amplitude;
                for (unsigned int d = 0; d < 3; ++d)
                  hij *= (d == i && d == j) ? ddf[d] : (d == i || d == j) ? df[d] : f[d];
                hessian[i][j] = hij;
              }
          }
      }
    };

    /// The spatial fields of the manufactured solution in 3D form.
    struct ManufacturedFields
    {
      std::array<TrigProduct, 3> velocity, spin;
      TrigProduct                pressure;
    };

    ManufacturedFields manufactured_fields(const int dim)
    {
      ManufacturedFields m;
      const bool         S = false, C = true;
      if (dim == 2)
        {
          // v = (sin cos, -cos sin): divergence free
          m.velocity = {{{1., {{S, C, S}}}, {-1., {{C, S, S}}}, {0., {{S, S, S}}}}};
          m.spin     = {{{0., {{S, S, S}}}, {0., {{S, S, S}}}, {0.8, {{C, S, S}}}}};
          m.pressure = {1., {{C, C, S}}};
        }
      else
        {
          // amplitudes 1 - 2 + 1 = 0: divergence free
          m.velocity = {{{1., {{S, C, C}}}, {-2., {{C, S, C}}}, {1., {{C, C, S}}}}};
          m.spin     = {{{0.5, {{S, C, S}}}, {0.7, {{C, C, S}}}, {0.6, {{S, S, C}}}}};
          m.pressure = {1., {{C, C, C}}};
        }
      return m;
    }

    /// Values, gradients and Hessians of a vector field of three products.
    template <int dim>
    void evaluate_field(const std::array<TrigProduct, 3> &field,
                        const Point<dim>                 &p,
                        Tensor<1, 3>                     &value,
                        Tensor<2, 3>                     &gradient,
                        std::array<Tensor<2, 3>, 3>      &hessians)
    {
      for (unsigned int i = 0; i < 3; ++i)
        {
          Tensor<1, 3> g;
          field[i].evaluate(p, value[i], g, hessians[i]);
          for (unsigned int j = 0; j < 3; ++j)
            gradient[i][j] = g[j];
        }
    }

    Tensor<1, 3> laplacian(const std::array<Tensor<2, 3>, 3> &h)
    {
      Tensor<1, 3> result;
      for (unsigned int i = 0; i < 3; ++i)
        result[i] = trace(h[i]);
      return result;
    }

    /// grad(div f)_i = sum_j d_i d_j f_j
    Tensor<1, 3> gradient_of_divergence(const std::array<Tensor<2, 3>, 3> &h)
    {
      Tensor<1, 3> result;
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = 0; j < 3; ++j)
          result[i] += h[j][j][i];
      return result;
    }

  } // namespace

  template <int dim>
  ManufacturedSolution<dim>::ManufacturedSolution(const Parameters       &prm,
                                                  const FieldLayout<dim> &layout)
      : ExactSolution<dim>(layout)
      , density(prm.density)
      , grain_radius(prm.grain_radius)
      , chi(prm.law->evaluate(LawState()).chi)
      , convective(prm.convective_inertia)
      , micropolar(prm.spin)
      , transient(prm.time_scheme != TimeScheme::steady)
      , sine_in_time(prm.manufactured_sine_in_time)
  {
  }

  template <int dim>
  double ManufacturedSolution<dim>::time_factor() const
  {
    if (!transient)
      return 1.;
    const double t = this->get_time();
    return sine_in_time ? 1. + std::sin(t) : 1. + t;
  }

  template <int dim>
  double ManufacturedSolution<dim>::time_derivative_factor() const
  {
    if (!transient)
      return 0.;
    return sine_in_time ? std::cos(this->get_time()) : 1.;
  }

  template <int dim>
  void ManufacturedSolution<dim>::evaluate_component(const Point<dim>  &p,
                                                     const unsigned int component,
                                                     double            &value,
                                                     Tensor<1, 3>      &gradient) const
  {
    const ManufacturedFields m = manufactured_fields(dim);
    Tensor<2, 3>             hessian;
    const auto [kind, row] = this->component(component);
    if (kind == FieldKind::velocity)
      m.velocity[row].evaluate(p, value, gradient, hessian);
    else if (kind == FieldKind::spin)
      m.spin[row].evaluate(p, value, gradient, hessian);
    else if (kind == FieldKind::pressure)
      m.pressure.evaluate(p, value, gradient, hessian);
    else
      {
        value    = 0.;
        gradient = Tensor<1, 3>();
      }
  }

  template <int dim>
  double ManufacturedSolution<dim>::value(const Point<dim> &p, const unsigned int component) const
  {
    double       v;
    Tensor<1, 3> gradient;
    evaluate_component(p, component, v, gradient);
    return time_factor() * v;
  }

  template <int dim>
  Tensor<1, dim> ManufacturedSolution<dim>::gradient(const Point<dim>  &p,
                                                     const unsigned int component) const
  {
    const double g = time_factor();
    double       v;
    Tensor<1, 3> gradient;
    evaluate_component(p, component, v, gradient);
    Tensor<1, dim> result;
    for (unsigned int d = 0; d < dim; ++d)
      result[d] = g * gradient[d];
    return result;
  }

  template <int dim>
  Tensor<1, dim> ManufacturedSolution<dim>::body_force(const Point<dim> &p) const
  {
    // rho b = rho dv/dt + rho (grad v) v - div(3/10 chi E) + chi/2 curl r + grad p
    // with v = g V, g = 1 + t (strong form of the weak problem, constant chi)
    const double                g = time_factor();
    const ManufacturedFields    m = manufactured_fields(dim);
    Tensor<1, 3>                V, W, grad_P;
    Tensor<2, 3>                grad_V, grad_W, hess_P;
    std::array<Tensor<2, 3>, 3> hess_V, hess_W;
    evaluate_field(m.velocity, p, V, grad_V, hess_V);
    evaluate_field(m.spin, p, W, grad_W, hess_W);
    double P;
    m.pressure.evaluate(p, P, grad_P, hess_P);

    const Tensor<1, 3> lap_V      = laplacian(hess_V);
    const Tensor<1, 3> grad_div_V = gradient_of_divergence(hess_V);
    Tensor<1, 3>       rho_b      = density * time_derivative_factor() * V -
                         0.3 * chi * (0.5 * lap_V + grad_div_V / 6.) * g + grad_P * g;
    if (convective)
      rho_b += density * g * g * (grad_V * V);
    if (micropolar)
      {
        // curl r = 1/2 curl curl v - curl w = 1/2 (grad div v - lap v) - curl w
        const Tensor<1, 3> curl_r = 0.5 * (grad_div_V - lap_V) - curl_from_gradient(grad_W);
        rho_b += 0.5 * chi * curl_r * g;
      }
    Tensor<1, dim> b;
    for (unsigned int d = 0; d < dim; ++d)
      b[d] = rho_b[d] / density;
    return b;
  }

  template <int dim>
  Tensor<1, 3> ManufacturedSolution<dim>::body_couple(const Point<dim> &p) const
  {
    if (!micropolar)
      return Tensor<1, 3>();
    // rho l = rho 2/5 a^2 (dw/dt + (grad w) v) - chi r
    //         + a^2/10 chi (2 grad div w - 4 lap w)
    const double                g = time_factor();
    const double                a = grain_radius;
    const ManufacturedFields    m = manufactured_fields(dim);
    Tensor<1, 3>                V, W;
    Tensor<2, 3>                grad_V, grad_W;
    std::array<Tensor<2, 3>, 3> hess_V, hess_W;
    evaluate_field(m.velocity, p, V, grad_V, hess_V);
    evaluate_field(m.spin, p, W, grad_W, hess_W);
    const Tensor<1, 3> r = 0.5 * curl_from_gradient(grad_V) - W;
    Tensor<1, 3>       rho_l =
      density * time_derivative_factor() * 0.4 * a * a * W - chi * r * g +
      0.1 * a * a * chi * (2. * gradient_of_divergence(hess_W) - 4. * laplacian(hess_W)) * g;
    if (convective)
      rho_l += density * 0.4 * a * a * g * g * (grad_W * V);
    return rho_l / density;
  }

  // ---------------------------------------------------------------- expressions

  template <int dim>
  ExpressionSolution<dim>::ExpressionSolution(const Parameters &prm, const FieldLayout<dim> &layout)
      : ExactSolution<dim>(layout)
      , solution(this->layout,
                 prm.exact_velocity,
                 prm.exact_spin,
                 prm.function_constants,
                 prm.exact_pressure)
      , loads(this->layout, prm.body_force, prm.body_couple, prm.function_constants)
  {
  }

  template <int dim>
  void ExpressionSolution<dim>::set_time(const double time)
  {
    ExactSolution<dim>::set_time(time);
    solution.set_time(time);
    loads.set_time(time);
  }

  template <int dim>
  double ExpressionSolution<dim>::value(const Point<dim> &p, const unsigned int component) const
  {
    return solution.value(p, component);
  }

  template <int dim>
  Tensor<1, dim> ExpressionSolution<dim>::gradient(const Point<dim>  &p,
                                                   const unsigned int component) const
  {
    return solution.gradient(p, component);
  }

  template <int dim>
  Tensor<1, dim> ExpressionSolution<dim>::body_force(const Point<dim> &p) const
  {
    const unsigned int v = this->layout.first_component(FieldKind::velocity);
    Tensor<1, dim>     b;
    for (unsigned int d = 0; d < dim; ++d)
      b[d] = loads.value(p, v + d);
    return b;
  }

  template <int dim>
  Tensor<1, 3> ExpressionSolution<dim>::body_couple(const Point<dim> &p) const
  {
    Tensor<1, 3> l;
    if (this->n_spin > 0)
      {
        const unsigned int w = this->layout.first_component(FieldKind::spin);
        for (unsigned int s = 0; s < this->n_spin; ++s)
          l[dim == 2 ? 2 : s] = loads.value(p, w + s);
      }
    return l;
  }

  template <int dim>
  std::unique_ptr<ExactSolution<dim>> create_exact_solution(const Parameters       &prm,
                                                            const FieldLayout<dim> &layout)
  {
    switch (prm.exact_solution)
      {
        case ExactSolutionKind::poiseuille:
          return std::make_unique<PoiseuilleSolution<dim>>(prm, layout);
        case ExactSolutionKind::manufactured:
          return std::make_unique<ManufacturedSolution<dim>>(prm, layout);
        case ExactSolutionKind::expressions:
          return std::make_unique<ExpressionSolution<dim>>(prm, layout);
        default:
          return nullptr;
      }
  }

  template class ExactSolution<2>;
  template class ExactSolution<3>;
  template class ExpressionSolution<2>;
  template class ExpressionSolution<3>;
  template class PoiseuilleSolution<2>;
  template class PoiseuilleSolution<3>;
  template class ManufacturedSolution<2>;
  template class ManufacturedSolution<3>;
  template std::unique_ptr<ExactSolution<2>> create_exact_solution<2>(const Parameters &,
                                                                      const FieldLayout<2> &);
  template std::unique_ptr<ExactSolution<3>> create_exact_solution<3>(const Parameters &,
                                                                      const FieldLayout<3> &);
} // namespace micropolar
