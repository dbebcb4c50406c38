#include "micro/input_text.h"

#include "micro/input_error.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace mhbs
{
  namespace
  {
    bool is_digit(char c) { return c >= '0' && c <= '9'; }

    /// Length of the longest prefix of `s` from `i` made of digits.
    std::size_t digits(std::string_view s, std::size_t i)
    {
      std::size_t n = 0;
      while (i + n < s.size() && is_digit(s[i + n]))
        ++n;
      return n;
    }
  } // namespace

  bool parse_decimal(std::string_view s, double &value)
  {
    std::size_t i = 0;
    if (i < s.size() && (s[i] == '+' || s[i] == '-'))
      ++i;
    const std::size_t int_digits = digits(s, i);
    i += int_digits;
    std::size_t frac_digits = 0;
    if (i < s.size() && s[i] == '.')
      {
        frac_digits = digits(s, ++i);
        i += frac_digits;
      }
    if (int_digits + frac_digits == 0)
      return false;
    if (i < s.size() && (s[i] == 'e' || s[i] == 'E'))
      {
        ++i;
        if (i < s.size() && (s[i] == '+' || s[i] == '-'))
          ++i;
        const std::size_t exp_digits = digits(s, i);
        if (exp_digits == 0)
          return false;
        i += exp_digits;
      }
    if (i != s.size())
      return false;
    // The grammar is a subset of strtod's, so strtod reads all of it.
    const std::string copy(s);
    const double      v = std::strtod(copy.c_str(), nullptr);
    if (!std::isfinite(v))
      return false;
    value = v;
    return true;
  }

  bool parse_integer(std::string_view s, long &value)
  {
    const std::size_t sign = !s.empty() && s[0] == '-' ? 1 : 0;
    if (s.size() == sign || digits(s, sign) != s.size() - sign)
      return false;
    const std::string copy(s);
    errno        = 0;
    const long v = std::strtol(copy.c_str(), nullptr, 10);
    if (errno == ERANGE)
      return false;
    value = v;
    return true;
  }

  std::vector<std::string> read_text_lines(const std::string &path, const std::string &what,
                                           const TextFileLimits &limits)
  {
    namespace fs           = std::filesystem;
    const std::string name = what + " '" + path + "'";
    std::error_code   ec;
    const auto        status = fs::status(path, ec); // follows links: a link to a file is fine
    if (ec || !fs::exists(status))
      throw InputError(name + " cannot be opened (missing or unreadable)");
    if (!fs::is_regular_file(status))
      throw InputError(name + " is not a regular file (" +
                       (fs::is_directory(status)                                     ? std::string("a directory")
                        : fs::is_fifo(status)                                        ? std::string("a FIFO")
                        : fs::is_character_file(status) || fs::is_block_file(status) ? std::string("a device")
                                                                                     : std::string("a special file")) +
                       "); allowed: a regular text file");
    const auto size = fs::file_size(path, ec);
    if (ec)
      throw InputError(name + " cannot be read: " + ec.message());
    if (size > limits.max_bytes)
      throw InputError(name + " is larger than " + std::to_string(limits.max_bytes >> 20) + " MiB (" +
                       std::to_string(size) + " bytes); allowed: a text file up to that size");

    std::ifstream in(path, std::ios::binary);
    if (!in)
      throw InputError(name + " cannot be opened (missing or unreadable)");
    std::string text;
    text.reserve(size);
    // Read one byte more than allowed: a file that grew since the size check is caught too.
    char buf[1 << 16];
    while (in.read(buf, sizeof buf) || in.gcount() > 0)
      {
        text.append(buf, std::size_t(in.gcount()));
        if (text.size() > limits.max_bytes)
          throw InputError(name + " is larger than " + std::to_string(limits.max_bytes >> 20) +
                           " MiB; allowed: a text file up to that size");
      }
    if (in.bad())
      throw InputError(name + " cannot be read (read error)");

    if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) // UTF-8 byte-order mark
      text.erase(0, 3);
    std::vector<std::string> lines;
    std::size_t              begin = 0;
    while (begin < text.size())
      {
        std::size_t end = text.find('\n', begin);
        if (end == std::string::npos)
          end = text.size();
        std::string line  = text.substr(begin, end - begin);
        const auto  where = path + ":" + std::to_string(lines.size() + 1) + ": ";
        if (line.size() > limits.max_line_bytes)
          throw InputError(where + "line longer than " + std::to_string(limits.max_line_bytes >> 10) + " KiB (" +
                           std::to_string(line.size()) + " bytes); allowed: shorter lines");
        if (line.find('\0') != std::string::npos)
          throw InputError(where + "NUL byte at column " + std::to_string(line.find('\0') + 1) +
                           "; allowed: a text file without NUL bytes");
        if (!line.empty() && line.back() == '\r')
          line.pop_back();
        lines.push_back(std::move(line));
        begin = end + 1;
      }
    return lines;
  }
} // namespace mhbs
