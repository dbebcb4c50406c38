// A minimal HDF5 file of named double arrays and scalar and text attributes — enough for
// checkpoints (wellbore state, later RVE states). Serial HDF5 API; with Debian's
// parallel HDF5 each rank writes its own file. Errors throw mhbs::InputError.
#pragma once

#include <string>
#include <vector>

namespace mhbs
{
  class Hdf5File
  {
  public:
    enum class Mode
    {
      read,
      write
    };
    /// Write: creates `path` (replacing it); read: opens it read-only.
    Hdf5File(const std::string &path, Mode mode);
    ~Hdf5File();
    Hdf5File(const Hdf5File &)            = delete;
    Hdf5File &operator=(const Hdf5File &) = delete;

    void                write(const std::string &name, const std::vector<double> &data);
    std::vector<double> read(const std::string &name) const;
    void                set_attribute(const std::string &name, double value);
    double              attribute(const std::string &name) const;
    /// Text attributes (run identity, the parameters that define a problem).
    void        set_text_attribute(const std::string &name, const std::string &value);
    std::string text_attribute(const std::string &name) const;
    /// Whether the file has an attribute of this name.
    bool has_attribute(const std::string &name) const;

  private:
    long long   id_ = -1; // hid_t, kept out of the header
    std::string path_;
  };
} // namespace mhbs
