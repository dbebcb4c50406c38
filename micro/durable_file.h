// Files that survive a crash or a power cut once published: a file's data and
// a directory's entries reach the disk (fsync) before a rename publishes them,
// and a whole-file checksum tells a damaged file from a good one.
#pragma once

#include <cstdint>
#include <string>

namespace mhbs
{
  /// fsync of a file's data; throws InputError naming the file if it fails.
  void sync_file(const std::string &path);
  /// fsync of a directory, so that its entries (a created or renamed file) are on disk.
  void sync_directory(const std::string &dir);
  /// rename(from, to), then sync of the directory that holds `to`; throws InputError.
  void rename_durably(const std::string &from, const std::string &to);
  /// 64-bit FNV-1a of the bytes [offset, end) of a file; throws InputError if unreadable.
  /// Any one changed byte changes it (each step is a bijection of the running hash).
  std::uint64_t file_checksum(const std::string &path, std::uint64_t offset = 0);
} // namespace mhbs
