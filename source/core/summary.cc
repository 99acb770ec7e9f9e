#include <micropolar/core/summary.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace micropolar
{
  namespace
  {
    /// A number as JSON: null for NaN and infinities, which JSON cannot hold.
    nlohmann::json number(const double value)
    {
      return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
    }

    /// A JSON number, or NaN for null.
    double number_from(const nlohmann::json &value, const std::string &where)
    {
      if (value.is_null())
        return std::numeric_limits<double>::quiet_NaN();
      if (!value.is_number())
        throw std::runtime_error("summary.json: " + where + " is not a number");
      return value.get<double>();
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

  void Summary::add_warning(const std::string &text)
  {
    warning_list.push_back(text);
  }

  std::string Summary::to_json() const
  {
    nlohmann::json out = nlohmann::json::object();
    for (const auto &[key, value] : text_entries)
      out[key] = value;
    for (const auto &[key, value] : number_entries)
      out[key] = number(value);
    nlohmann::json &m = out["measures"] = nlohmann::json::object();
    for (const auto &[key, value] : measures)
      m[key] = number(value);
    for (const auto &[name, rows] : tables)
      {
        nlohmann::json &t = out[name] = nlohmann::json::array();
        for (const auto &row : rows)
          {
            nlohmann::json r = nlohmann::json::object();
            for (const auto &[column, value] : row)
              r[column] = number(value);
            t.push_back(r);
          }
      }
    if (!warning_list.empty())
      out["warnings"] = warning_list;
    // invalid UTF-8 in a message (a file name, say) is replaced, not fatal
    return out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  }

  Summary Summary::from_json(const std::string &text)
  {
    nlohmann::json in;
    try
      {
        in = nlohmann::json::parse(text);
      }
    catch (const nlohmann::json::parse_error &e)
      {
        throw std::runtime_error(std::string("summary.json: not JSON: ") + e.what());
      }
    if (!in.is_object())
      throw std::runtime_error("summary.json: not a JSON object");
    Summary summary;
    for (const auto &[key, value] : in.items())
      {
        if (key == "measures")
          {
            if (!value.is_object())
              throw std::runtime_error("summary.json: measures is not an object");
            for (const auto &[name, measure] : value.items())
              summary.measures[name] = number_from(measure, "measures/" + name);
          }
        else if (key == "warnings" && value.is_array())
          for (const auto &warning : value)
            summary.warning_list.push_back(warning.get<std::string>());
        else if (value.is_string())
          summary.text_entries[key] = value.get<std::string>();
        else if (value.is_number() || value.is_null())
          summary.number_entries[key] = number_from(value, key);
        else if (value.is_array())
          {
            auto &rows = summary.tables[key];
            for (const auto &row : value)
              {
                if (!row.is_object())
                  throw std::runtime_error("summary.json: a row of " + key + " is not an object");
                std::map<std::string, double> r;
                for (const auto &[column, cell] : row.items())
                  r[column] = number_from(cell, key + "/" + column);
                rows.push_back(r);
              }
          }
        else
          throw std::runtime_error("summary.json: entry " + key + " has an unknown type");
      }
    return summary;
  }

  Summary Summary::read(const std::string &file_name)
  {
    std::ifstream in(file_name);
    if (!in)
      throw std::runtime_error("cannot read " + file_name);
    std::ostringstream text;
    text << in.rdbuf();
    return from_json(text.str());
  }

  std::string Summary::text(const std::string &key) const
  {
    const auto it = text_entries.find(key);
    if (it == text_entries.end())
      throw std::out_of_range("no entry named " + key);
    return it->second;
  }

  double Summary::number_entry(const std::string &key) const
  {
    const auto it = number_entries.find(key);
    if (it == number_entries.end())
      throw std::out_of_range("no entry named " + key);
    return it->second;
  }

  void Summary::write(const std::string &file_name) const
  {
    write_file_atomically(file_name, to_json());
  }

  void write_file_atomically(const std::string &file_name, const std::string &content)
  {
    // the content goes to FILE.partial, renamed to FILE once complete: a
    // failed or killed write never leaves a truncated file under its name,
    // and a failed one leaves none at all
    const std::string temporary = file_name + ".partial";
    auto              failure   = [&](const std::string &what) {
      const std::string reason = std::strerror(errno);
      std::remove(temporary.c_str());
      return std::runtime_error("cannot write " + file_name + ": " + what + " (" + reason + ")");
    };
    errno = 0;
    {
      std::ofstream out(temporary, std::ios::binary);
      if (!out)
        throw failure("cannot create the file");
      out << content;
      out.flush();
      if (!out)
        throw failure("the write failed (disk full, or a file size limit)");
      out.close();
      if (!out)
        throw failure("the write failed (disk full, or a file size limit)");
    }
    if (std::rename(temporary.c_str(), file_name.c_str()) != 0)
      throw failure("cannot rename " + temporary);
  }
  std::string without_generation_date(const std::string &text)
  {
    std::istringstream lines(text);
    std::string        line, kept;
    while (std::getline(lines, line))
      if (line.find("This file was generated by the deal.II library") == std::string::npos)
        kept += line + '\n';
    return kept;
  }
} // namespace micropolar
