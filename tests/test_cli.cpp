// The `mhbs` program end to end: check values through --json, and the bad-input
// contract (one line, exit code 2, no output written).
#include "tests/cli_runner.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

using mhbs::test::run_mhbs;

namespace
{
  mhbs::test::CliResult run(const std::string &args) { return run_mhbs(args); }
  std::string tmp_out(const std::string &name) { return mhbs::test::fresh_output_dir(name); }
} // namespace

TEST(Cli, SurrogateCheckValues)
{
  const auto d = tmp_out("surrogate");
  const auto r = run("surrogate --set state/sigma_w=10e6 --set state/S_MH=0.4 --set state/sigma3=1e6 "
                     "--json --output " + d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["E50"].get<double>() / 1e6, 107.3, 0.05);
  EXPECT_NEAR(j["c"].get<double>() / 1e6, 0.622, 0.001); // 0.6226: the issue prints 3 digits
  EXPECT_NEAR(j["phi"].get<double>(), 18.85, 0.005);
  EXPECT_TRUE(fs::exists(d + "/summary.json"));
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(d + "/summary.json"))["E50"], j["E50"]);
}

TEST(Cli, HydrateCheckValues)
{
  const auto r = run("hydrate --set state/sigma_w=20e6 --json --output " + tmp_out("hydrate"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["E_MH"].get<double>() / 1e6, 325.8, 0.1);
  EXPECT_NEAR(j["sigma_c"].get<double>() / 1e6, 19.13, 0.01);
  EXPECT_NEAR(j["sigma_t"].get<double>() / 1e6, 10.62, 0.01);
  EXPECT_NEAR(j["P_eq"].get<double>() / 1e6, 2.9, 1e-6);
}

TEST(Cli, BadInputIsOneLineExitTwoNoOutput)
{
  const char *cases[] = {
    "surrogate --set state/sigma_w=2e6",     // unstable hydrate
    "surrogate --set state/S_MH=0.1",        // below S_MH0
    "surrogate --set state/nonsense=1",      // unknown key
    "surrogate --set state/T=abc",           // not a number
    "surrogate /nonexistent/input.prm",      // missing file
    "frobnicate",                            // unknown command
  };
  for (const char *c : cases)
    {
      const auto d = tmp_out("bad");
      const auto r = run(std::string(c) + " --output " + d);
      EXPECT_EQ(r.code, 2) << c << ": " << r.err;
      ASSERT_FALSE(r.err.empty()) << c;
      EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
      EXPECT_FALSE(fs::exists(d)) << c << " left output behind";
      EXPECT_TRUE(r.out.empty()) << c;
    }
}

TEST(Cli, PrintParametersIsAValidPrmFile)
{
  const auto r = run("surrogate --print-parameters");
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("set sigma_w = 10000000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[Pa]"), std::string::npos);
  const std::string f = testing::TempDir() + "printed.prm";
  std::ofstream(f) << r.out;
  const auto again = run("surrogate " + f + " --json --output " + tmp_out("again"));
  EXPECT_EQ(again.code, 0) << again.err;
}
