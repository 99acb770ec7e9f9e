#include <micropolar/core/input_error.h>

#include <sstream>

namespace micropolar
{
  InputError::InputError(const std::string &parameter,
                         const std::string &value,
                         const std::string &allowed)
    : std::runtime_error("invalid value '" + value + "' for parameter '" +
                         parameter + "'; allowed: " + allowed)
    , parameter_name(parameter)
  {}

  void require(const bool         condition,
               const std::string &parameter,
               const std::string &value,
               const std::string &allowed)
  {
    if (!condition)
      throw InputError(parameter, value, allowed);
  }

  std::string to_text(const double value)
  {
    std::ostringstream s;
    s.precision(12);
    s << value;
    return s.str();
  }
} // namespace micropolar
