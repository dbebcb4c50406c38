#include "micro/parameter_set.h"

#include "micro/input_error.h"
#include "micro/input_text.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

namespace mhbs
{
  namespace
  {
    std::vector<std::string> split_path(const std::string &path)
    {
      std::vector<std::string> parts;
      std::string              cur;
      for (char ch : path)
        if (ch == '/')
          parts.push_back(cur), cur.clear();
        else
          cur += ch;
      parts.push_back(cur);
      return parts;
    }

    std::string trim(const std::string &s)
    {
      const auto b = s.find_first_not_of(" \t\r\n");
      if (b == std::string::npos)
        return "";
      const auto e = s.find_last_not_of(" \t\r\n");
      return s.substr(b, e - b + 1);
    }

    std::string format_number(double v) { return to_string_exact(v); }
  } // namespace

  std::string RealRange::describe() const
  {
    const bool  lo = std::isfinite(min), hi = std::isfinite(max);
    std::string d;
    if (lo && hi)
      d = format_number(min) + (min_closed ? " <= " : " < ") + "x" + (max_closed ? " <= " : " < ") + format_number(max);
    else if (lo)
      d = std::string("x ") + (min_closed ? ">= " : "> ") + format_number(min);
    else if (hi)
      d = std::string("x ") + (max_closed ? "<= " : "< ") + format_number(max);
    else
      d = "any real number";
    return d;
  }

  bool RealRange::contains(double v) const
  {
    if (!std::isfinite(v))
      return false;
    const bool lo_ok = min_closed ? v >= min : v > min;
    const bool hi_ok = max_closed ? v <= max : v < max;
    return lo_ok && hi_ok;
  }

  struct ParameterSet::Impl
  {
    enum class Kind
    {
      real,
      integer,
      boolean,
      choice,
      string
    };
    struct Entry
    {
      Kind        kind;
      std::string default_value, unit, doc, options;
      RealRange   range;
      long        imin = 0, imax = 0;
      std::string allowed() const
      {
        switch (kind)
          {
            case Kind::real:
              return "allowed: " + range.describe() + (unit.empty() ? "" : " [" + unit + "]");
            case Kind::integer:
              return "allowed: integer " + std::to_string(imin) + " <= n <= " + std::to_string(imax);
            case Kind::boolean:
              return "allowed: true|false";
            case Kind::choice:
              return "allowed: " + options;
            case Kind::string:
              return "allowed: any string";
          }
        return "";
      }
    };

    std::map<std::string, Entry>       entries; // ordered by path for printing; not used in hot code
    std::map<std::string, std::string> current; // the value of each path, as given (validated)
    std::vector<std::string>           order;
    std::set<std::string>              given; // set by a file or --set (not left at the default)
    /// The directory of the .prm file that set the current value ("" after --set).
    std::map<std::string, std::string> origin;

    /// validate() is the one syntax of a value: `current` only stores the text.
    void declare(const std::string &path, const Entry &e)
    {
      current[path] = e.default_value;
      if (!entries.count(path))
        order.push_back(path);
      entries[path] = e;
    }

    const Entry &entry(const std::string &path) const
    {
      const auto it = entries.find(path);
      if (it == entries.end())
        {
          // Suggest the closest declared keys sharing the section or the key.
          const auto  parts = split_path(path);
          std::string hint;
          for (const auto &p : order)
            if (split_path(p).back() == parts.back() || p.rfind(parts.front() + "/", 0) == 0)
              hint += (hint.empty() ? "" : ", ") + p;
          throw InputError("unknown parameter '" + path + "'; " +
                           (hint.empty() ? "see --print-parameters for the allowed ones" : "allowed here: " + hint));
        }
      return it->second;
    }

    std::string raw(const std::string &path) const
    {
      entry(path);
      // A const read changes nothing, so any number of threads may read at once.
      return current.at(path);
    }

    void validate(const std::string &path, const Entry &e, const std::string &v) const
    {
      bool ok = true;
      switch (e.kind)
        {
          case Kind::real:
            {
              double x = 0;
              if (!parse_decimal(v, x))
                throw InputError(path, "'" + v + "'",
                                 "not a decimal number (digits, '.', exponent; no hex, inf or nan); " + e.allowed());
              ok = e.range.contains(x);
              break;
            }
          case Kind::integer:
            {
              long n = 0;
              ok     = parse_integer(v, n) && n >= e.imin && n <= e.imax;
              break;
            }
          case Kind::boolean:
            ok = (v == "true" || v == "false");
            break;
          case Kind::choice:
            {
              ok = false;
              std::stringstream ss(e.options);
              std::string       o;
              while (std::getline(ss, o, '|'))
                ok = ok || (o == v);
              break;
            }
          case Kind::string:
            break;
        }
      if (v.find('\0') != std::string::npos)
        throw InputError(path, "'" + v + "'", "a NUL byte in the value; " + e.allowed());
      if (!ok)
        throw InputError(path, "'" + v + "'", e.allowed());
    }
  };

