#pragma once

#include <deal.II/base/parameter_handler.h>

#include <micropolar/particles/contact.h>

namespace micropolar::particles
{
  /**
   * The `contact` subsection of a parameter file, shared by the dry grains
   * and by the rigid bodies of an SDPD suspension: the law, its stiffness,
   * damping and friction, and the least number of steps per contact time.
   */
  struct ContactParameters
  {
    bool       enabled = true;
    ContactLaw law;
    double     minimum_steps_per_contact = 50.;

    /**
     * Declares the entries inside the current subsection. With
     * @p with_switch an entry `enabled` (default false) comes first: the
     * suspension's bodies touch only if asked to.
     */
    static void declare(dealii::ParameterHandler &prm, bool with_switch);

    /// Reads the entries of `contact` (the handler inside it) for a scene
    /// of dimension @p dim (the default k_t depends on it).
    void parse(dealii::ParameterHandler &prm, unsigned int dim, bool with_switch);

    /**
     * Refuses (InputError naming the parameters) a time step @p dt below
     * which a contact of reduced mass @p reduced_mass does not get the
     * configured steps, and an overdamped law; @p pair says which pair
     * that is in the message.
     */
    void check_time_step(double dt, double reduced_mass, const std::string &pair) const;
  };
} // namespace micropolar::particles
