// ParameterSet: declaration, .prm parsing, --set overrides, one-line errors.
#include "micro/input_error.h"
#include "micro/parameter_set.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <sys/stat.h>
#include <thread>
#include <vector>

using mhbs::InputError;
using mhbs::ParameterSet;
using mhbs::RealRange;

namespace
{
  void declare(ParameterSet &prm)
  {
    prm.declare_real("state/sigma_w", 10e6, "Pa", RealRange::positive(), "backpressure");
    prm.declare_integer("dem/particles", 400, 10, 100000, "number of disks");
    prm.declare_choice("macro/model", "surrogate", "elastic|surrogate|dem", "material model");
    prm.declare_bool("output/vtk", true, "write VTK");
  }

  std::string error_of(const std::function<void()> &f)
  {
    try
      {
        f();
      }
    catch (const InputError &e)
      {
        return e.what();
      }
    return "";
  }

  std::string write_prm(const std::string &text)
  {
    // One file per test: ctest runs the tests of this binary in parallel.
    static int        count = 0;
    const std::string name  = testing::TempDir() + "mhbs_" +
                             testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                             std::to_string(count++) + ".prm";
    std::ofstream(name) << text;
    return name;
  }
} // namespace

TEST(ParameterSet, DefaultsAndSet)
{
  ParameterSet prm;
  declare(prm);
  EXPECT_EQ(prm.real("state/sigma_w"), 10e6);
  prm.set_assignment("state/sigma_w=5e6");
  EXPECT_EQ(prm.real("state/sigma_w"), 5e6);
  prm.set("macro/model", "dem");
  EXPECT_EQ(prm.string("macro/model"), "dem");
  EXPECT_EQ(prm.integer("dem/particles"), 400);
  EXPECT_TRUE(prm.boolean("output/vtk"));
}

TEST(ParameterSet, UnknownKeyNamesTheKey)
{
  ParameterSet prm;
  declare(prm);
  const auto msg = error_of([&] { prm.set("state/sigma_x", "1"); });
  EXPECT_NE(msg.find("state/sigma_x"), std::string::npos) << msg;
  EXPECT_NE(msg.find("state/sigma_w"), std::string::npos) << "suggests the section's keys: " << msg;
}

