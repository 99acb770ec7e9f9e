#include <micropolar/continuum/laws/frictional_law.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/summary.h>

#include <algorithm>
#include <cmath>

namespace micropolar
{
  FrictionalLaw::FrictionalLaw(const double         friction_coefficient,
                               const Regularization regularization,
                               const double         delta,
                               const double         chi_min,
                               const double         chi_max)
      : friction_coefficient(friction_coefficient)
      , regularization(regularization)
      , delta(delta)
      , chi_min(chi_min)
      , chi_max(chi_max)
  {
  }

  double FrictionalLaw::plastic_dissipation(const LawState &state) const
  {
    return std::sqrt(6.) * friction_coefficient * std::max(state.pressure, 0.) *
           std::sqrt(state.omega_hat_squared);
  }

  std::optional<double> FrictionalLaw::repose_angle_tangent() const
  {
    return 3. * std::sqrt(10.) / 10. * friction_coefficient;
  }

  std::string FrictionalLaw::regularization_name() const
  {
    return regularization == Regularization::bercovier_engelman ? "bercovier-engelman"
                                                                : "papanastasiou";
  }

  LawResponse FrictionalLaw::evaluate(const LawState &state) const
  {
    // chi = sqrt(6) mu p_+ f(s), s = omega_hat^2; response of f and f' = df/ds
    const double s = std::max(state.omega_hat_squared, 0.);
    double       f, df;
    if (regularization == Regularization::bercovier_engelman)
      {
        const double r = std::sqrt(s + delta * delta);
        f              = 1. / r;
        df             = -0.5 / (r * r * r);
      }
    else
      {
        // f = (1 - exp(-w/delta)) / w, w = sqrt(s); a series near w = 0
        const double w = std::sqrt(s), x = w / delta;
        if (x < 1e-4)
          {
            // near w = 0 df/ds ~ -1/(4 delta^2 w) is unbounded, but its
            // contribution to the tangent, df/ds D(U, dU) D(U, Phi) = O(w),
            // vanishes there: take it as 0 at w = 0
            f  = (1. - 0.5 * x + x * x / 6.) / delta;
            df = w > 0. ? (-0.5 + x / 3.) / (2. * delta * delta * w) : 0.;
          }
        else
          {
            const double e  = std::exp(-x);
            f               = (1. - e) / w;
            const double dw = (e / delta * w - (1. - e)) / (w * w); // df/dw
            df              = dw / (2. * w);
          }
      }
    const double positive = std::max(state.pressure, 0.);
    const double factor   = std::sqrt(6.) * friction_coefficient;
    LawResponse  response;
    response.chi                       = factor * positive * f;
    response.d_chi_d_omega_hat_squared = factor * positive * df;
    response.d_chi_d_pressure          = state.pressure > 0. ? factor * f : 0.;
    if (response.chi < chi_min || response.chi > chi_max)
      {
        response.chi                       = std::clamp(response.chi, chi_min, chi_max);
        response.d_chi_d_omega_hat_squared = 0.;
        response.d_chi_d_pressure          = 0.;
      }
    return response;
  }

  void FrictionalLaw::report(Summary &summary) const
  {
    summary.set("regularization", regularization_name());
    summary.set("regularization_delta", delta);
  }

  LawDescription frictional_law_description()
  {
    LawDescription d;
    d.name        = "frictional";
    d.description = "Kanatani's frictional law of slow flow, chi = sqrt(6) mu p_+ / omega_hat "
                    "(regularized), with the pressure as the multiplier of incompressibility";
    d.declare_parameters = [](ParameterHandler &prm) {
      prm.declare_entry("friction coefficient",
                        "0.7",
                        Patterns::Anything(),
                        "Kinetic friction coefficient mu between grains (> 0); the angle of "
                        "repose is atan(3 sqrt(10)/10 mu).");
      prm.declare_entry("regularization",
                        "bercovier-engelman",
                        Patterns::Anything(),
                        "bercovier-engelman: omega_hat -> sqrt(omega_hat^2 + delta^2); "
                        "papanastasiou: 1/omega_hat -> (1 - exp(-omega_hat/delta))/omega_hat.");
      prm.declare_entry("delta", "1e-3", Patterns::Anything(), "Regularization rate delta (> 0).");
      prm.declare_entry("chi min", "0", Patterns::Anything(), "Lower bound of chi (>= 0).");
      prm.declare_entry(
        "chi max", "1e300", Patterns::Anything(), "Upper bound of chi (> chi min).");
    };
    d.create = [](ParameterHandler &prm, const std::string &path) {
      const double      mu      = get_positive(prm, path, "friction coefficient");
      const std::string kind    = prm.get("regularization");
      const double      delta   = get_positive(prm, path, "delta");
      const double      chi_min = get_number(prm, path, "chi min");
      const double      chi_max = get_number(prm, path, "chi max");
      require(kind == "bercovier-engelman" || kind == "papanastasiou",
              path + "regularization",
              kind,
              "bercovier-engelman, papanastasiou");
      require(chi_min >= 0., path + "chi min", to_text(chi_min), ">= 0");
      require(chi_max > chi_min, path + "chi max", to_text(chi_max), "> chi min");
      return std::unique_ptr<ConstitutiveLaw>(std::make_unique<FrictionalLaw>(
        mu,
        kind == "papanastasiou" ? FrictionalLaw::Regularization::papanastasiou
                                : FrictionalLaw::Regularization::bercovier_engelman,
        delta,
        chi_min,
        chi_max));
    };
    return d;
  }
} // namespace micropolar
