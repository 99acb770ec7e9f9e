#pragma once

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <micropolar/continuum/parameters.h>
#include <micropolar/core/run_control.h>
#include <micropolar/core/summary.h>

namespace micropolar
{
  /**
   * Runs the job of a parsed and checked continuum scene: creates the output
   * folder, writes the parameters used, runs (one run or a convergence
   * study) and writes summary.json. Returns an ExitCode.
   */
  int run_continuum_job(const Parameters       &parameters,
                        const ParameterHandler &handler,
                        MPI_Comm                communicator,
                        Summary                *summary = nullptr);

  /**
   * Parses and checks what @p handler holds (after read_parameter_file, and
   * any changes made through it).
   */
  Parameters
  parse_and_check(ParameterHandler &handler, const std::string &file_name, bool resume = false);

  /// Reads, parses and checks a parameter file (all of it, mesh included).
  Parameters
  read_and_check(ParameterHandler &handler, const std::string &file_name, bool resume = false);
} // namespace micropolar
