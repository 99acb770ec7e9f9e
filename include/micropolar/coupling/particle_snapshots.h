#pragma once

#include <micropolar/coupling/coarse_graining.h>
#include <micropolar/particles/grains.h>
#include <micropolar/particles/sdpd.h>

namespace micropolar::coupling
{
  /**
   * The snapshot of a dry-grain system for the coarse-graining: every grain
   * (frozen ones too: their mass is part of the density and their contacts
   * carry stress), its angular momentum I w, every grain contact (walls are
   * external and left out), the box with x (and z) periodic, y periodic
   * unless the grains have walls, and the Lees-Edwards offset and jump.
   */
  template <int dim>
  ParticleSnapshot<dim> snapshot_of(const particles::GranularSystem<dim> &system);

  /// Which pair forces of an SDPD state a snapshot carries as its contacts.
  enum class SdpdStressPart
  {
    fluid,       ///< the SDPD pair forces (fluid and body particles; the fluid's stress)
    lubrication, ///< the lubrication forces between bodies
    contacts,    ///< the contact forces between bodies
    all          ///< the three together
  };

  /**
   * The snapshot of an SDPD state (after a step) for the coarse-graining:
   * the free fluid particles and every rigid body as one particle at its
   * centre (its mass, velocity and angular momentum: the rigid constraint
   * forces inside a body are not known pair by pair, so a body's stress is
   * carried at its centre, as in the pressure tensor's molecular virial);
   * the pair forces of @p part; the box, periodic except y between walls
   * (whose particles are external and left out), with the Lees-Edwards
   * offset and jump. Fluid particles come first, in their order, then the
   * bodies.
   */
  template <int dim>
  ParticleSnapshot<dim> snapshot_of(const particles::SdpdSystem<dim> &system, SdpdStressPart part);
} // namespace micropolar::coupling
