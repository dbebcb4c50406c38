// A minimal HDF5 file of named double and integer arrays, scalar and text attributes — enough for
// checkpoints (wellbore state, RVE states). Serial HDF5 API; with Debian's
// parallel HDF5 each rank writes its own file. Errors throw mhbs::InputError.
//
// Every file carries a checksum of all its bytes in a 512-byte HDF5 user block
// (which HDF5 itself ignores), stamped when the file is closed, and is synced
// to disk then; opening a file for reading checks it first, so a damaged file
// is refused instead of read (HDF5 checks only parts of its own metadata).
#pragma once

#include <cstdint>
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
    /// Write: creates `path` (replacing it); read: opens it read-only after
    /// checking its checksum (throws InputError naming the file if it is damaged).
    Hdf5File(const std::string &path, Mode mode);
    /// Closes the file; a written one is not complete until close() returned.
    ~Hdf5File();
    /// Write mode: closes the file, stamps its checksum and syncs it to disk;
    /// throws InputError on failure (the destructor would have to swallow it).
    void close();
    /// What is wrong with the file at `path` as an mhbs HDF5 file (unreadable,
    /// no checksum, checksum mismatch), or "" if nothing.
    static std::string damage(const std::string &path);
    Hdf5File(const Hdf5File &)            = delete;
    Hdf5File &operator=(const Hdf5File &) = delete;

    void                write(const std::string &name, const std::vector<double> &data);
    std::vector<double> read(const std::string &name) const;
    void                set_attribute(const std::string &name, double value);
    double              attribute(const std::string &name) const;
    /// 64-bit integer datasets and attributes (counts, ids, flags); reading an
    /// integer dataset that was written as doubles is refused.
    void                      write_integers(const std::string &name, const std::vector<std::int64_t> &data);
    std::vector<std::int64_t> read_integers(const std::string &name) const;
    void                      set_integer_attribute(const std::string &name, std::int64_t value);
    std::int64_t              integer_attribute(const std::string &name) const;
    /// Text attributes (run identity, the parameters that define a problem).
    void        set_text_attribute(const std::string &name, const std::string &value);
    std::string text_attribute(const std::string &name) const;
    /// Whether the file has an attribute of this name.
    bool has_attribute(const std::string &name) const;

  private:
    long long   id_ = -1; // hid_t, kept out of the header
    std::string path_;
    Mode        mode_;
  };
} // namespace mhbs
