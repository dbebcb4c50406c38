// Checksummed HDF5 files (checkpoints, RVE states): a file as written reads back;
// one changed byte anywhere in it — user block, HDF5 metadata, data, or the end —
// is refused with a one-line error naming the file, before HDF5 reads it.
#include "micro/durable_file.h"
#include "micro/hdf5_file.h"
#include "micro/input_error.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

using mhbs::Hdf5File;
using mhbs::InputError;

namespace
{
  std::string small_file(const std::string &name)
  {
    const std::string path = ::testing::TempDir() + name + "." + std::to_string(::getpid()) + ".h5";
    Hdf5File          f(path, Hdf5File::Mode::write);
    f.set_attribute("step", 3);
    f.set_text_attribute("run_id", "abc");
    f.write("displacement", {1.0, -2.5, 3e-300, 4e300});
    f.close();
    return path;
  }

  std::vector<char> bytes(const std::string &path)
  {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  void put(const std::string &path, const std::vector<char> &b)
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(b.data(), std::streamsize(b.size()));
  }
} // namespace

TEST(ChecksummedHdf5, WrittenFileReadsBackAndHasNoDamage)
{
  const std::string path = small_file("intact");
  EXPECT_EQ(Hdf5File::damage(path), "");
  const Hdf5File f(path, Hdf5File::Mode::read);
  EXPECT_EQ(f.attribute("step"), 3);
  EXPECT_EQ(f.text_attribute("run_id"), "abc");
  EXPECT_EQ(f.read("displacement"), (std::vector<double>{1.0, -2.5, 3e-300, 4e300}));
  std::remove(path.c_str());
}

TEST(ChecksummedHdf5, AFlippedByteAnywhereIsRefused)
{
  // Every byte position of a small file (a few kB: the user block, HDF5's
  // superblock and object headers, the data): flipping one bit of it must be
  // seen. FNV-1a detects every single-byte change, so no tolerance applies.
  const std::string       path = small_file("flip");
  const std::vector<char> good = bytes(path);
  ASSERT_GT(good.size(), 1024u);
  std::size_t missed = 0;
  for (std::size_t k = 0; k < good.size(); ++k)
    {
      std::vector<char> bad = good;
      bad[k] ^= 0x10;
      put(path, bad);
      missed += Hdf5File::damage(path).empty();
    }
  EXPECT_EQ(missed, 0u) << "of " << good.size() << " byte positions";
  // A truncated file and a foreign (plain HDF5) file are refused too.
  put(path, std::vector<char>(good.begin(), good.begin() + good.size() / 2));
  EXPECT_NE(Hdf5File::damage(path), "");
  put(path, std::vector<char>(good.begin() + 512, good.end()));
  EXPECT_NE(Hdf5File::damage(path).find("no mhbs checksum"), std::string::npos);
  std::remove(path.c_str());
}

TEST(ChecksummedHdf5, OpeningADamagedFileThrowsOneLineNamingIt)
{
  const std::string path = small_file("open");
  std::vector<char> b    = bytes(path);
  b[b.size() / 2] ^= 0x01;
  put(path, b);
  try
    {
      const Hdf5File f(path, Hdf5File::Mode::read);
      FAIL() << "a damaged file was opened";
    }
  catch (const InputError &e)
    {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find("checksum does not match"), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  std::remove(path.c_str());
}

TEST(DurableFile, RenameDurablyPublishesAndChecksumSeesOneByte)
{
  const std::string dir = ::testing::TempDir() + "durable." + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  put(dir + "/a.part", {'x', 'y', 'z'});
  const std::uint64_t h = mhbs::file_checksum(dir + "/a.part");
  mhbs::rename_durably(dir + "/a.part", dir + "/a");
  EXPECT_FALSE(std::filesystem::exists(dir + "/a.part"));
  EXPECT_EQ(mhbs::file_checksum(dir + "/a"), h);
  put(dir + "/a", {'x', 'y', 'Z'});
  EXPECT_NE(mhbs::file_checksum(dir + "/a"), h);
  EXPECT_THROW(mhbs::rename_durably(dir + "/missing", dir + "/b"), InputError);
  std::filesystem::remove_all(dir);
}
