#include <micropolar/continuum/laws/newtonian_law.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/summary.h>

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

  void NewtonianLaw::report(Summary &summary) const
  {
    summary.set("chi", chi);
  }

  LawDescription newtonian_law_description()
  {
    LawDescription d;
    d.name               = "newtonian";
    d.description        = "the micropolar Newtonian law, constant chi (verification law)";
    d.declare_parameters = [](ParameterHandler &prm) {
      prm.declare_entry("chi",
                        "1",
                        Patterns::Anything(),
                        "Constant dissipation coefficient chi (> 0). The "
                        "classical shear viscosity of the law is 3 chi/20.");
    };
    d.create = [](ParameterHandler &prm, const std::string &path) {
      return std::unique_ptr<ConstitutiveLaw>(
        std::make_unique<NewtonianLaw>(get_positive(prm, path, "chi")));
    };
    return d;
  }
} // namespace micropolar
