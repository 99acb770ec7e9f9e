#include <deal.II/fe/fe_nothing.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q1.h>

#include <micropolar/coupling/mesh_points.h>

namespace micropolar::coupling
{
  template <int dim>
  MeshPoints<dim> mesh_points(const dealii::Triangulation<dim> &mesh,
                              const dealii::Quadrature<dim>    &quadrature)
  {
    const dealii::FE_Nothing<dim> nothing;
    const dealii::MappingQ1<dim>  mapping;
    dealii::FEValues<dim>         values(
      mapping, nothing, quadrature, dealii::update_quadrature_points | dealii::update_JxW_values);
    MeshPoints<dim> result;
    for (const auto &cell : mesh.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          values.reinit(cell);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              result.points.push_back(values.quadrature_point(q));
              result.weights.push_back(values.JxW(q));
            }
        }
    return result;
  }

  template MeshPoints<2> mesh_points(const dealii::Triangulation<2> &,
                                     const dealii::Quadrature<2> &);
  template MeshPoints<3> mesh_points(const dealii::Triangulation<3> &,
                                     const dealii::Quadrature<3> &);
} // namespace micropolar::coupling
