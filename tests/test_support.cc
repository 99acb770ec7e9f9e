#include "test_support.h"

#include <micropolar/continuum/parameters.h>

#include <filesystem>

namespace micropolar::testing
{
  std::string source_path(const std::string &relative)
  {
    return std::string(MICROPOLAR_SOURCE_DIR) + "/" + relative;
  }

  void
  set_entry(dealii::ParameterHandler &handler, const std::string &path, const std::string &value)
  {
    const auto parts = split_list(path, '/');
    for (std::size_t i = 0; i + 1 < parts.size(); ++i)
      handler.enter_subsection(parts[i]);
    handler.set(parts.back(), value);
    for (std::size_t i = 0; i + 1 < parts.size(); ++i)
      handler.leave_subsection();
  }

  Summary run_scene(const std::string                        &prm_file,
                    const std::string                        &name,
                    const std::map<std::string, std::string> &changes,
                    MPI_Comm                                  communicator,
                    int                                      *exit_code)
  {
    dealii::ParameterHandler handler;
    Parameters::declare(handler);
    read_parameter_file(handler, source_path(prm_file));
    set_entry(handler, "output/directory", "test_output/" + name);
    set_entry(handler, "output/progress", "false");
    set_entry(handler, "output/print timings", "false");
    for (const auto &[path, value] : changes)
      set_entry(handler, path, value);
    const Parameters prm = parse_and_check(handler, source_path(prm_file));
    Summary          summary;
    const int        code = run_continuum_job(prm, handler, communicator, &summary);
    if (exit_code)
      *exit_code = code;
    return summary;
  }
} // namespace micropolar::testing
