// One exception type for every bad-input condition in mhbs.
// The program turns it into a one-line message and exit code 2 (SPEC §8).
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace mhbs
{
  /// Bad input: names the parameter, the offending value and what is allowed.
  class InputError : public std::runtime_error
  {
  public:
    InputError(const std::string &parameter,
               const std::string &value,
               const std::string &allowed)
      : std::runtime_error(parameter + " = " + value + ": " + allowed)
      , parameter_(parameter)
    {}

    /// A free-form one-line message (missing file, unreadable line, ...).
    explicit InputError(const std::string &message)
      : std::runtime_error(message)
    {}

    const std::string &parameter() const { return parameter_; }

  private:
    std::string parameter_;
  };

  /// Formats a double with enough digits to be read back exactly.
  inline std::string to_string_exact(double v)
  {
    std::ostringstream s;
    s.precision(10);
    s << v;
    return s.str();
  }
} // namespace mhbs
