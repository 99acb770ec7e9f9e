#pragma once

#include <micropolar/continuum/constitutive_law.h>

#include <algorithm>
#include <cmath>

namespace micropolar::rate_dependent_friction
{
  // What the rate-dependent frictional laws of model.md 3b (mu(I) of dry
  // grains, mu(J) of suspensions) share: Kanatani's structure chi =
  // sqrt(6) m p_+ / omega_hat with the stress ratio mu_eff of simple shear.

  /// m / mu_eff: the law's coefficient over the stress ratio of simple shear (model.md 3b).
  inline const double law_per_stress_ratio = std::sqrt(10.) / 3.;

  /// gamma_dot / omega_hat in simple shear with R = 0.
  inline const double shear_rate_per_omega_hat = std::sqrt(20. / 3.);

  /// sqrt(6) m p_+ omega_hat at the stress ratio @p stress_ratio: the
  /// dissipation of the rate-independent limit (stress ratio mu_s or mu_1).
  inline double plastic_dissipation(const double stress_ratio, const LawState &state)
  {
    return std::sqrt(6.) * law_per_stress_ratio * stress_ratio * std::max(state.pressure, 0.) *
           std::sqrt(std::max(state.omega_hat_squared, 0.));
  }
} // namespace micropolar::rate_dependent_friction
