#include <deal.II/base/utilities.h>

#include <micropolar/continuum/vtu_output.h>
#include <micropolar/core/summary.h>

#include <sstream>
#include <stdexcept>

namespace micropolar
{
  template <int dim>
  void write_solution_vtu(DataOut<dim>                                &data_out,
                          const std::string                           &directory,
                          const unsigned int                           index,
                          const double                                 time,
                          MPI_Comm                                     communicator,
                          std::vector<std::pair<double, std::string>> &records)
  {
    DataOutBase::VtkFlags flags;
    flags.time                = time;
    flags.cycle               = index;
    flags.print_date_and_time = false;
    data_out.set_flags(flags);
    std::string pvtu;
    try
      {
        pvtu =
          data_out.write_vtu_with_pvtu_record(directory + "/", "solution", index, communicator, 4);
      }
    catch (const std::exception &)
      {
        throw std::runtime_error("cannot write " + directory + "/solution_" +
                                 Utilities::int_to_string(index, 4) +
                                 ".*vtu (disk full, a file size limit, or the folder is gone)");
      }
    records.emplace_back(time, pvtu);
    if (Utilities::MPI::this_mpi_process(communicator) == 0)
      {
        std::ostringstream pvd;
        DataOutBase::write_pvd_record(pvd, records);
        write_file_atomically(directory + "/solution.pvd", without_generation_date(pvd.str()));
      }
  }

  template void write_solution_vtu<2>(DataOut<2> &,
                                      const std::string &,
                                      unsigned int,
                                      double,
                                      MPI_Comm,
                                      std::vector<std::pair<double, std::string>> &);
  template void write_solution_vtu<3>(DataOut<3> &,
                                      const std::string &,
                                      unsigned int,
                                      double,
                                      MPI_Comm,
                                      std::vector<std::pair<double, std::string>> &);
} // namespace micropolar
