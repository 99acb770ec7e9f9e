#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <micropolar/continuum/jobs.h>
#include <micropolar/core/input_error.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/coupling/calibration_job.h>
#include <micropolar/particles/bead_job.h>
#include <micropolar/particles/grain_job.h>
#include <micropolar/particles/particle_job.h>
#include <micropolar/particles/thermal_job.h>

#include <iostream>
#include <string>

namespace
{
  void print_usage(std::ostream &out)
  {
    out << "micropolar: granular flow as a micropolar (Cosserat) continuum\n"
           "\n"
           "usage:\n"
           "  micropolar FILE.prm                  run the scene of a parameter file\n"
           "  mpirun -np N micropolar FILE.prm     the same, distributed over N ranks\n"
           "  micropolar --check FILE.prm [...]    read and check files, run nothing\n"
           "  micropolar --resume FILE.prm         continue an interrupted or killed run from\n"
           "                                       its last checkpoint (same file, same result)\n"
           "  micropolar --print-parameters [particles|grains|thermal|beads|calibration]\n"
           "                                       every parameter with default and documentation\n"
           "                                       (of continuum, SDPD, dry-grain, non-isothermal\n"
           "                                       SDPD, magnetic-bead or calibration files)\n"
           "  micropolar --help                    this text\n"
           "\n"
           "A file with 'set module = particles' is a particle (SDPD) scene, one with\n"
           "'set module = grains' a dry-grain (DEM) scene, one with 'set module =\n"
           "thermal particles' a non-isothermal SDPD scene (doc/sdpd_thermal.md), one\n"
           "with 'set module = magnetic beads' paramagnetic beads in a Stokes fluid\n"
           "(doc/sdpd.md), one with 'set module = calibration' a particle-to-continuum\n"
           "calibration job (doc/coupling.md).\n"
           "Output goes to the folder of 'subsection output / set directory':\n"
           "VTU/PVTU + solution.pvd (ParaView), statistics.csv, parameters_used.prm,\n"
           "summary.json. Exit codes: 0 success, 1 internal error (also a file that\n"
           "cannot be written), 2 bad input, 3 numerical failure, 4 interrupted by\n"
           "SIGTERM/SIGINT (checkpoint written: --resume continues). See doc/user_guide.md.\n";
  }
} // namespace

int main(int argc, char **argv)
{
  using namespace micropolar;
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const MPI_Comm                           comm = MPI_COMM_WORLD;
  const bool rank0 = dealii::Utilities::MPI::this_mpi_process(comm) == 0;

  if (argc < 2)
    {
      if (rank0)
        print_usage(std::cerr);
      return exit_input_error;
    }
  const std::string first = argv[1];
  if (first == "--help" || first == "-h")
    {
      if (rank0)
        print_usage(std::cout);
      return exit_success;
    }
  if (first == "--print-parameters")
    {
      dealii::ParameterHandler handler;
      if (argc > 2 && std::string(argv[2]) == "particles")
        particles::ParticleParameters::declare(handler);
      else if (argc > 2 && std::string(argv[2]) == "grains")
        particles::GrainParameters::declare(handler);
      else if (argc > 2 && std::string(argv[2]) == "thermal")
        particles::ThermalParameters::declare(handler);
      else if (argc > 2 && std::string(argv[2]) == "beads")
        particles::BeadParameters::declare(handler);
      else if (argc > 2 && std::string(argv[2]) == "calibration")
        coupling::CalibrationParameters::declare(handler);
      else
        Parameters::declare(handler);
      if (rank0)
        handler.print_parameters(std::cout, dealii::ParameterHandler::PRM);
      return exit_success;
    }

  const bool               check_only = first == "--check";
  const bool               resume     = first == "--resume";
  std::vector<std::string> files;
  for (int i = check_only || resume ? 2 : 1; i < argc; ++i)
    files.emplace_back(argv[i]);
  if (files.empty() || (!check_only && files.size() > 1) || files[0].rfind("--", 0) == 0)
    {
      if (rank0)
        {
          std::cerr << "micropolar: unknown arguments\n\n";
          print_usage(std::cerr);
        }
      return exit_input_error;
    }

  Interruption::install();
  const bool several_ranks = dealii::Utilities::MPI::n_mpi_processes(comm) > 1;
  int        code          = exit_success;
  for (const auto &file : files)
    {
      try
        {
          dealii::ParameterHandler handler;
          const std::string        module = module_of(file);
          require(module == "continuum" || module == "particles" || module == "grains" ||
                    module == "thermal particles" || module == "magnetic beads" ||
                    module == "calibration",
                  "module",
                  module,
                  "continuum, particles, grains, thermal particles, magnetic beads, calibration");
          // a module's parameters, read and checked; then its run, unless --check
          auto check_or_run = [&](const auto &prm, const auto &run) {
            if (check_only)
              {
                if (rank0)
                  std::cout << file << ": ok" << std::endl;
                return;
              }
            code = run(prm);
          };
          if (module == "calibration")
            {
              // the states spread over the ranks, one grain run per rank at a time
              check_or_run(
                coupling::read_calibration_parameters(handler, file, resume),
                [&](const auto &prm) { return coupling::run_calibration_job(prm, comm); });
              continue;
            }
          if (module == "grains")
            {
              check_or_run(
                particles::read_grain_parameters(handler, file, resume),
                [&](const auto &prm) { return particles::run_grain_job(prm, handler, comm); });
              continue;
            }
          if (module == "thermal particles")
            {
              check_or_run(
                particles::read_thermal_parameters(handler, file, resume),
                [&](const auto &prm) { return particles::run_thermal_job(prm, handler, comm); });
              continue;
            }
          if (module == "magnetic beads")
            {
              check_or_run(
                particles::read_bead_parameters(handler, file, resume),
                [&](const auto &prm) { return particles::run_bead_job(prm, handler, comm); });
              continue;
            }
          if (module == "particles")
            {
              // one state runs on rank 0; several states spread over the ranks
              check_or_run(
                particles::read_particle_parameters(handler, file, resume),
                [&](const auto &prm) { return particles::run_particle_job(prm, handler, comm); });
              continue;
            }
          const Parameters prm = read_and_check(handler, file, resume);
          if (check_only)
            {
              if (rank0)
                std::cout << file << ": ok" << std::endl;
              continue;
            }
          code = run_continuum_job(prm, handler, comm);
        }
      catch (const InputError &e)
        {
          if (rank0)
            std::cerr << "micropolar: " << file << ": " << e.what() << std::endl;
          code = exit_input_error;
        }
      catch (const std::exception &e)
        {
          // an error that may have reached this rank alone (the collective
          // paths throw on every rank): report it from here and end every
          // rank, so none waits for this one forever
          std::cerr << "micropolar: " << file << ": " << e.what() << std::endl;
          code = exit_internal_error;
          if (several_ranks)
            MPI_Abort(comm, code);
        }
    }
  return code;
}
