// The text side of bad input, shared by the .prm reader (micro/parameter_set), the
// campaign table (fit/law_fits) and every message: one decimal-number syntax, one
// guarded file reader, one exact number format (to_string_exact, input_error.h).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace mhbs
{
  /// A finite decimal number: optional sign, digits with an optional '.', an
  /// optional exponent (e/E, optional sign, digits), nothing else — no hex, inf,
  /// nan, blanks or trailing text. False (and `value` untouched) otherwise, also
  /// when the number overflows a double.
  bool parse_decimal(std::string_view text, double &value);

  /// A decimal integer: optional '-', digits, within long. False otherwise.
  bool parse_integer(std::string_view text, long &value);

  /// Limits of read_text_lines().
  struct TextFileLimits
  {
    std::size_t max_bytes      = std::size_t(16) << 20; ///< 16 MiB
    std::size_t max_line_bytes = std::size_t(64) << 10; ///< 64 KiB
  };

  /// The lines of a text input file (`what` names it in messages, e.g. "parameter
  /// file"), line 1 first. Only regular files (a directory, device or FIFO is an
  /// error, and a FIFO is never opened), at most `limits.max_bytes`, lines of at
  /// most `limits.max_line_bytes`, no NUL bytes; a read error is an error. A UTF-8
  /// byte-order mark and the CR of CRLF line ends are removed. Throws InputError
  /// naming the file (and the line).
  std::vector<std::string> read_text_lines(const std::string &path, const std::string &what,
                                           const TextFileLimits &limits = {});
} // namespace mhbs
