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
   * refinement cycle), and warnings (text) when a run succeeded in a way
   * the user should know of. Written and read with nlohmann::json; written
   * atomically: a reader never sees half a file.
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

    /// Adds a warning (summary.json "warnings": a list of texts).
    void add_warning(const std::string &text);

    const std::vector<std::string> &warnings() const { return warning_list; }

    /// The text entry @p key ("status", "scene"...); throws if there is none.
    std::string text(const std::string &key) const;

    /// The top-level number entry @p key; throws if there is none.
    double number_entry(const std::string &key) const;

    /// All text entries and all top-level number entries by name.
    const std::map<std::string, std::string> &all_texts() const { return text_entries; }
    const std::map<std::string, double>      &all_numbers() const { return number_entries; }

    /// All tables by name.
    const std::map<std::string, std::vector<std::map<std::string, double>>> &all_tables() const
    {
      return tables;
    }

    std::string to_json() const;

    /// The summary of a JSON text as to_json() writes it (null reads as NaN);
    /// throws std::runtime_error naming what is wrong.
    static Summary from_json(const std::string &text);

    /// The summary in the file @p file_name.
    static Summary read(const std::string &file_name);

    /// Writes to @p file_name through a temporary file and a rename.
    void write(const std::string &file_name) const;

  private:
    std::map<std::string, std::string>                                text_entries;
    std::map<std::string, double>                                     number_entries;
    std::map<std::string, double>                                     measures;
    std::map<std::string, std::vector<std::map<std::string, double>>> tables;
    std::vector<std::string>                                          warning_list;
  };

  /// Writes @p content to @p file_name through a temporary file and a rename.
  /// @p text of a VTK/PVD file without deal.II's line of the date and time
  /// of writing, so that the same results give the same bytes.
  std::string without_generation_date(const std::string &text);

  void write_file_atomically(const std::string &file_name, const std::string &content);
} // namespace micropolar
