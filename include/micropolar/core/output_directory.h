#pragma once

#include <deal.II/base/mpi.h>

#include <functional>
#include <string>
#include <vector>

namespace micropolar
{
  /**
   * The folder a run writes into, kept so that nothing a user had is lost
   * and it always holds one consistent run:
   * - a run writes into a staging folder, TARGET/.micropolar-run, and
   *   moves its files into TARGET only when it has ended (commit());
   * - TARGET/.micropolar-manifest lists the files a run moved in; the next
   *   run removes only those, never a file this program did not write;
   * - a file of the user's whose name a run writes (summary.json, ...)
   *   makes the folder unusable at parse time instead of being overwritten;
   * - a killed or interrupted run leaves the earlier result in TARGET and
   *   its own files and checkpoint in the staging folder, where --resume
   *   continues.
   * check() touches nothing; begin() and commit() run on rank 0.
   */
  class OutputDirectory
  {
  public:
    /// The staging folder of @p target.
    static std::string staging(const std::string &target);

    /// The checkpoint folder of a run into @p target (in its staging folder).
    static std::string checkpoint(const std::string &target);

    /**
     * Checks, without touching the file system, that a run can write
     * into @p target: it is a folder or can be created, it is writable, it
     * holds no file of someone else under a name a run writes, and it holds
     * no earlier run unless @p replace_existing. With @p resume a staging
     * folder with a checkpoint must exist.
     */
    static void check(const std::string &target, bool replace_existing, bool resume = false);

    /**
     * Creates @p target and an empty staging folder (kept as it is with
     * @p resume) and checks that a file can be written there; returns the
     * staging folder.
     */
    static std::string begin(const std::string &target, bool resume = false);

    /**
     * Moves the files of the staging folder (checkpoints removed) into
     * @p target, after removing the files of the earlier run its manifest
     * lists, and writes the new manifest.
     */
    static void commit(const std::string &target);

    /**
     * The end of a run with exit code @p code: commits its output on
     * success, and on failure only if @p target holds no earlier run (which
     * is kept otherwise, and the message says where the failed run is); an
     * interrupted run stays in the staging folder for --resume; an input
     * error found after begin() (by the mesh or the setup) leaves nothing:
     * its staging folder is removed (unless it holds a checkpoint), and @p
     * target too if that leaves it empty.
     */
    static void finish(const std::string &target, int code);

    /// True if @p target holds the output of an earlier run (a manifest).
    static bool has_earlier_run(const std::string &target);

    /// True for the names of files and folders a run writes at the top of its folder.
    static bool is_output_name(const std::string &name);
  };

  /**
   * Runs @p action on rank 0 of @p communicator and gives every rank its
   * outcome: an exception on rank 0 is thrown on every rank (an InputError
   * as an InputError), so no rank waits for one that has failed.
   */
  void on_rank_zero(MPI_Comm communicator, const std::function<void()> &action);
} // namespace micropolar
