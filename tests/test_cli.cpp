// The `mhbs` program end to end: check values through --json, and the bad-input
// contract (one line, exit code 2, no output written).
#include "tests/cli_runner.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

using mhbs::test::run_mhbs;

namespace
{
  mhbs::test::CliResult run(const std::string &args) { return run_mhbs(args); }
  std::string           tmp_out(const std::string &name) { return mhbs::test::fresh_output_dir(name); }
} // namespace

TEST(Cli, SurrogateCheckValues)
{
  const auto d = tmp_out("surrogate");
  const auto r = run("surrogate --set state/sigma_w=10e6 --set state/S_MH=0.4 --set state/sigma3=1e6 "
                     "--json --output " +
                     d);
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
      "surrogate --set state/sigma_w=2e6", // unstable hydrate
      "surrogate --set state/S_MH=0.1",    // below S_MH0
      "surrogate --set state/nonsense=1",  // unknown key
      "surrogate --set state/T=abc",       // not a number
      "surrogate /nonexistent/input.prm",  // missing file
      "frobnicate",                        // unknown command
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

namespace
{
  /// The bad-input contract: exit code 2, exactly one line on stderr starting
  /// "mhbs: error: " and containing every one of `words`, nothing on stdout, no output.
  void expect_one_line_error(const std::string &args, std::initializer_list<const char *> words)
  {
    const auto d = tmp_out("contract");
    const auto r = run(args + " --output " + d);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("mhbs: error: ", 0), 0u) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    for (const char *w : words)
      EXPECT_NE(r.err.find(w), std::string::npos) << args << ": '" << w << "' not in: " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
    EXPECT_FALSE(fs::exists(d)) << args << " left output behind";
  }
} // namespace

TEST(Cli, HexAndNonFiniteNumbersAreOneLineErrors)
{
  // Issue 7, item 8: was "internal error", exit 1.
  expect_one_line_error("hydrate --set state/sigma_w=0x989680", {"state/sigma_w", "0x989680"});
  expect_one_line_error("hydrate --set state/sigma_w=inf", {"state/sigma_w"});
  expect_one_line_error("hydrate --set state/T=nan", {"state/T"});
}

TEST(Cli, UnreadablePrmFileIsAnError)
{
  // Issue 7, item 9: a directory was taken as an empty file (exit 0).
  expect_one_line_error(std::string("hydrate ") + MHBS_SOURCE_DIR + "/examples", {"examples", "not a regular file"});
  expect_one_line_error("hydrate /dev/zero", {"/dev/zero", "not a regular file"});
}

TEST(Cli, NonFiniteLawResultsAreOneLineErrors)
{
  // Issue 7, item 10: "E50": null, exit 0.
  expect_one_line_error("surrogate --set laws/a3=-1000", {"laws/a3", "Eq 12"});
  expect_one_line_error("surrogate --set laws/b2=-1000", {"laws/b2", "Eq 14"});
  expect_one_line_error("surrogate --set laws/A4=-1000", {"laws/A4", "Eq 8"});
  // The wellbore with the surrogate: an infinite c was an "elastic" success.
  expect_one_line_error("wellbore --set laws/b2=-1000", {"laws/b2"});
}

TEST(Cli, WellboreInputsNameTheRealKeys)
{
  // sigma_h below the pore pressure was reported as state/sigma3 = -5000000.
  expect_one_line_error("wellbore --set in_situ/sigma_h=5e6", {"in_situ/sigma_h", "5000000", "state/sigma_w"});
  // An in-situ state outside the yield surface (sigma_z = nu (sigma_x + sigma_y) is the
  // minor stress): refused up front instead of six cutbacks blaming the drawdown.
  expect_one_line_error("wellbore --set material/parameters=explicit --set material/phi=3",
                        {"material/phi", "in-situ"});
  // mohr_coulomb@ was taken as refinement 0.
  expect_one_line_error("compare --set compare/variants=mohr_coulomb@", {"compare/variants", "mohr_coulomb@"});
  expect_one_line_error("compare --set compare/variants=mohr_coulomb@+1", {"compare/variants"});
}

