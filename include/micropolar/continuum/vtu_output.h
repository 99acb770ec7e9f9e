#pragma once

#include <deal.II/base/mpi.h>
#include <deal.II/numerics/data_out.h>

#include <string>
#include <utility>
#include <vector>

namespace micropolar
{
  using namespace dealii;

  /**
   * The VTU output of every continuum problem: writes the patches of
   * @p data_out (built already) as DIR/solution_INDEX.*.vtu with its .pvtu
   * record, without deal.II's date line (a resumed run writes the same
   * bytes), appends (time, pvtu) to @p records and rewrites
   * DIR/solution.pvd on rank 0. A failed write names the files (deal.II's
   * message carries a stack trace).
   */
  template <int dim>
  void write_solution_vtu(DataOut<dim>                                &data_out,
                          const std::string                           &directory,
                          unsigned int                                 index,
                          double                                       time,
                          MPI_Comm                                     communicator,
                          std::vector<std::pair<double, std::string>> &records);
} // namespace micropolar
