#include <micropolar/core/input_error.h>
#include <micropolar/core/parameter_file.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace micropolar
{
  using namespace dealii;

  std::string trim(const std::string &text)
  {
    const auto first = text.find_first_not_of(" \t\r\n");
    if (first == std::string::npos)
      return "";
    const auto last = text.find_last_not_of(" \t\r\n");
    return text.substr(first, last - first + 1);
  }

  double parse_number(const std::string &text, const std::string &parameter)
  {
    const std::string t = trim(text);
    try
      {
        std::size_t  used  = 0;
        const double value = std::stod(t, &used);
        if (used == t.size() && std::isfinite(value))
          return value;
      }
    catch (const std::exception &)
      {
      }
    throw InputError(parameter, t, "a number");
  }

  unsigned long parse_count(const std::string  &text,
                            const std::string  &parameter,
                            const unsigned long min,
                            const unsigned long max)
  {
    const std::string t = trim(text);
    try
      {
        std::size_t         used  = 0;
        const unsigned long value = std::stoul(t, &used);
        if (used == t.size() && value >= min && value <= max && t[0] != '-')
          return value;
      }
    catch (const std::exception &)
      {
      }
    throw InputError(
      parameter, t, "an integer from " + std::to_string(min) + " to " + std::to_string(max));
  }

  double
  get_number(dealii::ParameterHandler &prm, const std::string &path, const std::string &entry)
  {
    return parse_number(prm.get(entry), path + entry);
  }

  double
  get_positive(dealii::ParameterHandler &prm, const std::string &path, const std::string &entry)
  {
    const double value = get_number(prm, path, entry);
    require(value > 0, path + entry, trim(prm.get(entry)), "a number > 0");
    return value;
  }

  double
  get_fraction(dealii::ParameterHandler &prm, const std::string &path, const std::string &entry)
  {
    const double value = get_number(prm, path, entry);
    require(value > 0 && value < 1, path + entry, trim(prm.get(entry)), "a number in (0, 1)");
    return value;
  }

  unsigned int read_module_and_dimension(dealii::ParameterHandler &prm,
                                         const std::string        &module,
                                         const std::string        &what)
  {
    require(trim(prm.get("module")) == module, "module", prm.get("module"), what);
    return get_count(prm, "", "dimension", 2, 3);
  }

  std::string
  get_name(dealii::ParameterHandler &prm, const std::string &path, const std::string &entry)
  {
    const std::string name = prm.get(entry);
    require(std::none_of(name.begin(),
                         name.end(),
                         [](const char c) { return std::iscntrl(static_cast<unsigned char>(c)); }),
            path + entry,
            "(a name with control characters)",
            "a name without control characters");
    return name;
  }

  unsigned long get_count(dealii::ParameterHandler &prm,
                          const std::string        &path,
                          const std::string        &entry,
                          const unsigned long       min,
                          const unsigned long       max)
  {
    return parse_count(prm.get(entry), path + entry, min, max);
  }

  std::vector<std::string> split_list(const std::string &text, const char separator)
  {
    std::vector<std::string> parts;
    std::stringstream        stream(text);
    std::string              item;
    while (std::getline(stream, item, separator))
      if (!trim(item).empty())
        parts.push_back(trim(item));
    return parts;
  }

  namespace
  {
    /// InputError unless @p file is a readable regular file (not a folder,
    /// not a device such as /dev/null).
    void require_regular_file(const std::filesystem::path &file, const std::string &allowed)
    {
      std::error_code error;
      require(std::filesystem::is_regular_file(file, error) && std::ifstream(file).good(),
              "parameter file",
              file.string(),
              allowed);
    }

    /// @p line without its comment (deal.II's syntax: from an unescaped '#').
    std::string strip_comment(const std::string &line)
    {
      std::string uncommented;
      for (std::size_t i = 0; i < line.size(); ++i)
        {
          if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '#')
            {
              uncommented += '#';
              ++i;
              continue;
            }
          if (line[i] == '#')
            break;
          uncommented += line[i];
        }
      return uncommented;
    }

    /// Where a line of an expanded parameter file came from.
    struct LineOrigin
    {
      std::string  file;
      unsigned int line;
    };

    /**
     * Appends the lines of @p file to @p text, each 'include' line replaced
     * by the file it names, resolved relative to the folder of the file
     * that names it (recursively; at most 16 levels).
     */
    void expand_includes(const std::filesystem::path &file,
                         std::string                 &text,
                         std::vector<LineOrigin>     &origins,
                         const unsigned int           depth)
    {
      std::ifstream in(file);
      std::string   line;
      unsigned int  number = 0;
      while (std::getline(in, line))
        {
          ++number;
          const std::string stripped = trim(line);
          const bool        is_include =
            (stripped.rfind("include", 0) == 0 || stripped.rfind("INCLUDE", 0) == 0) &&
            stripped.size() > 7 && (stripped[7] == ' ' || stripped[7] == '\t');
          if (!is_include)
            {
              // a file name given relative to the file that names it
              // ('set mesh file = ...') is made absolute here, where that
              // file is known: an included scene finds its own mesh
              const std::string entry = trim(strip_comment(stripped));
              const auto        eq    = entry.find('=');
              if (entry.rfind("set", 0) == 0 && eq != std::string::npos &&
                  trim(entry.substr(3, eq - 3)) == "mesh file")
                {
                  const std::string value = trim(entry.substr(eq + 1));
                  if (!value.empty() && std::filesystem::path(value).is_relative())
                    line = "set mesh file = " + (file.parent_path() / value).string();
                }
              text += line + '\n';
              origins.push_back({file.string(), number});
              continue;
            }
          const std::string           name     = trim(stripped.substr(8));
          const std::filesystem::path included = std::filesystem::path(name).is_absolute()
                                                   ? std::filesystem::path(name)
                                                   : file.parent_path() / name;
          const std::string           where    = file.string() + ", line " + std::to_string(number);
          require_regular_file(included,
                               "an existing, readable file (included from " + where + ")");
          require(depth < 16,
                  "parameter file",
                  name,
                  "at most 16 levels of 'include' (included from " + where + ")");
          expand_includes(included, text, origins, depth + 1);
        }
    }
  } // namespace

  void read_parameter_file(ParameterHandler &prm, const std::string &file_name)
  {
    require_regular_file(file_name, "an existing, readable parameter file");
    // 'include' lines are resolved relative to the folder of the file that
    // has them; messages name the file and line of the original text
    std::string             text;
    std::vector<LineOrigin> origins;
    expand_includes(std::filesystem::absolute(file_name), text, origins, 0);
    {
      // an empty file (or one of comments only) would run the built-in
      // defaults: a scene must set something
      std::istringstream lines(text);
      std::string        line;
      bool               has_entry = false;
      while (!has_entry && std::getline(lines, line))
        has_entry = !trim(strip_comment(line)).empty();
      require(has_entry,
              "parameter file",
              file_name,
              "a parameter file with at least one 'set' or 'subsection' line (it is empty or "
              "holds only comments)");
    }
    {
      // 'subsection' and 'end' must pair up; deal.II's own message names
      // neither the file nor the line
      std::istringstream        lines(text);
      std::string               line;
      std::vector<unsigned int> open;
      for (unsigned int n = 0; std::getline(lines, line); ++n)
        {
          const std::string t = trim(strip_comment(line));
          if (t.rfind("subsection", 0) == 0 && (t.size() == 10 || std::isspace(t[10])))
            open.push_back(n);
          else if (t == "end")
            {
              require(!open.empty(),
                      "parameter file",
                      origins[n].file + ", line " + std::to_string(origins[n].line),
                      "an 'end' that closes a 'subsection' (this one closes none)");
              open.pop_back();
            }
        }
      if (!open.empty())
        {
          const LineOrigin &o = origins[open.back()];
          throw InputError("parameter file",
                           o.file + ", line " + std::to_string(o.line),
                           "a 'subsection' closed by an 'end' (this one is never closed)");
        }
    }
    try
      {
        prm.parse_input_from_string(text, "", false);
      }
    catch (const std::exception &e)
      {
        // deal.II's message names the line and the entry; keep its
        // "Additional information" part, without the stack trace, and name
        // the line of the original file
        std::string text = e.what();
        const auto  pos  = text.find("Additional information:");
        if (pos != std::string::npos)
          text = text.substr(pos + 23);
        const auto end = text.find("Stacktrace");
        if (end != std::string::npos)
          text = text.substr(0, end);
        std::string flat;
        for (const char c : text)
          if (!((c == ' ' || c == '\n') && (flat.empty() || flat.back() == ' ')))
            flat += (c == '\n' ? ' ' : c);
        flat = trim(flat);
        // "Line <N> of file <input string>: ..." (9.4 drops the '>' in some
        // messages) becomes "line M of FILE: ..." of the user's own file
        const auto line_pos = flat.find("Line <");
        if (line_pos != std::string::npos)
          {
            const auto close = flat.find('>', line_pos);
            const auto name  = flat.find("input string", close + 1);
            const auto colon = name == std::string::npos ? name : flat.find(':', name);
            try
              {
                const unsigned int n = std::stoul(flat.substr(line_pos + 6, close - line_pos - 6));
                if (n >= 1 && n <= origins.size() && colon != std::string::npos)
                  flat = flat.substr(0, line_pos) + "line " + std::to_string(origins[n - 1].line) +
                         " of " + origins[n - 1].file + flat.substr(colon);
              }
            catch (const std::exception &)
              {
              }
          }
        throw InputError::with_message(
          "parameter file",
          "cannot read parameter file " + file_name + ": " + flat +
            " (micropolar --print-parameters lists every entry with its "
            "default and documentation)");
      }
  }
  std::string module_of(const std::string &file_name)
  {
    require_regular_file(file_name, "an existing, readable parameter file");
    std::string             text;
    std::vector<LineOrigin> origins;
    expand_includes(std::filesystem::absolute(file_name), text, origins, 0);
    std::istringstream lines(text);
    std::string        line, module = "continuum";
    int                depth = 0;
    while (std::getline(lines, line))
      {
        const std::string t = trim(strip_comment(line));
        if (t.rfind("subsection", 0) == 0)
          ++depth;
        else if (t == "end")
          --depth;
        else if (depth == 0 && t.rfind("set", 0) == 0)
          {
            const auto eq = t.find('=');
            if (eq != std::string::npos && trim(t.substr(3, eq - 3)) == "module")
              module = trim(t.substr(eq + 1));
          }
      }
    return module;
  }

  void set_entry(dealii::ParameterHandler &prm, const std::string &path, const std::string &value)
  {
    const auto parts = split_list(path, '/');
    for (std::size_t i = 0; i + 1 < parts.size(); ++i)
      prm.enter_subsection(parts[i]);
    prm.set(parts.back(), value);
    for (std::size_t i = 0; i + 1 < parts.size(); ++i)
      prm.leave_subsection();
  }
} // namespace micropolar
