// `mhbs fit` end to end: a campaign table made from the paper's constants gives a
// surrogate.prm that `mhbs surrogate` reads back to the same E50, c, φ.
#include "fit/law_fits.h"
#include "tests/cli_runner.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace mhbs::fit;
using mhbs::test::fresh_output_dir;
using mhbs::test::run_mhbs;
using mhbs::test::working_dir_of;
namespace fs = std::filesystem;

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
  {
    // law_curves.csv: each law along the table's σw range at each saturation and
    // σ3' of the table (the first row's T and ρ); here the exact data's law.
    std::ifstream     curves(d + "/law_curves.csv");
    std::string       line;
    int               rows   = 0;
    const std::string prefix = "eq12,E50,0.3,5000000,1000000,";
    while (std::getline(curves, line))
      if (line.rfind(prefix, 0) == 0)
        {
          MacroState st;
          st.hydrate = {5e6, 1.0, 880.0}, st.S_MH = 0.3, st.sigma3 = 1e6;
          EXPECT_NEAR(std::stod(line.substr(prefix.size())) / E50_eq12(st, paper), 1, 1e-6) << line;
          ++rows;
        }
    EXPECT_EQ(rows, 1);
  }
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

TEST(FitCli, SeveralTablesFitAsTheirConcatenation)
{
  // Campaigns of different seeds, fitted together: `fit/table = a.csv, b.csv` must
  // give the fit of the one table holding both (the same constants to the last
  // printed digit, the same points), and an empty entry is refused with one line.
  const std::string        shipped = std::string(MHBS_SOURCE_DIR) + "/fit/data/dem_campaign.csv";
  std::ifstream            in(shipped);
  std::string              line, header;
  std::vector<std::string> rows;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#')
      (header.empty() ? header : rows.emplace_back()) = line;
  ASSERT_GT(rows.size(), 10u);
  const std::string a = testing::TempDir() + "mhbs_fit_part_a.csv", b = testing::TempDir() + "mhbs_fit_part_b.csv";
  std::ofstream     fa(a), fb(b);
  fa << header << '\n', fb << "# the second part\n" << header << '\n';
  for (std::size_t i = 0; i < rows.size(); ++i)
    (i < rows.size() / 3 ? fa : fb) << rows[i] << '\n';
  fa.close(), fb.close();
  const auto whole = run_mhbs("fit --set fit/table=" + shipped + " --json --output " + fresh_output_dir("fit_whole"));
  const auto parts =
      run_mhbs("fit --set 'fit/table=" + a + " , " + b + "' --json --output " + fresh_output_dir("fit_parts"));
  ASSERT_EQ(whole.code, 0) << whole.err;
  ASSERT_EQ(parts.code, 0) << parts.err;
  const auto jw = nlohmann::json::parse(whole.out), jp = nlohmann::json::parse(parts.out);
  EXPECT_EQ(jp["records"], jw["records"]);
  EXPECT_EQ(jp["laws"], jw["laws"]);
  const auto bad = run_mhbs("fit --set 'fit/table=" + a + ",,' --output " + fresh_output_dir("fit_parts_bad"));
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("fit/table"), std::string::npos) << bad.err;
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

namespace
{
  std::string file_text(const std::string &path)
  {
    std::ostringstream o;
    o << std::ifstream(path).rdbuf();
    return o.str();
  }

  // Two seeds x two saturations of 60 disks (four samples, ~1 s): what a long
  // campaign does, at a size a test can repeat.
  std::string seeded_campaign(int particles = 60)
  {
    return "campaign --set sample/particles=" + std::to_string(particles) +
           " --set test/max_strain=0.002 " FAST_LOADING "--set campaign/S_MH_values=0.3,0.5 "
           "--set campaign/sigma_w_values=5e6,10e6 --set campaign/sigma3_values=1e6,2e6 --set campaign/seeds=1,2";
  }

