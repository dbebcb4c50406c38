// What main() prints of an error: one line of valid UTF-8, whatever the input held.
#pragma once

#include "micro/input_error.h"

#include <string>

namespace mhbs::app
{
  /// Length of the well-formed UTF-8 sequence at text[i] (1 to 4), or 0 where the
  /// bytes are not UTF-8: a stray continuation byte, an overlong form, a
  /// surrogate, a code point above U+10FFFF or a truncated sequence (the table of
  /// well-formed byte sequences, Unicode 15, section 3.9).
  inline std::size_t utf8_sequence_length(const std::string &text, std::size_t i)
  {
    const auto at = [&](std::size_t k) { return k < text.size() ? unsigned(static_cast<unsigned char>(text[k])) : 0u; };
    const unsigned b  = at(i);
    std::size_t    n  = 0;
    unsigned       lo = 0x80, hi = 0xbf; // the allowed range of the second byte
    if (b < 0x80)
      return 1;
    if (b >= 0xc2 && b <= 0xdf)
      n = 2;
    else if (b >= 0xe0 && b <= 0xef)
      n = 3, lo = b == 0xe0 ? 0xa0 : 0x80, hi = b == 0xed ? 0x9f : 0xbf;
    else if (b >= 0xf0 && b <= 0xf4)
      n = 4, lo = b == 0xf0 ? 0x90 : 0x80, hi = b == 0xf4 ? 0x8f : 0xbf;
    else
      return 0;
    if (at(i + 1) < lo || at(i + 1) > hi)
      return 0;
    for (std::size_t k = 2; k < n; ++k)
      if (at(i + k) < 0x80 || at(i + k) > 0xbf)
        return 0;
    return n;
  }

  /// `msg` as one line for the terminal: line breaks and tabs (deal.II traces)
  /// become spaces; control bytes, DEL and every byte outside well-formed UTF-8
  /// (a file name in another encoding) are written as \xNN, so the terminal gets
  /// valid UTF-8 and no control sequence.
  inline std::string one_line(std::string msg)
  {
    for (char &ch : msg)
      if (ch == '\n' || ch == '\r' || ch == '\t')
        ch = ' ';
    msg                     = escape_control_bytes(msg); // ASCII escapes: the UTF-8 pass below keeps them
    static const char hex[] = "0123456789abcdef";
    std::string       out;
    for (std::size_t i = 0; i < msg.size();)
      {
        const std::size_t n = utf8_sequence_length(msg, i);
        const auto        b = static_cast<unsigned char>(msg[i]);
        if (n == 0)
          out += {'\\', 'x', hex[b >> 4], hex[b & 15]};
        else
          out.append(msg, i, n);
        i += n == 0 ? 1 : n;
      }
    return out;
  }
} // namespace mhbs::app
