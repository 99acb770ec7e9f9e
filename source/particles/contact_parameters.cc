#include <micropolar/core/input_error.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/particles/contact_parameters.h>

#include <cmath>

namespace micropolar::particles
{
  using namespace dealii;

  void ContactParameters::declare(ParameterHandler &prm, const bool with_switch)
  {
    if (with_switch)
      prm.declare_entry("enabled",
                        "false",
                        Patterns::Bool(),
                        "true: the rigid bodies touch through the contact law below (their "
                        "contact radius is their solid radius); false: they do not feel one "
                        "another except through the fluid and the lubrication correction.");
    prm.declare_entry("law", "linear", Patterns::Anything(), "linear (Hooke) or hertz (Mindlin).");
    prm.declare_entry("normal stiffness", "2e5", Patterns::Anything(), "k_n (> 0).");
    prm.declare_entry("normal damping",
                      "50",
                      Patterns::Anything(),
                      "gamma_n (>= 0): the damping force gamma_n m_eff v_n (LAMMPS's gamma_n); "
                      "summary.json reports the restitution e_n it gives.");
    prm.declare_entry("tangential stiffness",
                      "",
                      Patterns::Anything(),
                      "k_t (>= 0); empty: 2/7 k_n (3D) or 1/3 k_n (2D), which give the "
                      "tangential oscillation of a contact the normal one's period.");
    prm.declare_entry("tangential damping",
                      "",
                      Patterns::Anything(),
                      "gamma_t (>= 0); empty: gamma_n / 2 (LAMMPS's default).");
    prm.declare_entry("friction", "0.5", Patterns::Anything(), "mu_p (>= 0), Coulomb's cap.");
    prm.declare_entry("rolling friction",
                      "0",
                      Patterns::Anything(),
                      "mu_r (>= 0): a rolling torque up to mu_r R_eff |f_n| (0: none).");
    prm.declare_entry("steps per contact",
                      "50",
                      Patterns::Anything(),
                      "The least t_c / dt accepted (>= 10), t_c the contact time of two of "
                      "the smallest particles.");
  }

  void
  ContactParameters::parse(ParameterHandler &prm, const unsigned int dim, const bool with_switch)
  {
    enabled = with_switch ? prm.get_bool("enabled") : true;
    {
      const std::string name = trim(prm.get("law"));
      require(name == "linear" || name == "hertz", "contact/law", name, "linear, hertz");
      law.type = name == "linear" ? ContactLaw::Type::linear : ContactLaw::Type::hertz;
    }
    law.normal_stiffness = get_positive(prm, "contact/", "normal stiffness");
    law.normal_damping   = get_number(prm, "contact/", "normal damping");
    require(law.normal_damping >= 0., "contact/normal damping", prm.get("normal damping"), ">= 0");
    law.tangential_stiffness = trim(prm.get("tangential stiffness")).empty()
                                 ? law.normal_stiffness * (dim == 3 ? 2. / 7. : 1. / 3.)
                                 : get_number(prm, "contact/", "tangential stiffness");
    require(law.tangential_stiffness >= 0.,
            "contact/tangential stiffness",
            prm.get("tangential stiffness"),
            ">= 0 (or empty)");
    law.tangential_damping = trim(prm.get("tangential damping")).empty()
                               ? 0.5 * law.normal_damping
                               : get_number(prm, "contact/", "tangential damping");
    require(law.tangential_damping >= 0.,
            "contact/tangential damping",
            prm.get("tangential damping"),
            ">= 0 (or empty)");
    law.friction = get_number(prm, "contact/", "friction");
    require(law.friction >= 0., "contact/friction", prm.get("friction"), ">= 0");
    law.rolling_friction = get_number(prm, "contact/", "rolling friction");
    require(
      law.rolling_friction >= 0., "contact/rolling friction", prm.get("rolling friction"), ">= 0");
    minimum_steps_per_contact = get_number(prm, "contact/", "steps per contact");
    require(minimum_steps_per_contact >= 10.,
            "contact/steps per contact",
            prm.get("steps per contact"),
            "a number >= 10");
  }

  void ContactParameters::check_time_step(const double       dt,
                                          const double       reduced_mass,
                                          const std::string &pair) const
  {
    const double t_c = law.contact_time(reduced_mass);
    require(std::isfinite(t_c),
            "contact/normal damping",
            to_text(law.normal_damping),
            "a damping below 2 sqrt(k_n / m_eff) (this one is overdamped: no contact time)");
    require(t_c / dt >= minimum_steps_per_contact,
            "time stepping/time step",
            to_text(dt),
            "<= " + to_text(t_c / minimum_steps_per_contact) + ": the contact time of " + pair +
              ", " + to_text(t_c) +
              ", over contact/steps per contact = " + to_text(minimum_steps_per_contact));
  }
} // namespace micropolar::particles