  void expect_same_campaign(const std::string &a, const std::string &b)
  {
    for (const char *f : {"campaign.csv", "campaign_stats.csv", "law_curves.csv", "surrogate.prm",
                          "S_MH_0.3_seed_1/curve.csv", "S_MH_0.5_seed_2/curve.csv", "S_MH_0.5_seed_2/breaks.csv"})
      {
        ASSERT_TRUE(fs::exists(b + "/" + f)) << f;
        EXPECT_EQ(file_text(a + "/" + f), file_text(b + "/" + f)) << f;
      }
    auto laws = [](const std::string &d) { return nlohmann::json::parse(std::ifstream(d + "/summary.json"))["laws"]; };
    EXPECT_EQ(laws(a), laws(b));
  }
} // namespace

TEST(CampaignCli, SeedsGiveErrorBarsAndAStoppedCampaignResumesToTheSameResults)
{
  // One sample per seed and S_MH; campaign_stats.csv carries the seed scatter of
  // each state. A campaign stopped after one sample and continued with --resume
  // gives the uninterrupted campaign's files byte for byte; --resume with a
  // changed parameter is refused, naming it; two workers give the same bytes.
  const auto full = fresh_output_dir("seeded_full"), d = fresh_output_dir("seeded_stopped");
  const auto r = run_mhbs(seeded_campaign() + " --json --output " + full);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["tests"], 16);
  EXPECT_EQ(j["samples"].size(), 4u);
  ASSERT_EQ(j["states"].size(), 8u);
  for (const auto &st : j["states"])
    {
      EXPECT_EQ(st["n"], 2);
      EXPECT_GT(st["E50"][1].get<double>(), 0) << st; // two seeds, two samples: they differ
    }
  // The error bars are the two seeds' sample standard deviation: by hand from the table.
  const auto rows = read_campaign_table(full + "/campaign.csv");
  ASSERT_EQ(rows.size(), 16u);
  EXPECT_EQ(rows[0].seed, 1);
  EXPECT_EQ(rows[15].seed, 2);
  const double e1 = rows[0].E50, e2 = rows[8].E50; // S 0.3, σw 5, σ3' 1 of seeds 1 and 2
  EXPECT_NEAR(j["states"][0]["E50"][1].get<double>(), std::abs(e1 - e2) / std::sqrt(2.0), 1e-9 * e1);

  // Four workers from the start: all read the shared parameters at once (reads
  // that entered deal.II subsections crashed or read another section's value;
  // an unguarded read beside the workers failed ~1 in 150 runs with exit 2).
  // Several runs, each the same bytes.
  for (int run = 0; run < 4; ++run)
    {
      const auto par = fresh_output_dir("seeded_parallel");
      const auto pr  = run_mhbs(seeded_campaign() + " --set campaign/parallel_samples=4 --output " + par);
      ASSERT_EQ(pr.code, 0) << "run " << run << ": " << pr.err;
      expect_same_campaign(full, par);
    }

  const auto stopped = run_mhbs(seeded_campaign() + " --set campaign/stop_after_samples=1 --json --output " + d);
  ASSERT_EQ(stopped.code, 0) << stopped.err;
  EXPECT_FALSE(nlohmann::json::parse(stopped.out)["complete"].get<bool>());
  EXPECT_TRUE(fs::exists(d + "/checkpoint_campaign.json"));
  EXPECT_FALSE(fs::exists(d + "/S_MH_0.5_seed_1"));
  mhbs::test::expect_resume_refused(seeded_campaign() + " --set contact/mu=0.45", d,
                                    "mhbs: error: contact/mu = 0.45: changed since the interrupted campaign");
  mhbs::test::expect_resumed(seeded_campaign() + " --set campaign/parallel_samples=2", d,
                             "resuming after 1 finished sample");
  expect_same_campaign(full, d); // resumed on two workers: the same bytes
}

