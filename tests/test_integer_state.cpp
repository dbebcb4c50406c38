// Counts, ids and flags in state records and HDF5 files are integers, exact at
// any size (beyond 2^53, where a double would round them), in name spaces of
// their own; a record truncated in its integer values is refused.
#include "micro/flat_state.h"
#include "micro/hdf5_file.h"
#include "micro/input_error.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <unistd.h>
#include <vector>

using mhbs::Hdf5File;
using mhbs::InputError;
using mhbs::micro::FlatState;

namespace
{
  const std::int64_t big = (std::int64_t(1) << 60) + 1; // not a double
} // namespace

TEST(IntegerState, FlatStateKeepsIntegersExactBesideReals)
{
  FlatState f;
  f.write("x", {1.5, -2.0});
  f.write_integers("ids", {big, -3, 0});
  f.set_integer_attribute("steps", big);
  f.set_attribute("steps", 0.25); // another name space
  const FlatState g(f.reals(), f.integers());
  EXPECT_EQ(g.read("x"), (std::vector<double>{1.5, -2.0}));
  EXPECT_EQ(g.read_integers("ids"), (std::vector<std::int64_t>{big, -3, 0}));
  EXPECT_EQ(g.integer_attribute("steps"), big);
  EXPECT_EQ(g.attribute("steps"), 0.25);
  EXPECT_EQ(f.reals().size(), 3u) << "integers are not among the reals";
  EXPECT_THROW(g.read("ids"), InputError) << "an integer array is not a real one";
  std::vector<std::int64_t> truncated = f.integers();
  truncated.pop_back();
  EXPECT_THROW(FlatState(f.reals(), truncated), InputError);
}

TEST(IntegerState, Hdf5FileKeepsIntegersExactAndRefusesDoublesAsIntegers)
{
  const std::string path = ::testing::TempDir() + "integers." + std::to_string(::getpid()) + ".h5";
  {
    Hdf5File f(path, Hdf5File::Mode::write);
    f.write_integers("ids", {big, -3});
    f.set_integer_attribute("steps", big);
    f.write("x", {1.0});
    f.close();
  }
  const Hdf5File f(path, Hdf5File::Mode::read);
  EXPECT_EQ(f.read_integers("ids"), (std::vector<std::int64_t>{big, -3}));
  EXPECT_EQ(f.integer_attribute("steps"), big);
  EXPECT_THROW(f.read_integers("x"), InputError) << "doubles are not read as integers";
  std::remove(path.c_str());
}
