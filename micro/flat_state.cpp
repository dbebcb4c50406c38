#include "micro/flat_state.h"

#include "micro/input_error.h"

namespace mhbs::micro
{
  namespace
  {
    constexpr int array_kind = 0, attribute_kind = 1, integer_array_kind = 2, integer_attribute_kind = 3;

    bool integer_kind(std::int64_t kind) { return kind == integer_array_kind || kind == integer_attribute_kind; }

    const char *kind_name(int kind)
    {
      switch (kind)
        {
          case array_kind:
            return "array";
          case attribute_kind:
            return "attribute";
          case integer_array_kind:
            return "integer array";
          default:
            return "integer attribute";
        }
    }
  } // namespace

  FlatState::FlatState(std::vector<double> reals, std::vector<std::int64_t> integers)
  {
    // Re-adding every entry rebuilds the index and checks the directory against the values.
    std::size_t at = 0, offset = 0;
    auto        next = [&]() {
      if (at >= integers.size())
        throw InputError("state record: truncated directory");
      return integers[at++];
    };
    while (at < integers.size())
      {
        const std::int64_t kind = next(), length = next();
        if (kind < array_kind || kind > integer_attribute_kind || length < 0 ||
            at + std::size_t(length) > integers.size())
          throw InputError("state record: malformed directory");
        std::string name;
        for (std::int64_t k = 0; k < length; ++k)
          name.push_back(char(next()));
        const std::int64_t n = next();
        if (integer_kind(kind))
          {
            if (n < 0 || std::size_t(n) > integers.size() - at)
              throw InputError("state record: entry '" + name + "' beyond the values");
            add(name, integers.data() + at, std::size_t(n), int(kind));
            at += std::size_t(n);
            continue;
          }
        if (n < 0 || offset + std::size_t(n) > reals.size())
          throw InputError("state record: entry '" + name + "' beyond the values");
        add(name, reals.data() + offset, std::size_t(n), int(kind));
        offset += std::size_t(n);
      }
    if (offset != reals.size())
      throw InputError("state record: values without a directory entry");
  }

  std::size_t &FlatState::add_entry(const std::string &name, std::size_t n, int kind)
  {
    const std::string key = std::to_string(kind) + ":" + name; // arrays and attributes: two name spaces, as in HDF5
    if (index_.count(key))
      throw InputError("state record: entry '" + name + "' written twice");
    integers_.push_back(kind);
    integers_.push_back(std::int64_t(name.size()));
    for (const char c : name)
      integers_.push_back(static_cast<unsigned char>(c));
    integers_.push_back(std::int64_t(n));
    auto &slot = index_[key];
    slot       = {0, n};
    return slot.first;
  }

  void FlatState::add(const std::string &name, const double *data, std::size_t n, int kind)
  {
    std::size_t &offset = add_entry(name, n, kind);
    offset              = reals_.size();
    reals_.insert(reals_.end(), data, data + n);
  }

  void FlatState::add(const std::string &name, const std::int64_t *data, std::size_t n, int kind)
  {
    std::size_t &offset = add_entry(name, n, kind);
    offset              = integers_.size(); // the values follow the entry
    integers_.insert(integers_.end(), data, data + n);
  }

  void FlatState::write(const std::string &name, const std::vector<double> &data)
  {
    add(name, data.data(), data.size(), array_kind);
  }

  void FlatState::set_attribute(const std::string &name, double value) { add(name, &value, 1, attribute_kind); }

  void FlatState::write_integers(const std::string &name, const std::vector<std::int64_t> &data)
  {
    add(name, data.data(), data.size(), integer_array_kind);
  }

  void FlatState::set_integer_attribute(const std::string &name, std::int64_t value)
  {
    add(name, &value, 1, integer_attribute_kind);
  }

  std::pair<std::size_t, std::size_t> FlatState::find(const std::string &name, int kind) const
  {
    const auto it = index_.find(std::to_string(kind) + ":" + name);
    if (it == index_.end())
      throw InputError("state record: no " + std::string(kind_name(kind)) + " '" + name + "'");
    return it->second;
  }

  std::vector<double> FlatState::read(const std::string &name) const
  {
    const auto [offset, n] = find(name, array_kind);
    return std::vector<double>(reals_.begin() + long(offset), reals_.begin() + long(offset + n));
  }

  double FlatState::attribute(const std::string &name) const { return reals_[find(name, attribute_kind).first]; }

  std::vector<std::int64_t> FlatState::read_integers(const std::string &name) const
  {
    const auto [offset, n] = find(name, integer_array_kind);
    return std::vector<std::int64_t>(integers_.begin() + long(offset), integers_.begin() + long(offset + n));
  }

  std::int64_t FlatState::integer_attribute(const std::string &name) const
  {
    return integers_[find(name, integer_attribute_kind).first];
  }
} // namespace mhbs::micro
