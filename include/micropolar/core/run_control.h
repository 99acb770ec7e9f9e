#pragma once

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <chrono>
#include <set>
#include <string>

namespace micropolar
{
  /// Exit codes of the micropolar executable.
  enum ExitCode
  {
    exit_success           = 0,
    exit_internal_error    = 1, ///< also a file that cannot be written
    exit_input_error       = 2,
    exit_numerical_failure = 3,
    exit_interrupted       = 4 ///< SIGTERM/SIGINT: checkpoint written, --resume continues
  };

  /**
   * SIGTERM and SIGINT as a request to stop cleanly: the handlers only set
   * a flag; the time loops look at it after each step, write a checkpoint
   * and a summary with status "interrupted" and end with exit code 4.
   */
  class Interruption
  {
  public:
    /// Installs the handlers (once, in main).
    static void install();

    /// True once a signal has arrived in this process.
    static bool requested();

    /// True on every rank of @p communicator once a signal has arrived on any (collective).
    static bool requested(MPI_Comm communicator);

    /// The name of the signal that arrived ("SIGTERM", "SIGINT") or "".
    static std::string signal_name();
  };

  /**
   * When a run writes its checkpoint (subsection 'checkpoint', the same in
   * every module): every N steps, every T seconds of wall time, on
   * SIGTERM/SIGINT, and whether this run continues from the last one
   * (the command-line flag --resume).
   */
  struct CheckpointSettings
  {
    unsigned int interval_steps   = 0;    ///< 0: not by step count
    double       interval_seconds = 600.; ///< 0: not by wall time
    bool         resume           = false;

    static void declare(dealii::ParameterHandler &prm);
    void        parse(dealii::ParameterHandler &prm);

    /// True if a checkpoint is due after @p step, @p last the time of the last one.
    bool due(unsigned long step, std::chrono::steady_clock::time_point last) const;
  };

  /// The parameters of @p handler as text, one 'section/entry = value' per line.
  std::string parameter_record(const dealii::ParameterHandler &handler);

  /**
   * Refuses (InputError naming the first entry that differs) to resume a
   * run whose parameters are not those of its checkpoint, @p saved and
   * @p current records of parameter_record(); entries in @p free (output
   * and performance settings that do not change the result) may differ.
   */
  void require_same_parameters(const std::string           &saved,
                               const std::string           &current,
                               const std::set<std::string> &free);
} // namespace micropolar
