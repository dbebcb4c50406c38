// Parameters of a command: declared next to the code that uses them (the
// commands, the material models of the registry), read from .prm files and --set
// overrides, validated with one-line errors (SPEC §8). No deal.II: the values are
// kept as the text they were given in.
#pragma once

#include <iosfwd>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace mhbs
{
  /// Allowed range of a real parameter; bounds may be open or closed.
  struct RealRange
  {
    double min        = -std::numeric_limits<double>::infinity();
    double max        = std::numeric_limits<double>::infinity();
    bool   min_closed = true;
    bool   max_closed = true;

    static RealRange positive() { return {0.0, std::numeric_limits<double>::infinity(), false, true}; }
    static RealRange non_negative() { return {0.0, std::numeric_limits<double>::infinity(), true, true}; }
    static RealRange closed(double a, double b) { return {a, b, true, true}; }
    static RealRange open(double a, double b) { return {a, b, false, false}; }
    std::string      describe() const;
    bool             contains(double v) const;
  };

  /// Const reads are safe from any number of threads at once (they enter no
  /// subsection); declare, set and parse need the set to themselves.
  class ParameterSet
  {
  public:
    ParameterSet();
    ~ParameterSet();
    ParameterSet(const ParameterSet &)            = delete;
    ParameterSet &operator=(const ParameterSet &) = delete;

    /// `path` is "section/sub/key". `unit` is printed in brackets ("Pa", "-", ...).
    void declare_real(const std::string &path, double default_value, const std::string &unit, const RealRange &range,
                      const std::string &doc);
    void declare_integer(const std::string &path, long default_value, long min, long max, const std::string &doc);
    void declare_bool(const std::string &path, bool default_value, const std::string &doc);
    /// One of `options` ("a|b|c").
    void declare_choice(const std::string &path, const std::string &default_value, const std::string &options,
                        const std::string &doc);
    void declare_string(const std::string &path, const std::string &default_value, const std::string &doc);

    /// Reads a .prm file (`subsection`, `set key = value`, `end`, `#` comments).
    void parse_file(const std::string &filename);
    /// Sets one value after validating it; `path` is "section/key".
    void set(const std::string &path, const std::string &value);
    /// Parses "section/key=value" (the --set syntax).
    void set_assignment(const std::string &assignment);

    /// `name`, a file or directory name that parameter `path` gives, as the run
    /// opens it: a relative name set in a .prm file is relative to that file's
    /// directory (so a case file works from any directory); one from --set or the
    /// default is relative to the working directory, as on a command line.
    std::string file_name(const std::string &path, const std::string &name) const;
    /// file_name(path, string(path)); "" stays "".
    std::string file_name(const std::string &path) const;

    /// Whether a .prm file or --set gave this parameter a value (else: the default).
    bool given(const std::string &path) const;

    double      real(const std::string &path) const;
    long        integer(const std::string &path) const;
    bool        boolean(const std::string &path) const;
    std::string string(const std::string &path) const;
    /// A string parameter holding "a, b, c": the numbers, each checked against `range`.
    std::vector<double> real_list(const std::string &path, const RealRange &range) const;
    /// A string parameter holding distinct integers min ... max, in their order.
    std::vector<long> distinct_integer_list(const std::string &path, long min, long max) const;

    /// Takes the value of every parameter that `other` declares too (commands that
    /// run another command with a few parameters changed).
    void copy_values_from(const ParameterSet &other);

    /// Every parameter as (path, value) in declaration order; `strings_only`: only
    /// the free-text ones (file and directory names among them).
    std::vector<std::pair<std::string, std::string>> values(bool strings_only = false) const;

    /// Prints every parameter as a valid .prm file, with default, unit, range, doc.
    void print(std::ostream &out) const;
    bool empty() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
  };
} // namespace mhbs
