// `mhbs validate` end to end on a tiny validation (a 60-disk walled test, RVEs of
// 24 and 40 disks, two seeds, 0.4 % axial strain): every file with finite
// values and the summary's keys, the same σ3' on both kinds of run read from
// their own outputs, --resume, and the bad-input contract.
#include "tests/cli_runner.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using mhbs::test::fresh_output_dir;
using mhbs::test::run_mhbs;
namespace fs = std::filesystem;

namespace
{
  // The plumbing is under test, not the rate: the fast loading (1/s, no pauses)
  // keeps a run at a second.
  std::string tiny_validation()
  {
    return "validate --set sample/particles=60 --set test/max_strain=0.004 --set test/strain_rate=1 "
           "--set test/pause_on_break=false --set test/hold_steps=0 --set validate/rve_particles=24,40 "
           "--set validate/seeds=1,2 --set validate/strain_increment=1e-3";
  }

  std::string file_text(const std::string &path)
  {
    std::ostringstream o;
    o << std::ifstream(path).rdbuf();
    return o.str();
  }

  /// The rows of a CSV file (comment and header lines skipped), split at commas.
  std::vector<std::vector<std::string>> csv_rows(const std::string &path)
  {
    std::vector<std::vector<std::string>> rows;
    std::istringstream                    in(file_text(path));
    std::string                           line;
    bool                                  header = true;
    while (std::getline(in, line))
      {
        if (line.empty() || line[0] == '#')
          continue;
        if (header)
          {
            header = false;
            continue;
          }
        std::vector<std::string> cells;
        std::istringstream       l(line);
        for (std::string c; std::getline(l, c, ',');)
          cells.push_back(c);
        rows.push_back(cells);
      }
    return rows;
  }

  void expect_one_line_error(const std::string &set, const std::string &parameter)
  {
    const auto d = fresh_output_dir("bad");
    const auto r = run_mhbs(tiny_validation() + " " + set + " --output " + d);
    EXPECT_EQ(r.code, 2) << set << ": " << r.err;
    EXPECT_EQ(r.err.rfind("mhbs: error: " + parameter, 0), 0u) << set << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << set << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << set;
    EXPECT_FALSE(fs::exists(d)) << set << " left output behind";
  }
} // namespace