TEST(CampaignCli, KilledCampaignResumesWithTheReadmeCommand)
{
  // SIGKILL (no handler runs) once the first sample is recorded; the same command
  // with --resume adopts the dead run's directory, skips the finished sample and
  // ends with the uninterrupted campaign's files.
  // 200 disks: ~1 s per sample, so the kill lands while samples 2-4 run.
  const auto full = fresh_output_dir("killed_full"), d = fresh_output_dir("killed");
  const auto args = seeded_campaign(200);
  ASSERT_EQ(run_mhbs(args + " --output " + full).code, 0);
  const auto [work, killed] = mhbs::test::kill_when_written(args, d, "checkpoint_campaign.json");
  ASSERT_TRUE(killed) << "the campaign finished before it could be killed";
  ASSERT_FALSE(fs::exists(d));
  ASSERT_TRUE(fs::exists(work + "/checkpoint_campaign.json"));
  const auto resumed = run_mhbs(args + " --output " + d + " --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("resuming after"), std::string::npos) << resumed.err;
  EXPECT_FALSE(fs::exists(work)) << "the adopted working directory became the output";
  expect_same_campaign(full, d);
}

TEST(CampaignCli, DemCampaignPresetIsTheFitOfTheShippedCampaign)
{
  // `laws/preset = dem_campaign` holds the constants that `mhbs fit` gives for the
  // shipped campaign tables (fit/data/dem_campaign*.csv, README "Campaign and fits"):
  // refitting the table reproduces every preset constant, so the preset can be
  // regenerated and is not a hand-edited set. A constant given explicitly overrides
  // the preset's.
  const std::string data = std::string(MHBS_SOURCE_DIR) + "/fit/data/";
  // seeds 1-3, seeds 4-9, the σ3' sweep that resolves t6 (freed)
  const std::string table =
      data + "dem_campaign.csv," + data + "dem_campaign_seeds_4_9.csv," + data + "dem_sweep_sigma3.csv";
  const auto r =
      run_mhbs("fit --set fit/table=" + table + " --set fit/free=t6 --json --output " + fresh_output_dir("preset"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto              laws    = nlohmann::json::parse(r.out)["laws"];
  const MacroLawConstants preset  = std::find_if(law_presets().begin(), law_presets().end(), [](const auto &p) {
                                     return std::string(p.name) == "dem_campaign";
                                   })->constants;
  int                     checked = 0;
  for (const auto &l : mhbs::fit::laws())
    {
      ASSERT_TRUE(laws.contains(l.key)) << l.key;
      auto fitted_constants = l.constants;
      for (const auto &g : l.given)
        if (std::string(g.first) == "t6")
          fitted_constants.push_back(g); // fit/free = t6
        else                             // what the fit took as given: the defaults
          EXPECT_EQ(preset.*g.second, MacroLawConstants{}.*g.second) << l.key << " " << g.first;
      for (const auto &[name, member] : fitted_constants)
        {
          const double fitted = laws[l.key]["constants"][name].get<double>();
          EXPECT_NEAR(preset.*member, fitted, 1e-6 * std::abs(fitted) + 1e-12) << l.key << " " << name;
          ++checked;
        }
    }
  EXPECT_EQ(checked, 35); // 18 of the paper's forms, 6 + 3 + 4 + 4 of the alternatives
  const auto surrogate = [](const std::string &extra) {
    const auto s = run_mhbs("surrogate --set laws/preset=dem_campaign --set state/sigma_w=10e6 --set state/S_MH=0.4 "
                            "--set state/sigma3=1e6 --json " +
                            extra + " --output " + fresh_output_dir("preset_s"));
    EXPECT_EQ(s.code, 0) << s.err;
    return nlohmann::json::parse(s.out);
  };
  MacroState st;
  st.hydrate = {10e6, 1.0, 900.0}, st.S_MH = 0.4, st.sigma3 = 1e6;
  const auto j = surrogate("");
  // The preset's surrogate uses the best fit of each quantity (R² in the README).
  EXPECT_EQ(preset.E50_law, "E50_transition");
  EXPECT_EQ(preset.c_law, "c_linear");
  EXPECT_EQ(preset.phi_law, "phi_decay");
  EXPECT_DOUBLE_EQ(j["E50"].get<double>(), E50_transition(st, preset));
  EXPECT_DOUBLE_EQ(j["c"].get<double>(), cohesion_linear(st, preset));
  EXPECT_DOUBLE_EQ(j["phi"].get<double>(), friction_angle_decay(st, preset));
  EXPECT_DOUBLE_EQ(surrogate("--set laws/phi_law=eq16")["phi"].get<double>(), friction_angle_eq16(st, preset));
  MacroLawConstants changed = preset;
  changed.g1                = 0.5;
  EXPECT_DOUBLE_EQ(surrogate("--set laws/g1=0.5")["c"].get<double>(), cohesion_linear(st, changed));
}
