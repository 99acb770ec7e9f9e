#pragma once

#include <string>

namespace micropolar
{
  /**
   * The folder a run writes into. It is created only after all input has been
   * checked, so that bad input never creates or changes it. An existing
   * folder that holds the output of an earlier run is kept unless the
   * parameter file allows replacing it.
   */
  class OutputDirectory
  {
  public:
    /// Checks, without touching the file system, that @p path can be used.
    static void check(const std::string &path, bool replace_existing);

    /**
     * Creates @p path (and parents) and removes the files an earlier run
     * wrote there (solution*, profile_*, statistics.csv, summary.json,
     * parameters_used.prm); call only on rank 0, after check().
     */
    static void create(const std::string &path);
  };
} // namespace micropolar
