#include "micro/flat_state.h"

#include "micro/input_error.h"

namespace mhbs::micro
{
  namespace
  {
    constexpr int array_kind = 0, attribute_kind = 1;
  }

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
        if ((kind != array_kind && kind != attribute_kind) || length < 0 || at + std::size_t(length) > integers.size())
          throw InputError("state record: malformed directory");
        std::string name;
        for (std::int64_t k = 0; k < length; ++k)
          name.push_back(char(next()));
        const std::int64_t n = next();
        if (n < 0 || offset + std::size_t(n) > reals.size())
          throw InputError("state record: entry '" + name + "' beyond the values");
        add(name, reals.data() + offset, std::size_t(n), int(kind));
        offset += std::size_t(n);
      }
    if (offset != reals.size())
      throw InputError("state record: values without a directory entry");
  }

  void FlatState::add(const std::string &name, const double *data, std::size_t n, int kind)
  {
    const std::string key = std::to_string(kind) + ":" + name; // arrays and attributes: two name spaces, as in HDF5
    if (index_.count(key))
      throw InputError("state record: entry '" + name + "' written twice");
    integers_.push_back(kind);
    integers_.push_back(std::int64_t(name.size()));
    for (const char c : name)
      integers_.push_back(static_cast<unsigned char>(c));
    integers_.push_back(std::int64_t(n));
    index_[key] = {reals_.size(), n};
    reals_.insert(reals_.end(), data, data + n);
  }

  void FlatState::write(const std::string &name, const std::vector<double> &data)
  {
    add(name, data.data(), data.size(), array_kind);
  }

  void FlatState::set_attribute(const std::string &name, double value) { add(name, &value, 1, attribute_kind); }

  std::pair<std::size_t, std::size_t> FlatState::find(const std::string &name, int kind) const
  {
    const auto it = index_.find(std::to_string(kind) + ":" + name);
    if (it == index_.end())
      throw InputError("state record: no " + std::string(kind == array_kind ? "array" : "attribute") + " '" + name +
                       "'");
    return it->second;
  }

  std::vector<double> FlatState::read(const std::string &name) const
  {
    const auto [offset, n] = find(name, array_kind);
    return std::vector<double>(reals_.begin() + long(offset), reals_.begin() + long(offset + n));
  }

  double FlatState::attribute(const std::string &name) const { return reals_[find(name, attribute_kind).first]; }
} // namespace mhbs::micro
