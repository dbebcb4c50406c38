// One exception type for every bad-input condition in mhbs.
// The program turns it into a one-line message and exit code 2 (SPEC §8).
#pragma once

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mhbs
{
  /// `text` with every control byte (newline, escape, bell, ...) and DEL written
  /// as \xNN: a message stays one line and an input file cannot drive the terminal.
  inline std::string escape_control_bytes(const std::string &text)
  {
    static const char hex[] = "0123456789abcdef";
    std::string       out;
    out.reserve(text.size());
    for (const char ch : text)
      {
        const auto b = static_cast<unsigned char>(ch);
        if (b < 0x20 || b == 0x7f)
          out += {'\\', 'x', hex[b >> 4], hex[b & 15]};
        else
          out += ch;
      }
    return out;
  }

  /// Bad input: names the parameter, the offending value and what is allowed.
  /// The message is always one line (control bytes escaped).
  class InputError : public std::runtime_error
  {
  public:
    InputError(const std::string &parameter, const std::string &value, const std::string &allowed)
      : std::runtime_error(escape_control_bytes(parameter + " = " + value + ": " + allowed))
      , parameter_(parameter)
    {}

    /// A free-form one-line message (missing file, unreadable line, ...).
    explicit InputError(const std::string &message)
      : std::runtime_error(escape_control_bytes(message))
    {}

    const std::string &parameter() const { return parameter_; }

  private:
    std::string parameter_;
  };

  /// The shortest text that reads back as exactly `v`: plain decimals for
  /// 1e-5 <= |v| < 1e16 ("2900000", "2899999.9999", "0.2000001"), else the
  /// exponent form ("1e-300").
  inline std::string to_string_exact(double v)
  {
    char       buf[64];
    const auto a      = std::abs(v);
    const auto format = v == 0 || !std::isfinite(v) || (a >= 1e-5 && a < 1e16) ? std::chars_format::fixed
                                                                               : std::chars_format::scientific;
    const auto r      = std::to_chars(buf, buf + sizeof buf, v, format);
    return std::string(buf, r.ptr);
  }

  /// The one check of a specification field: InputError(name, v, allowed) unless ok.
  inline void require(bool ok, const std::string &name, double v, const std::string &allowed)
  {
    if (!ok)
      throw InputError(name, to_string_exact(v), allowed);
  }
} // namespace mhbs
