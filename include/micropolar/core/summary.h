#pragma once

#include <map>
#include <string>
#include <vector>

namespace micropolar
{
  /**
   * The machine-readable result of a run, written as summary.json: the scene,
   * its status, wall time, problem size, a flat object of named measures and
   * optional tables (a list of rows of named numbers, e.g. one per
   * refinement cycle). Written atomically: a reader never sees half a file.
   */
  class Summary
  {
  public:
    void set(const std::string &key, const std::string &value);
    void set(const std::string &key, double value);
    void set_measure(const std::string &name, double value);
    void add_table_row(const std::string &table, const std::map<std::string, double> &row);

    double measure(const std::string &name) const;
    bool   has_measure(const std::string &name) const;

    /// All measures by name.
    const std::map<std::string, double> &all_measures() const { return measures; }

    /// The rows of table @p name (empty if there is none).
    std::vector<std::map<std::string, double>> table(const std::string &name) const;

    std::string to_json() const;

    /// Writes to @p file_name through a temporary file and a rename.
    void write(const std::string &file_name) const;

  private:
    std::map<std::string, std::string>                                text_entries;
    std::map<std::string, double>                                     number_entries;
    std::map<std::string, double>                                     measures;
    std::map<std::string, std::vector<std::map<std::string, double>>> tables;
  };

  /// Writes @p content to @p file_name through a temporary file and a rename.
  void write_file_atomically(const std::string &file_name, const std::string &content);
} // namespace micropolar
