#pragma once

#include <deal.II/base/point.h>
#include <deal.II/base/quadrature.h>
#include <deal.II/grid/tria.h>

#include <vector>

namespace micropolar::coupling
{
  /**
   * The quadrature points of every locally owned cell of a deal.II mesh
   * (cell by cell, in the order of the active cell iterators) and their
   * weights JxW: where a coarse-grained particle field is evaluated to be
   * compared with, or interpolated into, a continuum solution on that mesh.
   */
  template <int dim>
  struct MeshPoints
  {
    std::vector<dealii::Point<dim>> points;
    std::vector<double>             weights; ///< JxW
  };

  template <int dim>
  MeshPoints<dim> mesh_points(const dealii::Triangulation<dim> &mesh,
                              const dealii::Quadrature<dim>    &quadrature);
} // namespace micropolar::coupling
