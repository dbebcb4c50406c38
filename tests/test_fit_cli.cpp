// `mhbs fit` end to end: a campaign table made from the paper's constants gives a
// surrogate.prm that `mhbs surrogate` reads back to the same E50, c, φ.
#include "fit/law_fits.h"
#include "tests/cli_runner.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace mhbs::fit;
using mhbs::test::fresh_output_dir;
using mhbs::test::run_mhbs;

// The campaign's plumbing is under test here, not the rate: the fast, rate-inflated
// loading of the earlier biaxial default (1 s⁻¹, no pauses) keeps these runs at seconds.
#define FAST_LOADING "--set test/strain_rate=1 --set test/pause_on_break=false "

TEST(FitCli, FittedPrmReproducesTheSurrogate)
{
  const MacroLawConstants paper;
  const std::string       table = testing::TempDir() + "mhbs_fit_cli_campaign.csv";
  {
    std::ofstream f(table);
    f << campaign_table_header();
    for (double sw : {5e6, 10e6, 20e6})
      for (double S : {0.3, 0.5})
        for (double s3 : {1e6, 3e6})
          for (double rho : {880.0, 920.0})
            {
              CampaignRecord r;
              r.state.hydrate = {sw, 1.0, rho};
              r.state.S_MH    = S;
              r.state.sigma3  = s3;
              r.E50           = E50_eq12(r.state, paper);
              r.c             = cohesion_eq14(r.state, paper);
              r.phi           = friction_angle_eq16(r.state, paper);
              f << campaign_table_row(r);
            }
  }
  const auto d = fresh_output_dir("fit");
  const auto fit =
      run_mhbs("fit --set fit/table=" + table + " --set laws/a2=1.0 --set laws/c1=0.5 --json --output " + d);
  ASSERT_EQ(fit.code, 0) << fit.err;
  const auto j = nlohmann::json::parse(fit.out);
  EXPECT_GT(j["laws"]["eq12"]["r2"].get<double>(), 1 - 1e-10);
  ASSERT_TRUE(std::filesystem::exists(d + "/surrogate.prm"));
  // The fitted file as a second .prm overrides the laws section (start values were off).
  const auto s = run_mhbs("surrogate " + d + "/surrogate.prm --set state/sigma_w=10e6 --json --output " +
                          fresh_output_dir("fit_surrogate"));
  ASSERT_EQ(s.code, 0) << s.err;
  const auto m = nlohmann::json::parse(s.out);
  EXPECT_NEAR(m["E50"].get<double>() / 1e6, 107.3, 0.05);
  EXPECT_NEAR(m["phi"].get<double>(), 18.85, 0.005);
  const auto bad = run_mhbs("fit --set fit/table=/nonexistent.csv --output " + fresh_output_dir("fit_bad"));
  EXPECT_EQ(bad.code, 2);
}

TEST(CampaignCli, SmallCampaignFitsTheLaws)
{
  // 2 S_MH x 2 sigma_w x 2 sigma3' on 300 disks to 3 % strain (~10 s): the table has
  // 8 tests, cohesion rises with sigma_w in each sample (the paper's Fig 15), and the
  // fitted surrogate.prm is a valid input of `mhbs surrogate`. The fits' quality on
  // such a small campaign is not asserted.
  const auto d = fresh_output_dir("campaign");
  const auto r = run_mhbs("campaign --set sample/particles=300 --set test/max_strain=0.03 " FAST_LOADING
                          "--set campaign/S_MH_values=0.3,0.5 --set campaign/sigma_w_values=5e6,20e6 "
                          "--set campaign/sigma3_values=1e6,2e6 --json --output " +
                          d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["tests"], 8);
  for (const auto &s : j["samples"])
    {
      ASSERT_EQ(s["peak_fits"].size(), 2u);
      EXPECT_GT(s["peak_fits"][1]["c"].get<double>(), s["peak_fits"][0]["c"].get<double>()) << s.dump();
    }
  for (const char *law : {"eq8", "eq10a", "eq10b", "eq12", "eq14", "eq16"})
    EXPECT_TRUE(j["laws"].contains(law)) << law;
  EXPECT_TRUE(std::filesystem::exists(d + "/campaign.csv"));
  EXPECT_TRUE(std::filesystem::exists(d + "/S_MH_0.3/curve.csv"));
  const auto s = run_mhbs("surrogate " + d + "/surrogate.prm --json --output " + fresh_output_dir("campaign_s"));
  EXPECT_EQ(s.code, 0) << s.err;
  const auto bad = run_mhbs("campaign --set campaign/sigma3_values=1e6 --output " + fresh_output_dir("campaign_bad"));
  EXPECT_EQ(bad.code, 2);
}

TEST(CampaignCli, SaturationsPassThroughExactlyAndNeverShareADirectory)
{
  // Issue 7, item 12: std::to_string rounded S_MH to 6 decimals, so these two
  // collapsed into one directory S_MH_0.3 (the second overwriting the first).
  const auto d = fresh_output_dir("campaign_exact");
  const auto r = run_mhbs("campaign --set sample/particles=60 --set test/max_strain=0.002 " FAST_LOADING
                          "--set campaign/S_MH_values=0.3000001,0.3000004 --set campaign/sigma_w_values=5e6 "
                          "--set campaign/sigma3_values=1e6,2e6 --json --output " +
                          d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["samples"].size(), 2u);
  EXPECT_EQ(j["samples"][0]["S_MH_target"].get<double>(), 0.3000001);
  EXPECT_EQ(j["samples"][1]["S_MH_target"].get<double>(), 0.3000004);
  EXPECT_NE(j["samples"][0]["directory"], j["samples"][1]["directory"]);
  for (const auto &s : j["samples"])
    EXPECT_TRUE(std::filesystem::exists(d + "/" + s["directory"].get<std::string>() + "/summary.json")) << s;
  const auto dup =
      run_mhbs("campaign --set campaign/S_MH_values=0.3,0.30 --output " + fresh_output_dir("campaign_dup"));
  EXPECT_EQ(dup.code, 2) << dup.err;
  EXPECT_NE(dup.err.find("campaign/S_MH_values"), std::string::npos) << dup.err;
  // Just above S_MH0 = 0.2 is valid; it was rejected as "state/S_MH = 0.2".
  const auto low = run_mhbs("campaign --set campaign/S_MH_values=0.2000001 --set bond/S_MH0=0.2000001 --output " +
                            fresh_output_dir("campaign_low"));
  EXPECT_EQ(low.code, 2) << low.err;
  EXPECT_NE(low.err.find("0.2000001 "), std::string::npos) << low.err;
  EXPECT_EQ(low.err.find("= 0.2:"), std::string::npos) << low.err;
}

TEST(CampaignCli, HostSandIsRefusedWithOneLine)
{
  // It ended in "internal error: [json.exception.type_error.302]" (exit 1): host
  // sand has no sigma_w, which the campaign table needs.
  const auto d = mhbs::test::fresh_output_dir("campaign_host");
  const auto r = mhbs::test::run_mhbs("campaign --set bond/enabled=false --set sample/particles=200 "
                                      "--set campaign/S_MH_values=0.4 --output " +
                                      d);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("mhbs: error: bond/enabled = false", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
}