TEST(ValidateCli, TinyValidationWritesEveryFileWithFiniteValuesAndBothPathsHoldTheSameSigma3)
{
  const auto d = fresh_output_dir("tiny");
  const auto r = run_mhbs(tiny_validation() + " --json --output " + d);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char *f : {"validation.csv", "runs.csv", "curves.csv", "summary.json", "checkpoint_validate.json"})
    EXPECT_TRUE(fs::exists(d + "/" + f)) << f;
  EXPECT_NE(r.err.find("mhbs validate: 6/6 rve 40 disks seed 2: peak t"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_EQ(j["runs_planned"], 6);
  ASSERT_EQ(j["groups"].size(), 3u);
  for (const char *key : {"sigma_w", "sigma3", "walled_particles", "rve_particles", "seeds", "agrees_from", "runs",
                          "contact_updates", "wall_time_s", "files"})
    EXPECT_TRUE(j.contains(key)) << key;
  // Per group every measure has a finite mean, sd and standard error (two seeds
  // that differ), and each RVE size a verdict on peak t and E50.
  for (const auto &g : j["groups"])
    {
      EXPECT_EQ(g["seeds"], 2);
      for (const char *m : {"peak_t", "axial_strain_at_peak", "E50", "residual_t", "intact_bond_fraction_at_peak"})
        for (const char *k : {"mean", "sd", "standard_error"})
          EXPECT_TRUE(g[m][k].is_number()) << g["sample"] << " " << g["particles"] << " " << m << " " << k;
      if (g["sample"] == "rve")
        for (const char *m : {"peak_t", "E50"})
          EXPECT_TRUE(g["agreement"][m]["agrees"].is_boolean()) << g;
    }
  EXPECT_EQ(j["groups"][0]["sample"], "walled");
  EXPECT_EQ(j["groups"][2]["particles"], 40);
  // validation.csv: 3 groups × 6 measures, every mean finite but ψ's (a run
  // without a dilation after the peak has none).
  const auto rows = csv_rows(d + "/validation.csv");
  ASSERT_EQ(rows.size(), 18u);
  for (const auto &row : rows)
    if (row[3] != "dilatancy_angle")
      EXPECT_TRUE(std::isfinite(std::stod(row[5]))) << row[0] << " " << row[1] << " " << row[3];
  // The same σ3' on both paths, read from their own outputs: runs.csv's mean
  // lateral stress (walls, cell servo) and every curves.csv point within 3 % of
  // state/sigma3 = 1 MPa (the walls' servo follows the fast shear within ~1 %,
  // the cell servo holds 0.2 % after each increment). A run at another σ3'
  // loses it: checked once with the RVE's path at 1.5 σ3', which fails here.
  const auto runs = csv_rows(d + "/runs.csv");
  ASSERT_EQ(runs.size(), 6u);
  std::map<std::string, int> kinds;
  for (const auto &row : runs)
    {
      ++kinds[row[0]];
      EXPECT_NEAR(std::stod(row[9]), 1e6, 0.03e6) << row[0] << " " << row[1] << " seed " << row[2];
      EXPECT_GT(std::stod(row[3]), 0.1e6) << "the run must shear the sample (peak t)";
      EXPECT_GT(std::stod(row[11]), 0) << "contact updates";
    }
  EXPECT_EQ(kinds["walled"], 2);
  EXPECT_EQ(kinds["rve"], 4);
  std::size_t points = 0;
  for (const auto &row : csv_rows(d + "/curves.csv"))
    {
      ++points;
      EXPECT_NEAR(std::stod(row[7]), 1e6, 0.03e6) << row[0] << " " << row[1] << " at " << row[3];
    }
  EXPECT_GT(points, 6u * 4);
}

TEST(ValidateCli, AStoppedValidationResumesToTheUninterruptedFiles)
{
  // Stopped after three runs, continued with --resume: validation.csv and
  // curves.csv byte for byte those of one uninterrupted run (runs.csv differs in
  // the wall times of the runs redone); a changed parameter is refused.
  const auto full = fresh_output_dir("full"), d = fresh_output_dir("stopped");
  ASSERT_EQ(run_mhbs(tiny_validation() + " --output " + full).code, 0);
  const auto stopped = run_mhbs(tiny_validation() + " --set validate/stop_after_runs=3 --json --output " + d);
  ASSERT_EQ(stopped.code, 0) << stopped.err;
  EXPECT_FALSE(nlohmann::json::parse(stopped.out)["complete"].get<bool>());
  EXPECT_EQ(nlohmann::json::parse(stopped.out)["runs"].size(), 3u);
  mhbs::test::expect_resume_refused(tiny_validation() + " --set contact/mu=0.45", d,
                                    "mhbs: error: contact/mu = 0.45: changed since the interrupted validation");
  const auto resumed = mhbs::test::expect_resumed(tiny_validation() + " --set validate/parallel_runs=2", d,
                                                  "resuming after 3 finished run(s)");
  // Only the three unfinished runs are run again (the walled ones came first):
  // identical files alone would not show it, the runs are deterministic.
  EXPECT_EQ(resumed.err.find("start walled"), std::string::npos) << resumed.err;
  EXPECT_NE(resumed.err.find("start rve 40 disks seed 2"), std::string::npos) << resumed.err;
  for (const char *f : {"validation.csv", "curves.csv"})
    EXPECT_EQ(file_text(full + "/" + f), file_text(d + "/" + f)) << f;
}

TEST(ValidateCli, BadSizesNoSeedsAndIgnoredListsAreOneLineErrors)
{
  expect_one_line_error("--set validate/rve_particles=10", "validate/rve_particles");         // below 16 disks
  expect_one_line_error("--set validate/rve_particles=100,abc", "validate/rve_particles");    // not a number
  expect_one_line_error("--set validate/rve_particles=200,200", "validate/rve_particles");    // repeated
  expect_one_line_error("--set validate/rve_particles=150.5", "validate/rve_particles");      // not an integer
  expect_one_line_error("--set validate/rve_particles=", "validate/rve_particles");           // none
  expect_one_line_error("--set validate/seeds=", "validate/seeds");                           // no seeds
  expect_one_line_error("--set validate/seeds=1,1", "validate/seeds");                        // repeated
  expect_one_line_error("--set validate/strain_increment=0.01", "validate/strain_increment"); // > max_strain
  expect_one_line_error("--set test/sigma3_values=1e6,2e6", "test/sigma3_values");            // would be ignored
  expect_one_line_error("--set state/sigma_w=1e6", "state/sigma_w");                          // unstable hydrate
}
