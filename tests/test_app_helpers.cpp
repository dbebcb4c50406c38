// Helpers of the mhbs program: file names relative to their .prm file, the
// mount-point test of the output policy, and the one-line, UTF-8 error text.
#include "apps/one_line.h"
#include "apps/output_directory.h"
#include "micro/parameter_set.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sys/stat.h>

namespace fs = std::filesystem;
using mhbs::ParameterSet;

TEST(CliFileNames, RelativeNamesFollowThePrmFileThatSetsThem)
{
  const fs::path dir = fs::path(testing::TempDir()) / "mhbs_file_names" / "case";
  fs::create_directories(dir);
  std::ofstream(dir / "a.prm") << "subsection fit\n  set table = data.csv\n  set other = /abs/t.csv\nend\n";
  ParameterSet prm;
  prm.declare_string("fit/table", "", "a table");
  prm.declare_string("fit/other", "", "another table");
  EXPECT_EQ(prm.file_name("fit/table"), "") << "unset stays unset";
  prm.parse_file((dir / "a.prm").string());
  EXPECT_EQ(prm.file_name("fit/table"), (dir / "data.csv").string());
  EXPECT_EQ(prm.file_name("fit/table", "b.csv"), (dir / "b.csv").string()) << "each name of a list";
  EXPECT_EQ(prm.file_name("fit/other"), "/abs/t.csv") << "absolute names stay";
  prm.set_assignment("fit/table=data.csv"); // --set: relative to the working directory
  EXPECT_EQ(prm.file_name("fit/table"), "data.csv");
  std::ofstream(dir / "here.prm") << "subsection fit\n  set table = x.csv\nend\n";
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  prm.parse_file("here.prm"); // a .prm named without a directory: the working directory
  fs::current_path(cwd);
  EXPECT_EQ(prm.file_name("fit/table"), "x.csv");
}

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

TEST(CliOneLine, ControlBytesAndBytesOutsideUtf8AreEscaped)
{
  using mhbs::app::one_line;
  EXPECT_EQ(one_line("a\nb\tc"), "a b c");
  EXPECT_EQ(one_line("bell\x07"), "bell\\x07");
  EXPECT_EQ(one_line("T = 1 \xc2\xb0"
                     "C, \xcf\x83w"),
            "T = 1 \xc2\xb0"
            "C, \xcf\x83w")
      << "valid UTF-8 stays";
  EXPECT_EQ(one_line("caf\xe9"), "caf\\xe9") << "Latin-1";
  EXPECT_EQ(one_line("\xff\xfe"), "\\xff\\xfe");
  EXPECT_EQ(one_line("\xc0\xaf"), "\\xc0\\xaf") << "overlong '/'";
  EXPECT_EQ(one_line("\xed\xa0\x80"), "\\xed\\xa0\\x80") << "a surrogate";
  EXPECT_EQ(one_line("\xf4\x90\x80\x80"), "\\xf4\\x90\\x80\\x80") << "above U+10FFFF";
  EXPECT_EQ(one_line("x\xe2\x82"), "x\\xe2\\x82") << "truncated";
  EXPECT_EQ(one_line("\xf0\x9f\x98\x80"), "\xf0\x9f\x98\x80") << "4-byte sequences stay";
}
