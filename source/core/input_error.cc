#include <micropolar/core/input_error.h>

#include <sstream>

namespace micropolar
{
  InputError::InputError(const std::string &parameter,
                         const std::string &value,
                         const std::string &allowed)
      : std::runtime_error("invalid value '" + value + "' for parameter '" + parameter +
                           "'; allowed: " + allowed)
      , parameter_name(parameter)
  {
  }

  InputError::InputError(const std::string &parameter, const std::string &message, MessageTag)
      : std::runtime_error(message)
      , parameter_name(parameter)
  {
  }

  InputError InputError::with_message(const std::string &parameter, const std::string &message)
  {
    return InputError(parameter, message, MessageTag());
  }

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
