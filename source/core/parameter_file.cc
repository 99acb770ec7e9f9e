#include <micropolar/core/input_error.h>
#include <micropolar/core/parameter_file.h>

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
              text += line + '\n';
              origins.push_back({file.string(), number});
              continue;
            }
          const std::string           name     = trim(stripped.substr(8));
          const std::filesystem::path included = std::filesystem::path(name).is_absolute()
                                                   ? std::filesystem::path(name)
                                                   : file.parent_path() / name;
          const std::string           where    = file.string() + ", line " + std::to_string(number);
          require(std::ifstream(included).good(),
                  "parameter file",
                  name,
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
    {
      std::ifstream in(file_name);
      require(
        static_cast<bool>(in), "parameter file", file_name, "an existing, readable parameter file");
    }
    // 'include' lines are resolved relative to the folder of the file that
    // has them; messages name the file and line of the original text
    std::string             text;
    std::vector<LineOrigin> origins;
    expand_includes(std::filesystem::absolute(file_name), text, origins, 0);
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
        flat                = trim(flat);
        const auto line_pos = flat.find("Line <");
        if (line_pos != std::string::npos)
          {
            const auto close = flat.find('>', line_pos);
            const auto colon = flat.find(">:", close + 1);
            try
              {
                const unsigned int n = std::stoul(flat.substr(line_pos + 6, close - line_pos - 6));
                if (n >= 1 && n <= origins.size() && colon != std::string::npos)
                  flat = flat.substr(0, line_pos) + "line " + std::to_string(origins[n - 1].line) +
                         " of " + origins[n - 1].file + flat.substr(colon + 1);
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
    require(static_cast<bool>(std::ifstream(file_name)),
            "parameter file",
            file_name,
            "an existing, readable parameter file");
    std::string             text;
    std::vector<LineOrigin> origins;
    expand_includes(std::filesystem::absolute(file_name), text, origins, 0);
    std::istringstream lines(text);
    std::string        line, module = "continuum";
    int                depth = 0;
    while (std::getline(lines, line))
      {
        // deal.II's syntax: a comment runs from an unescaped '#' to the end of the line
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
        const std::string t = trim(uncommented);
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
} // namespace micropolar