  ParameterSet::ParameterSet()
    : impl_(std::make_unique<Impl>())
  {}
  ParameterSet::~ParameterSet() = default;

  void ParameterSet::declare_real(const std::string &path, double def, const std::string &unit, const RealRange &range,
                                  const std::string &doc)
  {
    Impl::Entry e{Impl::Kind::real, format_number(def), unit, doc, "", range};
    impl_->declare(path, e);
  }

  void ParameterSet::declare_integer(const std::string &path, long def, long min, long max, const std::string &doc)
  {
    Impl::Entry e{Impl::Kind::integer, std::to_string(def), "", doc, "", {}};
    e.imin = min, e.imax = max;
    impl_->declare(path, e);
  }

  void ParameterSet::declare_bool(const std::string &path, bool def, const std::string &doc)
  {
    Impl::Entry e{Impl::Kind::boolean, def ? "true" : "false", "", doc, "", {}};
    impl_->declare(path, e);
  }

  void ParameterSet::declare_choice(const std::string &path, const std::string &def, const std::string &options,
                                    const std::string &doc)
  {
    Impl::Entry e{Impl::Kind::choice, def, "", doc, options, {}};
    impl_->declare(path, e);
  }

  void ParameterSet::declare_string(const std::string &path, const std::string &def, const std::string &doc)
  {
    Impl::Entry e{Impl::Kind::string, def, "", doc, "", {}};
    impl_->declare(path, e);
  }

  void ParameterSet::set(const std::string &path, const std::string &value_in)
  {
    const std::string  value = trim(value_in);
    const Impl::Entry &e     = impl_->entry(path);
    impl_->validate(path, e, value);
    impl_->current[path] = value;
    impl_->given.insert(path);
    impl_->origin.erase(path); // parse_file() records its directory after this
  }

  std::string ParameterSet::file_name(const std::string &path, const std::string &name) const
  {
    impl_->entry(path);
    const auto it = impl_->origin.find(path);
    if (name.empty() || name.front() == '/' || it == impl_->origin.end() || it->second.empty())
      return name;
    return (it->second == "/" ? "" : it->second) + "/" + name;
  }

  std::string ParameterSet::file_name(const std::string &path) const { return file_name(path, string(path)); }

  bool ParameterSet::given(const std::string &path) const
  {
    impl_->entry(path);
    return impl_->given.count(path) > 0;
  }

  void ParameterSet::set_assignment(const std::string &a)
  {
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("--set '" + a + "': expected section/key=value");
    set(trim(a.substr(0, eq)), a.substr(eq + 1));
  }

  void ParameterSet::parse_file(const std::string &filename)
  {
    std::vector<std::string>   sections;
    std::map<std::string, int> first_line; // of each key set in this file
    int                        lineno = 0;
    auto                       where  = [&]() { return filename + ":" + std::to_string(lineno) + ": "; };
    for (std::string line : read_text_lines(filename, "parameter file"))
      {
        ++lineno;
        const auto hash = line.find('#');
        if (hash != std::string::npos)
          line.erase(hash);
        line = trim(line);
        if (line.empty())
          continue;
        std::istringstream ls(line);
        std::string        word;
        ls >> word;
        if (word == "subsection")
          {
            std::string name;
            std::getline(ls, name);
            name = trim(name);
            if (name.empty())
              throw InputError(where() + "'subsection' needs a name");
            sections.push_back(name);
          }
        else if (word == "end")
          {
            if (sections.empty())
              throw InputError(where() + "'end' without a matching 'subsection'");
            sections.pop_back();
          }
        else if (word == "set")
          {
            std::string rest;
            std::getline(ls, rest);
            const auto eq = rest.find('=');
            if (eq == std::string::npos)
              throw InputError(where() + "expected 'set key = value'");
            std::string path;
            for (const auto &s : sections)
              path += s + "/";
            path += trim(rest.substr(0, eq));
            // Later files and --set may override; one file sets a key once.
            if (const auto [it, fresh] = first_line.emplace(path, lineno); !fresh)
              throw InputError(where() + "'" + path + "' is set again (first at line " + std::to_string(it->second) +
                               "); allowed: each key once per file");
            try
              {
                set(path, rest.substr(eq + 1));
                if (const auto slash = filename.rfind('/'); slash != std::string::npos)
                  impl_->origin[path] = filename.substr(0, slash == 0 ? 1 : slash);
              }
            catch (const InputError &err)
              {
                throw InputError(where() + err.what());
              }
          }
        else
          throw InputError(where() + "expected 'subsection', 'set' or 'end', got '" + word + "'");
      }
    if (!sections.empty())
      throw InputError(filename + ": subsection '" + sections.back() + "' is never closed with 'end'");
  }

