#include <deal.II/base/mpi.h>
#include <deal.II/distributed/solution_transfer.h>

#include <micropolar/continuum/problem.h>
#include <micropolar/core/summary.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace micropolar
{
  // A checkpoint folder holds p4est's mesh files ("mesh", "mesh_fixed.data",
  // "mesh.info"), the solution vectors attached to them by SolutionTransfer
  // (so a checkpoint is read back on the same mesh and partition, by the
  // same number of ranks or another) and "state.bin", the run loop's state
  // written by rank 0. It is written as FOLDER.partial and renamed to FOLDER
  // once complete, so a kill while writing leaves the earlier checkpoint.

  template <int dim>
  void MicropolarProblem<dim>::save_checkpoint(const std::string &folder, const std::string &state)
  {
    namespace fs              = std::filesystem;
    const std::string partial = folder + ".partial";
    const bool        rank0   = Utilities::MPI::this_mpi_process(mpi_communicator) == 0;
    if (rank0)
      {
        fs::remove_all(partial);
        fs::create_directories(partial);
      }
    MPI_Barrier(mpi_communicator);
    parallel::distributed::SolutionTransfer<dim, TrilinosWrappers::MPI::BlockVector> transfer(
      dof_handler);
    const std::vector<const TrilinosWrappers::MPI::BlockVector *> vectors = {
      &solution, &old_solution, &older_solution};
    transfer.prepare_for_serialization(vectors);
    triangulation.save(partial + "/mesh");
    if (rank0)
      {
        write_file_atomically(partial + "/state.bin", state);
        fs::remove_all(folder + ".old");
        if (fs::exists(folder))
          fs::rename(folder, folder + ".old");
        fs::rename(partial, folder);
        fs::remove_all(folder + ".old");
      }
    MPI_Barrier(mpi_communicator);
  }

  template <int dim>
  void MicropolarProblem<dim>::load_mesh(const std::string &folder)
  {
    TimerOutput::Scope scope(timer, "setup");
    make_coarse_mesh();
    triangulation.load(folder + "/mesh");
  }

  template <int dim>
  std::string MicropolarProblem<dim>::load_checkpoint(const std::string &folder)
  {
    parallel::distributed::SolutionTransfer<dim, TrilinosWrappers::MPI::BlockVector> transfer(
      dof_handler);
    std::vector<TrilinosWrappers::MPI::BlockVector> owned(3);
    for (auto &v : owned)
      v.reinit(owned_partitioning, mpi_communicator);
    std::vector<TrilinosWrappers::MPI::BlockVector *> pointers = {&owned[0], &owned[1], &owned[2]};
    transfer.deserialize(pointers);
    solution       = owned[0];
    old_solution   = owned[1];
    older_solution = owned[2];
    std::ifstream in(folder + "/state.bin", std::ios::binary);
    if (!in)
      throw std::runtime_error("cannot read the checkpoint file " + folder + "/state.bin");
    std::ostringstream state;
    state << in.rdbuf();
    return state.str();
  }

  template void MicropolarProblem<2>::save_checkpoint(const std::string &, const std::string &);
  template void MicropolarProblem<3>::save_checkpoint(const std::string &, const std::string &);
  template void MicropolarProblem<2>::load_mesh(const std::string &);
  template void MicropolarProblem<3>::load_mesh(const std::string &);
  template std::string MicropolarProblem<2>::load_checkpoint(const std::string &);
  template std::string MicropolarProblem<3>::load_checkpoint(const std::string &);
} // namespace micropolar
