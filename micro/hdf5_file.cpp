#include "micro/hdf5_file.h"

#include "micro/durable_file.h"
#include "micro/input_error.h"

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>

namespace mhbs
{
  namespace
  {
    constexpr std::size_t user_block = 512; // the smallest HDF5 user block
    constexpr char        stamp[]    = "mhbs checksum fnv1a64 ";

    /// The user block of a file whose bytes after it hash to `h`: stamp, hex, newline, zeros.
    std::array<char, user_block> header(std::uint64_t h)
    {
      std::array<char, user_block> b{};
      std::snprintf(b.data(), b.size(), "%s%016llx\n", stamp, static_cast<unsigned long long>(h));
      return b;
    }
  } // namespace

  Hdf5File::Hdf5File(const std::string &path, Mode mode)
    : path_(path)
    , mode_(mode)
  {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); // report errors ourselves, in one line
    if (mode == Mode::read)
      if (const std::string why = damage(path); !why.empty())
        throw InputError("HDF5 file '" + path + "' is refused: " + why);
    if (mode == Mode::write)
      {
        const hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
        H5Pset_userblock(fcpl, user_block);
        id_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
        H5Pclose(fcpl);
      }
    else
      id_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (id_ < 0)
      throw InputError("HDF5 file '" + path + "' cannot be " +
                       (mode == Mode::write ? "created" : "opened (missing or not HDF5)"));
  }

  Hdf5File::~Hdf5File()
  {
    try
      {
        close();
      }
    catch (...) // a destructor cannot report; close() explicitly to see the error
      {}
  }

  void Hdf5File::close()
  {
    if (id_ < 0)
      return;
    const bool ok = H5Fclose(hid_t(id_)) >= 0;
    id_           = -1;
    if (mode_ == Mode::read)
      return;
    if (!ok)
      throw InputError("cannot write the HDF5 file '" + path_ + "' (disk full or not writable?)");
    const auto b       = header(file_checksum(path_, user_block));
    std::FILE *f       = std::fopen(path_.c_str(), "r+b");
    const bool written = f && std::fwrite(b.data(), 1, b.size(), f) == b.size();
    if (!f || std::fclose(f) != 0 || !written)
      throw InputError("cannot stamp the checksum of '" + path_ + "' (disk full or not writable?)");
    sync_file(path_);
  }

  std::string Hdf5File::damage(const std::string &path)
  {
    std::array<char, user_block> b{};
    std::FILE                   *f = std::fopen(path.c_str(), "rb");
    if (!f)
      return "it is missing or unreadable";
    const std::size_t n = std::fread(b.data(), 1, b.size(), f);
    std::fclose(f);
    if (n != b.size() || std::memcmp(b.data(), stamp, sizeof stamp - 1) != 0)
      return "it has no mhbs checksum (truncated, not written by this mhbs version, or not an mhbs file)";
    std::uint64_t h = 0;
    try
      {
        h = file_checksum(path, user_block);
      }
    catch (const InputError &)
      {
        return "it cannot be read";
      }
    if (b != header(h))
      return "its checksum does not match its contents (the file is damaged)";
    return "";
  }

  namespace
  {
    void write_dataset(hid_t file, const std::string &path, const std::string &name, hid_t type, std::size_t count,
                       const void *data)
    {
      const hsize_t n     = count;
      const hid_t   space = H5Screate_simple(1, &n, nullptr);
      const hid_t   set   = H5Dcreate2(file, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      const herr_t  err   = set < 0 ? -1 : H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
      if (set >= 0)
        H5Dclose(set);
      H5Sclose(space);
      if (err < 0)
        throw InputError("cannot write dataset '" + name + "' to '" + path + "'");
    }

    /// The dataset as `type`; an integer one only from an integer dataset (a
    /// count written as a double is a file of another format).
    template <class T>
    std::vector<T> read_dataset(hid_t file, const std::string &path, const std::string &name, hid_t type)
    {
      const hid_t set = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
      if (set < 0)
        throw InputError("checkpoint '" + path + "' has no dataset '" + name + "'");
      const hid_t stored   = H5Dget_type(set);
      const bool  integral = H5Tget_class(stored) == H5T_INTEGER;
      H5Tclose(stored);
      const hid_t space = H5Dget_space(set);
      hsize_t     n     = 0;
      H5Sget_simple_extent_dims(space, &n, nullptr);
      std::vector<T> data(n);
      const bool     convertible = integral || H5Tget_class(type) != H5T_INTEGER;
      const herr_t   err         = convertible ? H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) : -1;
      H5Sclose(space);
      H5Dclose(set);
      if (err < 0)
        throw InputError("cannot read dataset '" + name + "' of '" + path + "'" +
                         (convertible ? "" : ": it is not an integer dataset"));
      return data;
    }

    void write_attribute(hid_t file, const std::string &path, const std::string &name, hid_t type, const void *value)
    {
      const hid_t  space = H5Screate(H5S_SCALAR);
      const hid_t  attr  = H5Acreate2(file, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
      const herr_t err   = attr < 0 ? -1 : H5Awrite(attr, type, value);
      if (attr >= 0)
        H5Aclose(attr);
      H5Sclose(space);
      if (err < 0)
        throw InputError("cannot write attribute '" + name + "' to '" + path + "'");
    }

    void read_attribute(hid_t file, const std::string &path, const std::string &name, hid_t type, void *value)
    {
      const hid_t attr = H5Aopen(file, name.c_str(), H5P_DEFAULT);
      if (attr < 0 || H5Aread(attr, type, value) < 0)
        {
          if (attr >= 0)
            H5Aclose(attr);
          throw InputError("checkpoint '" + path + "' has no attribute '" + name + "'");
        }
      H5Aclose(attr);
    }
  } // namespace

  void Hdf5File::write(const std::string &name, const std::vector<double> &data)
  {
    write_dataset(hid_t(id_), path_, name, H5T_NATIVE_DOUBLE, data.size(), data.data());
  }

  std::vector<double> Hdf5File::read(const std::string &name) const
  {
    return read_dataset<double>(hid_t(id_), path_, name, H5T_NATIVE_DOUBLE);
  }

  void Hdf5File::write_integers(const std::string &name, const std::vector<std::int64_t> &data)
  {
    write_dataset(hid_t(id_), path_, name, H5T_NATIVE_INT64, data.size(), data.data());
  }

  std::vector<std::int64_t> Hdf5File::read_integers(const std::string &name) const
  {
    return read_dataset<std::int64_t>(hid_t(id_), path_, name, H5T_NATIVE_INT64);
  }

  void Hdf5File::set_attribute(const std::string &name, double value)
  {
    write_attribute(hid_t(id_), path_, name, H5T_NATIVE_DOUBLE, &value);
  }

  double Hdf5File::attribute(const std::string &name) const
  {
    double v = 0;
    read_attribute(hid_t(id_), path_, name, H5T_NATIVE_DOUBLE, &v);
    return v;
  }

  void Hdf5File::set_integer_attribute(const std::string &name, std::int64_t value)
  {
    write_attribute(hid_t(id_), path_, name, H5T_NATIVE_INT64, &value);
  }

  std::int64_t Hdf5File::integer_attribute(const std::string &name) const
  {
    std::int64_t v = 0;
    read_attribute(hid_t(id_), path_, name, H5T_NATIVE_INT64, &v);
    return v;
  }

  void Hdf5File::set_text_attribute(const std::string &name, const std::string &value)
  {
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, std::max<std::size_t>(value.size(), 1));
    H5Tset_strpad(type, H5T_STR_NULLPAD);
    const hid_t  space = H5Screate(H5S_SCALAR);
    const hid_t  attr  = H5Acreate2(hid_t(id_), name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
    std::string  buf   = value.empty() ? std::string(1, '\0') : value;
    const herr_t err   = attr < 0 ? -1 : H5Awrite(attr, type, buf.data());
    if (attr >= 0)
      H5Aclose(attr);
    H5Sclose(space);
    H5Tclose(type);
    if (err < 0)
      throw InputError("cannot write attribute '" + name + "' to '" + path_ + "'");
  }

  std::string Hdf5File::text_attribute(const std::string &name) const
  {
    const hid_t attr = H5Aopen(hid_t(id_), name.c_str(), H5P_DEFAULT);
    if (attr < 0)
      throw InputError("checkpoint '" + path_ + "' has no attribute '" + name + "'");
    const hid_t  type = H5Aget_type(attr);
    const size_t n    = H5Tget_class(type) == H5T_STRING ? H5Tget_size(type) : 0;
    std::string  v(n, '\0');
    const herr_t err = n == 0 ? -1 : H5Aread(attr, type, v.data());
    H5Tclose(type);
    H5Aclose(attr);
    if (err < 0)
      throw InputError("checkpoint '" + path_ + "' attribute '" + name + "' is not text");
    v.erase(std::find(v.begin(), v.end(), '\0'), v.end());
    return v;
  }

  bool Hdf5File::has_attribute(const std::string &name) const { return H5Aexists(hid_t(id_), name.c_str()) > 0; }
} // namespace mhbs
