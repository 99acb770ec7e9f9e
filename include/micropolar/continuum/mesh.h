#pragma once

#include <deal.II/distributed/tria.h>

#include <micropolar/continuum/parameters.h>

namespace micropolar
{
  using namespace dealii;

  /**
   * The coarse mesh of a continuum scene (generator or Gmsh file of the
   * geometry subsection) with its periodic pairs, in @p triangulation
   * (cleared first). Every continuum problem builds its mesh here.
   */
  template <int dim>
  void make_coarse_mesh(const Parameters                          &prm,
                        parallel::distributed::Triangulation<dim> &triangulation);
} // namespace micropolar
