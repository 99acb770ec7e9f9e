#pragma once

#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>

#include <array>

namespace micropolar
{
  using namespace dealii;

  /**
   * The rate measures of the micropolar continuum at one point, always in
   * three-dimensional form (plane flow is embedded with v_z = 0 and
   * w = omega e_z): the deviatoric strain rate E (trace taken in 3D), the
   * spin relative to the flow r = 1/2 curl v - w, and the spin gradient
   * (grad w)_ij = d_j w_i from which the curvature form is built.
   */
  struct RateMeasures
  {
    SymmetricTensor<2, 3> deviatoric_strain_rate;
    Tensor<1, 3>          relative_spin;
    Tensor<2, 3>          spin_gradient;
  };

  /**
   * The symmetric bilinear form of the internal power (model.md section 2)
   * divided by chi:
   *   3/10 E(x):E(y) + r(x).r(y) + a^2/10 B(x, y),
   *   B = curl w.curl w' + 3 grad w : grad w' - (div w)(div w').
   * Its value on (x, x) is omega_hat^2.
   */
  double dissipation_form(double              grain_radius,
                          const RateMeasures &x,
                          const RateMeasures &y,
                          double              rotational_coupling = 1.);

  /**
   * omega_hat^2 = dissipation_form(a, x, x). The rotational coupling factor
   * (1 in Kanatani's theory) scales the r.r term; it exists for the
   * decoupling test (general Eringen moduli kappa_E = c chi/2).
   */
  double
  omega_hat_squared(double grain_radius, const RateMeasures &x, double rotational_coupling = 1.);

  /**
   * The rate measures flattened with the weights of the dissipation form,
   * so that dissipation_form(a, x, y, c) = sum_k f(x)_k f(y)_k sign_k with
   * sign_k = -1 for the divergence entry only. Entries: [0, 6) deviatoric
   * strain rate, [6, 9) relative spin, [9, 12) curl of the spin, [12, 21)
   * spin gradient, 21 divergence of the spin. The assembly uses it to form
   * the dissipation of every pair of shape functions with one short dot
   * product over the entries both can have.
   */
  using DissipationFeatures = std::array<double, 22>;

  DissipationFeatures
  dissipation_features(double grain_radius, const RateMeasures &x, double rotational_coupling = 1.);

  /// The curl of w from its gradient: (curl w)_i = eps_ijk d_j w_k.
  Tensor<1, 3> curl_from_gradient(const Tensor<2, 3> &gradient);

  /**
   * Embeds the velocity gradient (grad v)_ij = d_j v_i of a dim-dimensional
   * flow into three dimensions.
   */
  template <int dim>
  Tensor<2, 3> embed_velocity_gradient(const Tensor<2, dim> &velocity_gradient);

  /**
   * Rate measures from the velocity gradient, the spin and the spin
   * gradient, all in 3D form (use embed_velocity_gradient for plane flow).
   */
  RateMeasures rate_measures(const Tensor<2, 3> &velocity_gradient,
                             const Tensor<1, 3> &spin,
                             const Tensor<2, 3> &spin_gradient);

  /**
   * The rms tangential slip velocity at contacts, averaged over all contact
   * directions nu on the unit sphere by a product Gauss quadrature, from the
   * micro-kinematics of model.md 4.5: for a grain of radius a and its
   * neighbour at distance 2a along nu,
   *   xi = 2a [ (I - nu nu) L nu - w x nu - a ((grad w) nu) x nu ],
   * L the velocity gradient. The identity of model.md 4.5 is
   *   sqrt(mean |xi|^2) = 2 sqrt(6)/3 a omega_hat.
   * This function does the average by brute force, independently of
   * omega_hat_squared(), so that the two can be compared.
   */
  double rms_contact_slip(double              grain_radius,
                          const Tensor<2, 3> &velocity_gradient,
                          const Tensor<1, 3> &spin,
                          const Tensor<2, 3> &spin_gradient);
} // namespace micropolar
