// ParameterSet: declaration, .prm parsing, --set overrides, one-line errors.
#include "apps/parameter_set.h"
#include "micro/input_error.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

using mhbs::InputError;
using mhbs::app::ParameterSet;
using mhbs::app::RealRange;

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