  double ParameterSet::real(const std::string &path) const
  {
    double v = 0;
    parse_decimal(impl_->raw(path), v); // validated by set()
    return v;
  }
  long ParameterSet::integer(const std::string &path) const
  {
    long n = 0;
    parse_integer(impl_->raw(path), n); // validated by set()
    return n;
  }
  bool                ParameterSet::boolean(const std::string &path) const { return impl_->raw(path) == "true"; }
  std::string         ParameterSet::string(const std::string &path) const { return impl_->raw(path); }
  std::vector<double> ParameterSet::real_list(const std::string &path, const RealRange &range) const
  {
    const std::string raw = impl_->raw(path);
    std::string       s   = raw;
    for (char &c : s)
      if (c == ',' || c == ';')
        c = ' ';
    std::istringstream  in(s);
    std::vector<double> v;
    std::string         word;
    while (in >> word)
      {
        double x = 0;
        if (!parse_decimal(word, x) || !range.contains(x))
          throw InputError(path, "'" + raw + "'",
                           "allowed: a comma-separated list of numbers with " + range.describe());
        v.push_back(x);
      }
    return v;
  }

  std::vector<long> ParameterSet::distinct_integer_list(const std::string &path, long min, long max) const
  {
    std::vector<long> v;
    for (double x : real_list(path, RealRange::closed(double(min), double(max))))
      {
        if (x != std::floor(x) || std::find(v.begin(), v.end(), long(x)) != v.end())
          throw InputError(path, "'" + string(path) + "'",
                           "allowed: distinct integers " + std::to_string(min) + " ... " + std::to_string(max));
        v.push_back(long(x));
      }
    return v;
  }

  void ParameterSet::copy_values_from(const ParameterSet &other)
  {
    for (const auto &path : impl_->order)
      if (other.impl_->entries.count(path))
        {
          set(path, other.impl_->raw(path));
          if (!other.impl_->given.count(path)) // a copied default stays a default
            impl_->given.erase(path);
          if (const auto it = other.impl_->origin.find(path); it != other.impl_->origin.end())
            impl_->origin[path] = it->second; // file names stay relative to their .prm file
        }
  }

  std::vector<std::pair<std::string, std::string>> ParameterSet::values(bool strings_only) const
  {
    std::vector<std::pair<std::string, std::string>> v;
    for (const auto &path : impl_->order)
      if (!strings_only || impl_->entries.at(path).kind == Impl::Kind::string)
        v.emplace_back(path, impl_->raw(path));
    return v;
  }

  bool ParameterSet::empty() const { return impl_->entries.empty(); }

  void ParameterSet::print(std::ostream &out) const
  {
    // Group by section, keeping declaration order inside each section.
    std::vector<std::string>                        section_order;
    std::map<std::string, std::vector<std::string>> by_section;
    for (const auto &p : impl_->order)
      {
        const auto  pos = p.rfind('/');
        std::string sec = pos == std::string::npos ? "" : p.substr(0, pos);
        if (!by_section.count(sec))
          section_order.push_back(sec);
        by_section[sec].push_back(p);
      }
    for (const auto &sec : section_order)
      {
        const auto  parts = sec.empty() ? std::vector<std::string>{} : split_path(sec);
        std::string indent;
        for (const auto &s : parts)
          out << indent << "subsection " << s << "\n", indent += "  ";
        for (const auto &p : by_section[sec])
          {
            const auto &e   = impl_->entries.at(p);
            const auto  key = split_path(p).back();
            out << indent << "# " << e.doc << (e.unit.empty() ? "" : " [" + e.unit + "]") << "; default "
                << e.default_value << "; " << e.allowed() << "\n";
            out << indent << "set " << key << " = " << impl_->raw(p) << "\n";
          }
        for (std::size_t i = parts.size(); i-- > 0;)
          out << std::string(2 * i, ' ') << "end\n";
        out << "\n";
      }
  }
} // namespace mhbs
