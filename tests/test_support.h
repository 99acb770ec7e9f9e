#pragma once

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <micropolar/continuum/jobs.h>
#include <micropolar/core/parameter_file.h>
#include <micropolar/core/summary.h>

#include <map>
#include <string>
#include <vector>

namespace micropolar::testing
{
  /// A file of the source tree, e.g. source_path("prm/x.prm").
  std::string source_path(const std::string &relative);

  /**
   * Runs the scene of @p prm_file in-process with some entries changed
   * ("subsection/entry" -> value), writing into test_output/@p name, and
   * returns its summary. Progress and timings are switched off.
   */
  Summary run_scene(const std::string                        &prm_file,
                    const std::string                        &name,
                    const std::map<std::string, std::string> &changes      = {},
                    MPI_Comm                                  communicator = MPI_COMM_WORLD,
                    int                                      *exit_code    = nullptr);

  /// @p x with 17 significant digits (a parameter-file value that reads back exactly).
  std::string str(double x);

  /// The largest speed of the exact fast chute of
  /// prm/chute_fast_fluctuation.prm and its 3D variant (model.md 4.6): 2/3 B
  /// at the lid, with their theta 18 deg, mu 0.5, a 0.05, rho0 0.64 and g =
  /// T_e = rho_s = 1.
  double fast_chute_lid_speed();

  /// The whole text of a file (empty if it cannot be read).
  std::string read_text(const std::string &file_name);

  /// A profile CSV: its column header and its rows of numbers.
  struct Profile
  {
    std::string                      header;
    std::vector<std::vector<double>> rows;
  };
  Profile read_profile(const std::string &file_name);

  /// The column @p name of @p profile (fails the test if there is none).
  std::vector<double> column(const Profile &profile, const std::string &name);

  /// The profile_NNNN.csv of @p folder with the largest NNNN.
  std::string last_profile(const std::string &folder);

} // namespace micropolar::testing
