#include <micropolar/core/summary.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace micropolar
{
  namespace
  {
    std::string quoted(const std::string &text)
    {
      std::string out = "\"";
      for (const char c : text)
        {
          if (c == '"' || c == '\\')
            out += '\\';
          if (c == '\n')
            {
              out += "\\n";
              continue;
            }
          out += c;
        }
      return out + "\"";
    }

    std::string number(const double value)
    {
      if (!std::isfinite(value))
        return "null";
      std::ostringstream s;
      s.precision(15);
      s << value;
      return s.str();
    }
  } // namespace

  void Summary::set(const std::string &key, const std::string &value)
  {
    text_entries[key] = value;
  }

  void Summary::set(const std::string &key, const double value)
  {
    number_entries[key] = value;
  }

  void Summary::set_measure(const std::string &name, const double value)
  {
    measures[name] = value;
  }

  void Summary::add_table_row(const std::string &table, const std::map<std::string, double> &row)
  {
    tables[table].push_back(row);
  }

  double Summary::measure(const std::string &name) const
  {
    const auto it = measures.find(name);
    if (it == measures.end())
      throw std::out_of_range("no measure named " + name);
    return it->second;
  }

  bool Summary::has_measure(const std::string &name) const
  {
    return measures.count(name) > 0;
  }

  std::vector<std::map<std::string, double>> Summary::table(const std::string &name) const
  {
    const auto it = tables.find(name);
    return it == tables.end() ? std::vector<std::map<std::string, double>>() : it->second;
  }

  std::string Summary::to_json() const
  {
    std::ostringstream out;
    out << "{\n";
    bool first     = true;
    auto separator = [&]() {
      if (!first)
        out << ",\n";
      first = false;
    };
    for (const auto &[key, value] : text_entries)
      {
        separator();
        out << "  " << quoted(key) << ": " << quoted(value);
      }
    for (const auto &[key, value] : number_entries)
      {
        separator();
        out << "  " << quoted(key) << ": " << number(value);
      }
    separator();
    out << "  \"measures\": {";
    bool first_measure = true;
    for (const auto &[key, value] : measures)
      {
        out << (first_measure ? "\n" : ",\n") << "    " << quoted(key) << ": " << number(value);
        first_measure = false;
      }
    out << (measures.empty() ? "}" : "\n  }");
    for (const auto &[name, rows] : tables)
      {
        separator();
        out << "  " << quoted(name) << ": [";
        for (std::size_t r = 0; r < rows.size(); ++r)
          {
            out << (r == 0 ? "\n" : ",\n") << "    {";
            bool first_column = true;
            for (const auto &[column, value] : rows[r])
              {
                out << (first_column ? "" : ", ") << quoted(column) << ": " << number(value);
                first_column = false;
              }
            out << "}";
          }
        out << (rows.empty() ? "]" : "\n  ]");
      }
    out << "\n}\n";
    return out.str();
  }

  void Summary::write(const std::string &file_name) const
  {
    write_file_atomically(file_name, to_json());
  }

  void write_file_atomically(const std::string &file_name, const std::string &content)
  {
    const std::string temporary = file_name + ".partial";
    {
      std::ofstream out(temporary);
      if (!out)
        throw std::runtime_error("cannot write file " + temporary);
      out << content;
      out.close();
      if (!out)
        throw std::runtime_error("error while writing file " + temporary);
    }
    if (std::rename(temporary.c_str(), file_name.c_str()) != 0)
      throw std::runtime_error("cannot rename " + temporary + " to " + file_name);
  }
} // namespace micropolar
