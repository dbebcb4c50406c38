// Helpers of the mhbs program: the mount-point test of the output policy.
#include "apps/output_directory.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <sys/stat.h>

namespace fs = std::filesystem;

TEST(OutputDirectoryMounts, AMountPointIsToldFromAPlainDirectory)
{
  // The test cannot mount (CI runs unprivileged), so it compares a fresh
  // directory with file systems that are mounted on most Linux systems.
  const fs::path plain = fs::path(testing::TempDir()) / "mhbs_not_a_mount";
  fs::create_directories(plain);
  EXPECT_FALSE(mhbs::app::is_mount_point(plain.string()));
  EXPECT_FALSE(mhbs::app::is_mount_point("/nonexistent/dir")) << "unknown: not refused as a mount";
  int checked = 0;
  for (const char *m : {"/proc", "/dev/shm", "/sys"})
    {
      struct stat a
      {
      }, b{};
      const std::string parent = std::string(m) + "/..";
      if (stat(m, &a) != 0 || stat(parent.c_str(), &b) != 0 || a.st_dev == b.st_dev)
        continue; // not a separate file system here
      EXPECT_TRUE(mhbs::app::is_mount_point(m)) << m;
      ++checked;
    }
  if (checked == 0)
    GTEST_SKIP() << "none of /proc, /dev/shm, /sys is a separate file system here";
}
