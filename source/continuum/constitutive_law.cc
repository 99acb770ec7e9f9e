#include <micropolar/continuum/constitutive_law.h>
#include <micropolar/core/input_error.h>

#include <algorithm>
#include <cmath>

namespace micropolar
{
  NewtonianLaw::NewtonianLaw(const double chi)
      : chi(chi)
  {
  }

  LawResponse NewtonianLaw::evaluate(const LawState &) const
  {
    LawResponse response;
    response.chi = chi;
    return response;
  }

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

  double FrictionalLaw::repose_angle_tangent() const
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

  std::vector<std::string> law_names()
  {
    return {"newtonian", "frictional"};
  }

  void declare_law_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("newtonian");
    prm.declare_entry("chi",
                      "1",
                      Patterns::Double(),
                      "Constant dissipation coefficient chi (> 0). The "
                      "classical shear viscosity of the law is 3 chi/20.");
    prm.leave_subsection();
    prm.enter_subsection("frictional");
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
    prm.declare_entry("chi max", "1e300", Patterns::Anything(), "Upper bound of chi (> chi min).");
    prm.leave_subsection();
  }

  std::unique_ptr<ConstitutiveLaw> create_law(const std::string &name, ParameterHandler &prm)
  {
    if (name == "newtonian")
      {
        prm.enter_subsection("newtonian");
        const double chi = prm.get_double("chi");
        prm.leave_subsection();
        require(chi > 0., "material/newtonian/chi", to_text(chi), "chi > 0");
        return std::make_unique<NewtonianLaw>(chi);
      }
    if (name == "frictional")
      {
        prm.enter_subsection("frictional");
        const double      mu      = prm.get_double("friction coefficient");
        const std::string kind    = prm.get("regularization");
        const double      delta   = prm.get_double("delta");
        const double      chi_min = prm.get_double("chi min");
        const double      chi_max = prm.get_double("chi max");
        prm.leave_subsection();
        require(mu > 0., "material/frictional/friction coefficient", to_text(mu), "> 0");
        require(kind == "bercovier-engelman" || kind == "papanastasiou",
                "material/frictional/regularization",
                kind,
                "bercovier-engelman, papanastasiou");
        require(delta > 0., "material/frictional/delta", to_text(delta), "> 0");
        require(chi_min >= 0., "material/frictional/chi min", to_text(chi_min), ">= 0");
        require(chi_max > chi_min, "material/frictional/chi max", to_text(chi_max), "> chi min");
        return std::make_unique<FrictionalLaw>(
          mu,
          kind == "papanastasiou" ? FrictionalLaw::Regularization::papanastasiou
                                  : FrictionalLaw::Regularization::bercovier_engelman,
          delta,
          chi_min,
          chi_max);
      }
    std::string allowed;
    for (const auto &n : law_names())
      allowed += (allowed.empty() ? "" : ", ") + n;
    throw InputError("material/law", name, allowed);
  }
} // namespace micropolar
