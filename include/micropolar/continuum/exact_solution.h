#pragma once

#include <deal.II/base/function.h>
#include <deal.II/base/function_parser.h>
#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <micropolar/continuum/fields.h>
#include <micropolar/continuum/parameters.h>

#include <memory>

namespace micropolar
{
  using namespace dealii;

  /**
   * An exact solution (v, w, p) of the continuum equations, with the body
   * force and body couple (per unit mass) that make it one. As a Function
   * it has the components of the scene's field layout; component() says
   * which field and which of its components a component number is (the
   * spin of a 2D scene is its z component). Time is read with get_time().
   */
  template <int dim>
  class ExactSolution : public Function<dim>
  {
  public:
    explicit ExactSolution(const FieldLayout<dim> &layout);

    virtual Tensor<1, dim> body_force(const Point<dim> &p) const = 0;

    /// Body couple per unit mass in 3D form (plane flow: z component only).
    virtual Tensor<1, 3> body_couple(const Point<dim> &p) const = 0;

    /// The field of component @p c and its row in 3D form (velocity: 0..dim-1,
    /// spin: 0..2 with the 2D spin as 2, scalars: 0).
    std::pair<FieldKind, unsigned int> component(unsigned int c) const;

    const FieldLayout<dim> layout;
    const unsigned int     n_spin;
  };

  /**
   * Micropolar Poiseuille flow (model.md 4.1): channel -h < y < h, body
   * force G along x, u = omega = 0 on the walls, constant chi; with the
   * rotational coupling factor c, Eringen's moduli are mu_E = chi(3/20 -
   * c/4), kappa_E = c chi/2, gamma_E = 2 a^2 chi/5 (c = 1: model.md). The
   * classical scene (no spin) has the Stokes parabola 10 G/(3 chi)(h^2-y^2).
   */
  template <int dim>
  class PoiseuilleSolution : public ExactSolution<dim>
  {
  public:
    PoiseuilleSolution(const Parameters &parameters, const FieldLayout<dim> &layout);

    double         value(const Point<dim> &p, unsigned int component) const override;
    Tensor<1, dim> gradient(const Point<dim> &p, unsigned int component) const override;
    Tensor<1, dim> body_force(const Point<dim> &p) const override;
    Tensor<1, 3>   body_couple(const Point<dim> &p) const override;

  private:
    double velocity(double y) const;
    double velocity_derivative(double y) const;
    double spin(double y) const;
    double spin_derivative(double y) const;

    double force_per_mass, half_width, prefactor, lambda, layer_factor;
    bool   micropolar;
  };

  /**
   * A smooth manufactured solution on the unit square or cube with every
   * term active: divergence-free velocity, spin with non-zero divergence and
   * curl, pressure of zero mean, all growing linearly in time (1 + t) in a
   * transient scene, so that BDF1 and BDF2 are exact in time and the errors
   * measured are those of the space discretization (constant in a steady
   * scene). The body force and couple come from the
   * strong form of the equations (constant chi), written out independently
   * of the weak form the solver assembles.
   */
  template <int dim>
  class ManufacturedSolution : public ExactSolution<dim>
  {
  public:
    ManufacturedSolution(const Parameters &parameters, const FieldLayout<dim> &layout);

    double         value(const Point<dim> &p, unsigned int component) const override;
    Tensor<1, dim> gradient(const Point<dim> &p, unsigned int component) const override;
    Tensor<1, dim> body_force(const Point<dim> &p) const override;
    Tensor<1, 3>   body_couple(const Point<dim> &p) const override;

  private:
    /// g(t) = 1 + t (or 1 + sin t) in a transient scene, 1 in a steady one
    double time_factor() const;
    double time_derivative_factor() const;
    /// The spatial part of one component and its gradient (3D form).
    void evaluate_component(const Point<dim> &p,
                            unsigned int      component,
                            double           &value,
                            Tensor<1, 3>     &gradient) const;

    double density, grain_radius, chi;
    bool   convective, micropolar, transient, sine_in_time;
  };

  /**
   * An exact solution given by expressions of the parameter file
   * (verification/exact velocity, spin, pressure) with the loads of the
   * scene (loads/body force, body couple) as the force and couple that make
   * it one: a user's manufactured solution, or a tutorial's (step-56 in
   * benchmarks/stokes_vs_step56). Both are FieldExpressions; gradients by
   * difference quotients.
   */
  template <int dim>
  class ExpressionSolution : public ExactSolution<dim>
  {
  public:
    ExpressionSolution(const Parameters &parameters, const FieldLayout<dim> &layout);
    double         value(const Point<dim> &p, unsigned int component) const override;
    Tensor<1, dim> gradient(const Point<dim> &p, unsigned int component) const override;
    Tensor<1, dim> body_force(const Point<dim> &p) const override;
    Tensor<1, 3>   body_couple(const Point<dim> &p) const override;
    void           set_time(double time) override;

  private:
    FieldExpressions<dim> solution, loads;
  };

  template <int dim>
  std::unique_ptr<ExactSolution<dim>> create_exact_solution(const Parameters       &parameters,
                                                            const FieldLayout<dim> &layout);
} // namespace micropolar
