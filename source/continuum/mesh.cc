#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>

#include <micropolar/continuum/mesh.h>

#include <fstream>

namespace micropolar
{
  template <int dim>
  void make_coarse_mesh(const Parameters                          &prm,
                        parallel::distributed::Triangulation<dim> &triangulation)
  {
    triangulation.clear();
    if (prm.mesh_source == "generator")
      GridGenerator::generate_from_name_and_arguments(
        triangulation, prm.generator_name, prm.generator_arguments);
    else
      {
        GridIn<dim> grid_in;
        grid_in.attach_triangulation(triangulation);
        std::ifstream in(prm.mesh_file);
        grid_in.read_msh(in);
      }
    if (!prm.periodic_pairs.empty())
      {
        std::vector<GridTools::PeriodicFacePair<
          typename parallel::distributed::Triangulation<dim>::cell_iterator>>
          pairs;
        for (const auto &pair : prm.periodic_pairs)
          GridTools::collect_periodic_faces(
            triangulation, pair.first, pair.second, pair.direction, pairs);
        triangulation.add_periodicity(pairs);
      }
  }

  template void make_coarse_mesh<2>(const Parameters &, parallel::distributed::Triangulation<2> &);
  template void make_coarse_mesh<3>(const Parameters &, parallel::distributed::Triangulation<3> &);
} // namespace micropolar