TEST(Cli, WellboreFlagsResultsOutsideTheModelsValidity)
{
  const std::string base    = "wellbore --set mesh/global_refinements=2 --set loading/load_steps=5 --json --output ";
  auto              summary = [&](const std::string &set, const char *name) {
    const auto r = run(base + tmp_out(name) + " " + set);
    EXPECT_EQ(r.code, 0) << set << ": " << r.err;
    auto j   = nlohmann::json::parse(r.out);
    j["err"] = r.err;
    return j;
  };
  auto has = [](const nlohmann::json &warnings, const char *text) {
    for (const auto &w : warnings)
      if (w.get<std::string>().find(text) != std::string::npos)
        return true;
    return false;
  };
  const auto plain = summary("", "wb_valid");
  EXPECT_TRUE(plain["warnings"].empty()) << plain["warnings"];
  EXPECT_TRUE(plain.contains("reference"));
  // Mud pressure below the pore pressure, soft rock: a closure of 65 % of a.
  const auto drawdown = summary("--set loading/mud_pressure=5e6 --set material/model=elastic "
                                "--set material/parameters=explicit --set material/E=20e6",
                                "wb_negative");
  EXPECT_TRUE(has(drawdown["warnings"], "negative effective wall pressure")) << drawdown["warnings"];
  EXPECT_TRUE(has(drawdown["warnings"], "small-strain")) << drawdown["warnings"];
  EXPECT_NE(drawdown["err"].get<std::string>().find("mhbs: warning: loading/mud_pressure"), std::string::npos);
  // c = 0 with sigma_z the minor stress at the wall, and injection: no closed form.
  for (const char *set : {"--set material/parameters=explicit --set material/c=0 --set material/phi=20",
                          "--set loading/mud_pressure=18e6"})
    {
      const auto j = summary(set, "wb_noref");
      EXPECT_FALSE(j.contains("reference")) << set;
      EXPECT_TRUE(has(j["warnings"], "closed form does not apply")) << set << ": " << j["warnings"];
    }
}

TEST(Cli, AnEmptyOutputIsRefusedNotTheDefault)
{
  // --output "" (an unset shell variable) wrote to out/<command>: refused in one line.
  const std::string dir = tmp_out("empty_output_cwd");
  fs::create_directories(dir);
  const auto r = run_mhbs("hydrate --set state/sigma_w=10e6 --output ''", "cd '" + dir + "' &&");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err, "mhbs: error: --output = '': allowed: a directory name (omit --output for out/hydrate)\n");
  EXPECT_FALSE(fs::exists(dir + "/out"));
  const auto e = run_mhbs("hydrate --set state/sigma_w=10e6 --output=", "cd '" + dir + "' &&");
  EXPECT_EQ(e.code, 2) << e.err;
  EXPECT_FALSE(fs::exists(dir + "/out"));
}

TEST(Cli, BytesThatAreNotUtf8AreEscapedInErrors)
{
  // A Latin-1 file name and a stray byte in a value: the terminal gets \xNN, never
  // the raw byte (which is not valid UTF-8); valid UTF-8 (a degree sign) stays.
  const auto r = run("surrogate \"$(printf 'caf\\351.prm')\" --output " + tmp_out("latin1"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("caf\\xe9.prm"), std::string::npos) << r.err;
  const auto v = run("surrogate --set \"state/sigma_w=$(printf '1e6\\377')\" --output " + tmp_out("byte"));
  EXPECT_EQ(v.code, 2);
  EXPECT_NE(v.err.find("1e6\\xff"), std::string::npos) << v.err;
  for (const auto &e : {r.err, v.err})
    for (const char ch : e)
      EXPECT_LT(static_cast<unsigned char>(ch), 0x80) << "no raw non-ASCII byte: " << e;
  const auto u = run("surrogate --set state/sigma_w=2e6 --output " + tmp_out("utf8"));
  EXPECT_NE(u.err.find("\xc2\xb0"), std::string::npos) << "the degree sign of 'T = 1 °C' is kept: " << u.err;
}

TEST(Cli, RveSnapshotStepsBeyondTheLoadStepsAreRefused)
{
  // A snapshot after step 99 of 2 never comes: it was ignored without a word.
  const auto d = tmp_out("snap");
  const auto r = run("wellbore --set loading/load_steps=2 --set output/rve_snapshot_steps=1,99 --output " + d);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err, "mhbs: error: output/rve_snapshot_steps = 99: allowed: load steps 1 to loading/load_steps = 2\n");
  EXPECT_FALSE(fs::exists(d));
}

TEST(Cli, AnRveStrainRateThatWouldNeverFinishAnIncrementIsRefused)
{
  // rve/strain_rate = 1e-30 needs ~1e27 DEM steps per increment; it failed after
  // the cutbacks with advice for a gentler drawdown. Refused up front, naming the
  // bound (computed from an upper bound of the time step: the default 0.3 1/s is
  // far above it).
  const std::string fe2 = std::string(MHBS_SOURCE_DIR) + "/examples/wellbore_fem_dem.prm";
  const auto        d   = tmp_out("rate");
  const auto        r   = run("wellbore " + fe2 + " --set rve/strain_rate=1e-30 --output " + d);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("mhbs: error: rve/strain_rate = 1e-30: an increment of rve/max_strain_increment", 0), 0u)
      << r.err;
  EXPECT_NE(r.err.find("allowed: rve/strain_rate >= "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("drawdown"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d));
}
