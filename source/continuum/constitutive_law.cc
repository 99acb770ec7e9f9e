#include <micropolar/continuum/constitutive_law.h>
#include <micropolar/core/input_error.h>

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

  std::vector<std::string> law_names()
  {
    return {"newtonian"};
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
    std::string allowed;
    for (const auto &n : law_names())
      allowed += (allowed.empty() ? "" : ", ") + n;
    throw InputError("material/law", name, allowed);
  }
} // namespace micropolar
