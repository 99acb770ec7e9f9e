#pragma once

#include <deal.II/base/parameter_handler.h>

#include <string>
#include <vector>

namespace micropolar
{
  /// @p text without leading and trailing white space.
  std::string trim(const std::string &text);

  /// The non-empty, trimmed items of @p text between @p separator.
  std::vector<std::string> split_list(const std::string &text, char separator);

  /// @p text as a number; InputError naming @p parameter if it is not one.
  double parse_number(const std::string &text, const std::string &parameter);

  /// @p text as an integer in [min, max]; InputError naming @p parameter otherwise.
  unsigned long parse_count(const std::string &text,
                            const std::string &parameter,
                            unsigned long      min,
                            unsigned long      max);

  /// The entry @p entry of the current subsection of @p prm as a number;
  /// messages name it as @p path + @p entry ("time stepping/time step").
  double
  get_number(dealii::ParameterHandler &prm, const std::string &path, const std::string &entry);

  /// The same, and > 0 (InputError naming the entry otherwise).
  double
  get_positive(dealii::ParameterHandler &prm, const std::string &path, const std::string &entry);

  /// The same, and in the open interval (0, 1).
  double
  get_fraction(dealii::ParameterHandler &prm, const std::string &path, const std::string &entry);

  /// Checks the top-level 'module' entry is @p module (InputError with
  /// @p what as the allowed value otherwise) and returns 'dimension' (2 or 3).
  unsigned int read_module_and_dimension(dealii::ParameterHandler &prm,
                                         const std::string        &module,
                                         const std::string        &what);

  /// The entry as a name: any text without control characters (it goes
  /// into summary.json and file names); InputError naming it otherwise.
  std::string
  get_name(dealii::ParameterHandler &prm, const std::string &path, const std::string &entry);

  /// The entry as an integer in [min, max].
  unsigned long get_count(dealii::ParameterHandler &prm,
                          const std::string        &path,
                          const std::string        &entry,
                          unsigned long             min,
                          unsigned long             max);

  /**
   * Reads @p file_name into @p prm. 'include' lines are resolved relative
   * to the folder of the file that has them (also in included files);
   * deal.II's parse errors become InputError naming the file and line of
   * the original text.
   */
  void read_parameter_file(dealii::ParameterHandler &prm, const std::string &file_name);

  /// Sets the entry of @p path ("subsection/.../entry") to @p value in @p prm.
  void set_entry(dealii::ParameterHandler &prm, const std::string &path, const std::string &value);

  /**
   * The module a parameter file runs: the value of its top-level
   * 'set module = ...' (includes followed), "continuum" if it has none.
   * Throws InputError for a missing file.
   */
  std::string module_of(const std::string &file_name);
} // namespace micropolar
