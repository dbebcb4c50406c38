#include "micro/durable_file.h"

#include "micro/input_error.h"

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <unistd.h>

namespace mhbs
{
  namespace
  {
    void sync_path(const std::string &path, int flags, const char *what)
    {
      const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
      if (fd < 0)
        throw InputError(std::string("cannot open the ") + what + " '" + path +
                         "' to sync it: " + std::strerror(errno));
      const int rc = ::fsync(fd), err = errno;
      ::close(fd);
      // EINVAL: a file system without fsync for directories (some network ones); nothing more can be done.
      if (rc != 0 && err != EINVAL)
        throw InputError(std::string("cannot sync the ") + what + " '" + path + "' to disk: " + std::strerror(err));
    }
  } // namespace

  void sync_file(const std::string &path) { sync_path(path, O_RDONLY, "file"); }

  void sync_directory(const std::string &dir)
  {
    sync_path(dir.empty() ? "." : dir, O_RDONLY | O_DIRECTORY, "directory");
  }

  void rename_durably(const std::string &from, const std::string &to)
  {
    if (std::rename(from.c_str(), to.c_str()) != 0)
      throw InputError("cannot publish '" + to + "': " + std::strerror(errno));
    const std::string parent = std::filesystem::path(to).parent_path().string();
    sync_directory(parent.empty() ? "." : parent);
  }

  std::uint64_t file_checksum(const std::string &path, std::uint64_t offset)
  {
    std::FILE *f = std::fopen(path.c_str(), "rb");
    if (!f || std::fseek(f, long(offset), SEEK_SET) != 0)
      {
        if (f)
          std::fclose(f);
        throw InputError("cannot read '" + path + "' to check it");
      }
    std::uint64_t                      h = 0xcbf29ce484222325ull; // FNV-1a 64 offset basis
    std::array<unsigned char, 1 << 16> buf;
    for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), f)) > 0;)
      for (std::size_t k = 0; k < n; ++k)
        h = (h ^ buf[k]) * 0x100000001b3ull; // FNV prime
    const bool bad = std::ferror(f) != 0;
    std::fclose(f);
    if (bad)
      throw InputError("cannot read '" + path + "' to check it");
    return h;
  }
} // namespace mhbs