TEST(ParameterSet, OutOfRangeAndNonNumberNameValueAndRange)
{
  ParameterSet prm;
  declare(prm);
  auto msg = error_of([&] { prm.set("state/sigma_w", "-3"); });
  EXPECT_NE(msg.find("state/sigma_w"), std::string::npos) << msg;
  EXPECT_NE(msg.find("-3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("x > 0"), std::string::npos) << msg;
  EXPECT_FALSE(error_of([&] { prm.set("state/sigma_w", "ten"); }).empty());
  EXPECT_FALSE(error_of([&] { prm.set("state/sigma_w", "1e6x"); }).empty());
  EXPECT_FALSE(error_of([&] { prm.set("dem/particles", "5"); }).empty());
  EXPECT_FALSE(error_of([&] { prm.set("dem/particles", "12.5"); }).empty());
  EXPECT_FALSE(error_of([&] { prm.set("macro/model", "fem"); }).empty());
  EXPECT_FALSE(error_of([&] { prm.set("output/vtk", "yes"); }).empty());
  EXPECT_EQ(prm.real("state/sigma_w"), 10e6) << "a rejected value leaves the old one";
}

TEST(ParameterSet, ParsesPrmFilesWithNestedSections)
{
  ParameterSet prm;
  declare(prm);
  prm.parse_file(write_prm("# comment\nsubsection state\n  set sigma_w = 7e6 # inline\nend\n"
                           "subsection macro\n set model = elastic\nend\n"));
  EXPECT_EQ(prm.real("state/sigma_w"), 7e6);
  EXPECT_EQ(prm.string("macro/model"), "elastic");
}

TEST(ParameterSet, FileErrorsNameFileAndLine)
{
  ParameterSet prm;
  declare(prm);
  auto msg = error_of([&] { prm.parse_file(write_prm("subsection state\nset sigma_w = -1\nend\n")); });
  EXPECT_NE(msg.find(":2:"), std::string::npos) << msg;
  msg = error_of([&] { prm.parse_file(write_prm("subsection state\nset sigma_w = 1\n")); });
  EXPECT_NE(msg.find("never closed"), std::string::npos) << msg;
  msg = error_of([&] { prm.parse_file("/nonexistent/file.prm"); });
  EXPECT_NE(msg.find("/nonexistent/file.prm"), std::string::npos) << msg;
}

TEST(ParameterSet, PrintedParametersParseBack)
{
  ParameterSet prm;
  declare(prm);
  prm.set("state/sigma_w", "3.5e6");
  std::ostringstream out;
  prm.print(out);
  EXPECT_NE(out.str().find("[Pa]"), std::string::npos) << "units printed";
  EXPECT_NE(out.str().find("default 10000000"), std::string::npos) << out.str();
  ParameterSet other;
  declare(other);
  other.parse_file(write_prm(out.str()));
  EXPECT_EQ(other.real("state/sigma_w"), 3.5e6);
}

TEST(ParameterSet, OneDecimalNumberSyntax)
{
  // Issue 7, item 8: hex, inf and nan are no numbers, in a value as in a list.
  ParameterSet prm;
  declare(prm);
  prm.declare_string("test/values", "", "a list");
  for (const char *bad : {"0x989680", "0X10", "inf", "-inf", "nan", "infinity", "1e400", "0x1p3", "1e", ".", "+"})
    {
      const auto msg = error_of([&] { prm.set("state/sigma_w", bad); });
      EXPECT_NE(msg.find("state/sigma_w"), std::string::npos) << bad << ": " << msg;
    }
  for (const char *bad : {"0x10,2e6", "2e6, inf", "nan", "1;0x1"})
    {
      prm.set("test/values", bad);
      const auto msg = error_of([&] { prm.real_list("test/values", RealRange::positive()); });
      EXPECT_NE(msg.find("test/values"), std::string::npos) << bad << ": " << msg;
    }
  for (const char *bad : {"0x10", "1e2", "+", "12abc"})
    EXPECT_FALSE(error_of([&] { prm.set("dem/particles", bad); }).empty()) << bad;
  // The decimal forms all pass.
  for (const char *good : {"5e6", "+5e6", "5E+6", "5000000.", ".5e7", "5000000.0e0"})
    {
      EXPECT_TRUE(error_of([&] { prm.set("state/sigma_w", good); }).empty()) << good;
      EXPECT_EQ(prm.real("state/sigma_w"), 5e6) << good;
    }
  prm.set("test/values", "1e6, 2.5e6;3e6");
  EXPECT_EQ(prm.real_list("test/values", RealRange::positive()), (std::vector<double>{1e6, 2.5e6, 3e6}));
}

TEST(ParameterSet, NulBytesAreOneLineErrors)
{
  ParameterSet prm;
  declare(prm);
  const std::string text = std::string("subsection state\nset sigma_w = 5e6") + '\0' + "x\nend\n";
  const auto        msg  = error_of([&] { prm.parse_file(write_prm(text)); });
  EXPECT_NE(msg.find(":2:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("NUL"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\0'), std::string::npos);
  EXPECT_FALSE(error_of([&] { prm.set("macro/model", std::string("elastic\0", 8)); }).empty());
}

TEST(ParameterSet, UnreadableFilesAreErrorsNotEmptyFiles)
{
  // Issue 7, item 9: a directory, a device, a FIFO, a huge file or line.
  ParameterSet prm;
  declare(prm);
  const std::string dir = testing::TempDir() + "mhbs_prm_is_a_directory";
  std::filesystem::create_directories(dir);
  auto msg = error_of([&] { prm.parse_file(dir); });
  EXPECT_NE(msg.find("not a regular file"), std::string::npos) << msg;
  msg = error_of([&] { prm.parse_file("/dev/zero"); });
  EXPECT_NE(msg.find("not a regular file"), std::string::npos) << msg;
  const std::string fifo = testing::TempDir() + "mhbs_prm_fifo";
  std::filesystem::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  msg = error_of([&] { prm.parse_file(fifo); }); // must not block on open
  EXPECT_NE(msg.find("not a regular file"), std::string::npos) << msg;
  std::filesystem::remove(fifo);
  msg = error_of([&] { prm.parse_file(write_prm("# " + std::string(100000, 'x') + "\n")); });
  EXPECT_NE(msg.find(":1:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line longer than"), std::string::npos) << msg;
  const std::string big = write_prm("");
  std::filesystem::resize_file(big, 17u << 20);
  msg = error_of([&] { prm.parse_file(big); });
  EXPECT_NE(msg.find("larger than"), std::string::npos) << msg;
  std::filesystem::remove(big);
}

TEST(ParameterSet, DuplicateKeyInOneFileIsAnError)
{
  ParameterSet prm;
  declare(prm);
  const auto msg = error_of([&] {
    prm.parse_file(
        write_prm("subsection state\nset sigma_w = 5e6\nend\n\nsubsection state\n set sigma_w = 6e6\nend\n"));
  });
  EXPECT_NE(msg.find(":6:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("state/sigma_w"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 2"), std::string::npos) << msg;
  // A later file (or --set) may still override.
  ParameterSet two;
  declare(two);
  two.parse_file(write_prm("subsection state\nset sigma_w = 5e6\nend\n"));
  two.parse_file(write_prm("subsection state\nset sigma_w = 6e6\nend\n"));
  EXPECT_EQ(two.real("state/sigma_w"), 6e6);
}

TEST(ParameterSet, BomAndCrlfAreAcceptedControlBytesEscaped)
{
  ParameterSet prm;
  declare(prm);
  prm.parse_file(write_prm("\xEF\xBB\xBFsubsection state\r\nset sigma_w = 7e6\r\nend\r\n"));
  EXPECT_EQ(prm.real("state/sigma_w"), 7e6);
  const auto msg =
      error_of([&] { prm.parse_file(write_prm("subsection macro\nset model = el\x07\x1b[2Jastic\nend\n")); });
  EXPECT_NE(msg.find("\\x07"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\\x1b"), std::string::npos) << msg;
  for (char ch : msg)
    EXPECT_FALSE(static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) << "raw control byte in: " << msg;
}

TEST(ParameterSet, ValuesAndBoundsInMessagesAreExact)
{
  // "2899999.9999: allowed > 2900000", not "2900000: allowed > 2900000".
  ParameterSet prm;
  prm.declare_real("state/sigma_w", 10e6, "Pa", RealRange{2900000, 1e300, false, true}, "backpressure");
  const auto msg = error_of([&] { prm.set("state/sigma_w", "2899999.9999"); });
  EXPECT_NE(msg.find("2899999.9999"), std::string::npos) << msg;
  EXPECT_NE(msg.find(": allowed: 2900000 < x"), std::string::npos) << msg;
  EXPECT_EQ(mhbs::to_string_exact(2899999.9999), "2899999.9999");
  EXPECT_EQ(mhbs::to_string_exact(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(mhbs::to_string_exact(2.9e6), "2900000");
  EXPECT_EQ(mhbs::to_string_exact(1e-300), "1e-300");
  for (double v : {0.2000001, 1.0 / 3, 6.02214076e23, -4.5e-300, 123456.789})
    EXPECT_EQ(std::stod(mhbs::to_string_exact(v)), v) << mhbs::to_string_exact(v);
}

TEST(ParameterSet, ConstReadsFromManyThreadsAtOnceSeeTheirOwnValues)
{
  // A campaign's workers read one shared set at once. Reads that entered and left
  // deal.II subsections raced: a read saw another section's path and got ''
  // (a campaign failed with "state/sigma_w = ''" about once in 150 runs). Four
  // threads, each reading keys of different sections 20 000 times, must see
  // exactly the set values; with the old reads this failed in every run.
  ParameterSet prm;
  declare(prm);
  prm.set("state/sigma_w", "5e6");
  prm.set("dem/particles", "2000");
  std::atomic<int>         wrong{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < 4; ++t)
    pool.emplace_back([&, t] {
      for (int k = 0; k < 20000; ++k)
        try
          {
            const bool ok = (t % 2 == 0) ? prm.real("state/sigma_w") == 5e6 && prm.string("macro/model") == "surrogate"
                                         : prm.integer("dem/particles") == 2000 && prm.boolean("output/vtk");
            wrong += ok ? 0 : 1;
          }
        catch (...)
          {
            ++wrong;
          }
    });
  for (auto &th : pool)
    th.join();
  EXPECT_EQ(wrong.load(), 0);
}
