#pragma once

#include <micropolar/coupling/coarse_graining.h>
#include <micropolar/particles/grains.h>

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
} // namespace micropolar::coupling
