// Named arrays and attributes in two flat vectors, self-describing: the same
// write/read/attribute calls as an Hdf5File, so that one serialiser (e.g.
// micro::write_state) fills an HDF5 file or a checkpoint record of a material
// point. `integers` holds the directory (per entry: kind, name length, name
// bytes, value count, and for an integer entry its values); `reals` the values
// of the real entries, in entry order. Counts, ids and flags are integer
// entries, so they stay exact at any size.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace mhbs::micro
{
  class FlatState
  {
  public:
    FlatState() = default;
    /// Reads a record written by another FlatState; throws InputError if malformed.
    FlatState(std::vector<double> reals, std::vector<std::int64_t> integers);

    void                write(const std::string &name, const std::vector<double> &data);
    void                set_attribute(const std::string &name, double value);
    std::vector<double> read(const std::string &name) const;
    double              attribute(const std::string &name) const;
    /// Integer arrays and attributes (their own name spaces, beside the real ones).
    void                      write_integers(const std::string &name, const std::vector<std::int64_t> &data);
    void                      set_integer_attribute(const std::string &name, std::int64_t value);
    std::vector<std::int64_t> read_integers(const std::string &name) const;
    std::int64_t              integer_attribute(const std::string &name) const;

    const std::vector<double>       &reals() const { return reals_; }
    const std::vector<std::int64_t> &integers() const { return integers_; }

  private:
    void add(const std::string &name, const double *data, std::size_t n, int kind);
    void add(const std::string &name, const std::int64_t *data, std::size_t n, int kind);
    /// The directory entry of a new name, returning its offset to be set.
    std::size_t                        &add_entry(const std::string &name, std::size_t n, int kind);
    std::pair<std::size_t, std::size_t> find(const std::string &name, int kind) const;

    std::vector<double>       reals_;
    std::vector<std::int64_t> integers_;
    std::unordered_map<std::string, std::pair<std::size_t, std::size_t>>
        index_; ///< "kind:name" → (offset in reals_ or integers_, count)
  };
} // namespace mhbs::micro
