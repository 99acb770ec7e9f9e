#pragma once

#include <micropolar/particles/sdpd.h>

namespace micropolar::testing
{
  /**
   * Two disks of radius 4 in a 30 x 30 periodic SDPD box in Lees-Edwards
   * shear (gamma_dot 0.2) without noise: the upper disk starts 14 behind
   * the lower one, their centres 4 apart across the flow, so the shear
   * brings them together. @p contacts switches the contact law (k_n
   * @p stiffness, gamma_n 5, mu_p 0.5), @p lubrication the lubrication
   * correction (its default gaps: below 1, held at 0.01). The scene of the
   * suspension contact tests and of the SDPD coarse-graining test.
   */
  inline particles::SdpdSettings
  sheared_disks(const bool contacts, const double stiffness = 2e4, const bool lubrication = false)
  {
    particles::SdpdSettings s;
    s.box_lengths                      = {{30., 30., 0.}};
    s.kernel                           = particles::KernelType::lucy;
    s.cutoff_ratio                     = 3.;
    s.viscosity                        = 5.;
    s.temperature                      = 0.;
    s.shear_rate                       = 0.2;
    s.central_viscous_force            = true;
    s.time_step                        = 0.005;
    s.bodies                           = {{{8.5, 17.5, 0., 4.}}, {{22.5, 13.5, 0., 4.}}};
    s.lubrication.enabled              = lubrication;
    s.body_contacts                    = contacts;
    s.contact_law.normal_stiffness     = stiffness;
    s.contact_law.tangential_stiffness = stiffness / 3.;
    s.contact_law.normal_damping       = 5.;
    s.contact_law.tangential_damping   = 2.5;
    s.contact_law.friction             = 0.5;
    return s;
  }
} // namespace micropolar::testing
