// Compares a run's summary.json with a stored one, the way ASPECT's tests
// compare screen output with numdiff: every number of the stored file
// (top-level entries, measures, table cells) must be present and agree,
//   |new - stored| <= max(absolute, relative * max(|new|, |stored|)),
// every text entry must be equal (except the parameter file's path), and
// the status must be the same. Timings, rates and memory (names ending in
// _s, per_second, _mb, and their _standard_error) are skipped,
// and so are the names given after the tolerances.
//   compare_summary STORED.json NEW.json RELATIVE ABSOLUTE [IGNORED...]
#include <micropolar/core/summary.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <set>
#include <string>

using micropolar::Summary;

namespace
{
  bool ends_with(const std::string &name, const std::string &end)
  {
    return name.size() >= end.size() &&
           name.compare(name.size() - end.size(), end.size(), end) == 0;
  }

  /// Measures of the machine, not of the result: timings, rates, memory.
  bool is_timing(const std::string &name)
  {
    // also their standard errors over the states of a multi-state job
    const std::string suffix = "_standard_error";
    if (ends_with(name, suffix))
      return is_timing(name.substr(0, name.size() - suffix.size()));
    return ends_with(name, "_s") || ends_with(name, "per_second") || ends_with(name, "_mb");
  }
} // namespace

int main(int argc, char **argv)
{
  if (argc < 5)
    {
      std::cerr << "usage: compare_summary STORED.json NEW.json RELATIVE ABSOLUTE [IGNORED...]\n";
      return 2;
    }
  Summary stored, actual;
  try
    {
      stored = Summary::read(argv[1]);
      actual = Summary::read(argv[2]);
    }
  catch (const std::exception &e)
    {
      std::cerr << "compare_summary: " << e.what() << '\n';
      return 1;
    }
  const double          relative = std::stod(argv[3]), absolute = std::stod(argv[4]);
  std::set<std::string> ignored(argv + 5, argv + argc);
  unsigned int          compared = 0, failed = 0;
  double                worst = 0.;
  std::string           worst_name;

  auto check =
    [&](const std::string &name, const double expected, const bool present, const double value) {
      if (is_timing(name) || ignored.count(name.substr(name.rfind('/') + 1)))
        return;
      ++compared;
      if (!present)
        {
          std::cout << "missing: " << name << '\n';
          ++failed;
          return;
        }
      if (std::isnan(expected) && std::isnan(value))
        return;
      const double difference = std::abs(value - expected);
      const double scale      = std::max(std::abs(value), std::abs(expected));
      const double allowed    = std::max(absolute, relative * scale);
      if (scale > 0. && difference / scale > worst)
        {
          worst      = difference / scale;
          worst_name = name;
        }
      if (!(difference <= allowed))
        {
          std::cout.precision(17);
          std::cout << "differs: " << name << " stored " << expected << " new " << value
                    << " (difference " << difference << ", allowed " << allowed << ")\n";
          ++failed;
        }
    };

  for (const auto &[key, text] : stored.all_texts())
    {
      if (key == "parameter_file" || key == "output_directory")
        continue;
      ++compared;
      const auto it = actual.all_texts().find(key);
      if (it == actual.all_texts().end() || it->second != text)
        {
          std::cout << "differs: " << key << " stored \"" << text << "\" new \""
                    << (it == actual.all_texts().end() ? "(missing)" : it->second) << "\"\n";
          ++failed;
        }
    }
  for (const auto &[key, value] : stored.all_numbers())
    {
      const auto it = actual.all_numbers().find(key);
      check(key,
            value,
            it != actual.all_numbers().end(),
            it == actual.all_numbers().end() ? 0. : it->second);
    }
  for (const auto &[key, value] : stored.all_measures())
    {
      const bool present = actual.has_measure(key);
      check("measures/" + key, value, present, present ? actual.measure(key) : 0.);
    }
  for (const auto &[table, rows] : stored.all_tables())
    {
      const auto new_rows = actual.table(table);
      if (new_rows.size() != rows.size())
        {
          std::cout << "differs: table " << table << " has " << new_rows.size() << " rows, stored "
                    << rows.size() << '\n';
          ++failed;
          continue;
        }
      for (std::size_t r = 0; r < rows.size(); ++r)
        for (const auto &[column, value] : rows[r])
          {
            const auto it = new_rows[r].find(column);
            check(table + "/" + std::to_string(r) + "/" + column,
                  value,
                  it != new_rows[r].end(),
                  it == new_rows[r].end() ? 0. : it->second);
          }
    }
  std::cout << compared << " values compared, " << failed << " differ; largest relative difference "
            << worst << (worst_name.empty() ? "" : " (" + worst_name + ")") << '\n';
  return failed == 0 && compared > 0 ? 0 : 1;
}
