#include <micropolar/continuum/constitutive_law.h>
#include <micropolar/continuum/laws/collisional_law.h>
#include <micropolar/continuum/laws/frictional_law.h>
#include <micropolar/continuum/laws/inertial_law.h>
#include <micropolar/continuum/laws/newtonian_law.h>
#include <micropolar/continuum/laws/suspension_law.h>
#include <micropolar/continuum/laws/viscous_law.h>
#include <micropolar/core/input_error.h>

#include <stdexcept>

namespace micropolar
{
  DensityResponse ConstitutiveLaw::density_at_pressure(const LawState &) const
  {
    throw std::logic_error("the law " + name() +
                           " has no equation of state: its pressure is a multiplier");
  }

  const std::vector<LawDescription> &registered_laws()
  {
    // one line per law: the registration of a new law goes here
    static const std::vector<LawDescription> laws = {newtonian_law_description(),
                                                     frictional_law_description(),
                                                     inertial_law_description(),
                                                     suspension_law_description(),
                                                     viscous_law_description(),
                                                     collisional_law_description(),
                                                     collisional_fluctuation_law_description()};
    return laws;
  }

  std::vector<std::string> law_names()
  {
    std::vector<std::string> names;
    for (const auto &law : registered_laws())
      names.push_back(law.name);
    return names;
  }

  std::string law_documentation()
  {
    std::string text = "Constitutive law by name, its parameters in the subsection of the "
                       "same name. Allowed:";
    for (const auto &law : registered_laws())
      text += " " + law.name + " (" + law.description + ");";
    text.back() = '.';
    return text;
  }

  void declare_law_parameters(ParameterHandler &prm)
  {
    for (const auto &law : registered_laws())
      {
        prm.enter_subsection(law.name);
        law.declare_parameters(prm);
        prm.leave_subsection();
      }
  }

  std::unique_ptr<ConstitutiveLaw> create_law(const std::string &name, ParameterHandler &prm)
  {
    for (const auto &law : registered_laws())
      if (law.name == name)
        {
          prm.enter_subsection(name);
          try
            {
              auto created = law.create(prm, "material/" + name + "/");
              prm.leave_subsection();
              return created;
            }
          catch (...)
            {
              prm.leave_subsection();
              throw;
            }
        }
    std::string allowed;
    for (const auto &n : law_names())
      allowed += (allowed.empty() ? "" : ", ") + n;
    throw InputError("material/law", name, allowed);
  }
} // namespace micropolar
