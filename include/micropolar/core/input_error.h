#pragma once

#include <stdexcept>
#include <string>

namespace micropolar
{
  /**
   * An error in the user's input: a parameter out of range, an unknown name,
   * a missing or unparsable file. It names the parameter (or file), the value
   * found and what is allowed, so that the message alone tells the user what
   * to change. Thrown before any computation or output happens.
   */
  class InputError : public std::runtime_error
  {
  public:
    InputError(const std::string &parameter, const std::string &value, const std::string &allowed);

    /// An error that is not about one value, with its own full message.
    static InputError with_message(const std::string &parameter, const std::string &message);

    /// The full path of the offending parameter, e.g. "material/grain radius".
    const std::string &parameter() const { return parameter_name; }

  private:
    struct MessageTag
    {
    };
    InputError(const std::string &parameter, const std::string &message, MessageTag);
    std::string parameter_name;
  };

  /// Throws InputError(parameter, value, allowed) unless @p condition holds.
  void require(bool               condition,
               const std::string &parameter,
               const std::string &value,
               const std::string &allowed);

  /// Formats a number for a message.
  std::string to_text(double value);
} // namespace micropolar
