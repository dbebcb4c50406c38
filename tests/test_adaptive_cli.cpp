// Adaptive surrogate → DEM wellbore and the hard cases of issue 10 §4, as a user
// runs them, on the small FE² case (8 Q2 cells, 72 Gauss points, 200-disk RVEs).
// Each case converges or fails with one line naming the cause (exit code 2).
#include "tests/cli_runner.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

using mhbs::test::fresh_output_dir;
using mhbs::test::run_mhbs;

namespace
{
  const std::string examples   = std::string(MHBS_SOURCE_DIR) + "/examples/";
  const std::string small_case = "wellbore " + examples + "wellbore_fem_dem.prm " + examples +
                                 "surrogate_rve.prm --set mesh/global_refinements=0 --set rve/particles=200 "
                                 "--set output/checkpoint_interval=0 --json";

  nlohmann::json run(const std::string &extra, const std::string &dir)
  {
    const auto r = run_mhbs(small_case + " " + extra + " --output " + dir);
    EXPECT_EQ(r.code, 0) << r.err;
    return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json{};
  }

  struct Cell
  {
    double r;
    int    model, switch_step;
  };

  std::vector<Cell> cells(const std::string &dir)
  {
    std::ifstream     in(dir + "/cells.csv");
    std::string       line;
    std::vector<Cell> c;
    while (std::getline(in, line))
      {
        if (line.empty() || line[0] == '#' || line[0] == 'x')
          continue;
        std::stringstream s(line);
        double            x, y, m, k;
        char              comma;
        s >> x >> comma >> y >> comma >> m >> comma >> k;
        c.push_back({std::hypot(x, y), int(m), int(k)});
      }
    return c;
  }
} // namespace

TEST(AdaptiveCli, MarginOneIsTheFullDemRunBitwise)
{
  // Every point switches at the first step, from the in-situ stress: the RVE is
  // not consolidated again, so the run is the dem_rve run.
  const std::string steps = "--set loading/load_steps=2 --set loading/mud_pressure=14e6";
  const auto        dem   = run(steps + " --set material/model=dem_rve", fresh_output_dir("adaptive_dem"));
  const auto        ad =
      run(steps + " --set material/model=adaptive --set adaptive/switch_margin=1", fresh_output_dir("adaptive_one"));
  ASSERT_FALSE(dem.empty());
  ASSERT_FALSE(ad.empty());
  EXPECT_EQ(ad["model_switches"], 72);
  EXPECT_EQ(ad["dem_points_per_step"], nlohmann::json({72, 72}));
  EXPECT_EQ(ad["wall_displacement"].get<double>(), dem["wall_displacement"].get<double>());
  EXPECT_EQ(ad["newton_iterations"], dem["newton_iterations"]);
}

TEST(AdaptiveCli, OnlyPointsNearTheWallSwitchAndTheyStayDem)
{
  // Isotropic far field: the surrogate's mobilised strength falls with r, so the
  // switched cells form a ring at the wall, growing with the drawdown.
  const auto dir = fresh_output_dir("adaptive_ring");
  const auto j   = run("--set material/model=adaptive --set adaptive/switch_margin=0.8 --set loading/load_steps=3 "
                         "--set rve/particles=400 --set solver/threads=2",
                       dir); // 200-disk RVEs cannot carry the switched wall stresses: 400
  ASSERT_FALSE(j.empty());
  const auto per_step = j["dem_points_per_step"].get<std::vector<long>>();
  ASSERT_EQ(per_step.size(), 3u);
  EXPECT_TRUE(std::is_sorted(per_step.begin(), per_step.end())) << j["dem_points_per_step"];
  EXPECT_GT(per_step.back(), 0) << "t/t_f reaches 0.2 at the innermost Gauss points at 13.5 MPa";
  EXPECT_LT(per_step.back(), 72) << "the far field stays on the surrogate";
  EXPECT_EQ(j["model_switches"].get<long>(), per_step.back());
  double max_dem = 0, min_surrogate = 1e9;
  for (const auto &c : cells(dir))
    if (c.model == 2)
      {
        max_dem = std::max(max_dem, c.r);
        EXPECT_GE(c.switch_step, 1);
      }
    else
      {
        min_surrogate = std::min(min_surrogate, c.r);
        EXPECT_EQ(c.switch_step, -1);
      }
  EXPECT_LT(max_dem, min_surrogate) << "DEM cells lie inside the surrogate cells";
}

TEST(AdaptiveCli, DrawdownBeyondCollapseWithDemPointsFailsNamingTheMudPressure)
{
  const auto r = run_mhbs(small_case +
                          " --set material/model=dem_rve --set loading/mud_pressure=10.5e6 --set loading/load_steps=1 "
                          "--set solver/max_cutbacks=1 --set solver/max_newton_iterations=8 --output " +
                          fresh_output_dir("collapse"));
  EXPECT_EQ(r.code, 2) << r.err;
  // Progress lines may precede it; the error is one line, the last.
  const auto at = r.err.find("mhbs: error: wellbore: no equilibrium at mud pressure");
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("mhbs: error", at + 1), std::string::npos) << "one error line";
  EXPECT_EQ(r.err.find('\n', at), r.err.size() - 1) << r.err;
}

TEST(AdaptiveCli, AVeryLargeLoadStepIsCutBackAndConverges)
{
  // One load step whose RVE increments exceed rve/max_strain_increment: the
  // update fails, the step is halved until the increments fit (the in-situ RVE
  // is stiff: about 3e-4 of wall strain for this 1 MPa step).
  const auto j = run("--set material/model=dem_rve --set loading/load_steps=1 --set loading/mud_pressure=14e6 "
                     "--set rve/max_strain_increment=1e-4",
                     fresh_output_dir("big_step"));
  ASSERT_FALSE(j.empty());
  EXPECT_GT(j["cutbacks"].get<long>(), 0);
  EXPECT_EQ(j["final_load_factor"], 1.0);
  EXPECT_TRUE(j["complete"].get<bool>());
}

namespace
{
  /// A small full-DEM drawdown (200-disk RVEs, 14 MPa in two steps) with `extra` settings.
  mhbs::test::CliResult dem_case(const std::string &extra, const std::string &name)
  {
    return run_mhbs(small_case +
                    " --set material/model=dem_rve --set loading/load_steps=2 "
                    "--set loading/mud_pressure=14e6 " +
                    extra + " --output " + fresh_output_dir(name));
  }

  /// Converged (exit 0, a drawdown that closes the well) or one clean error line (exit 2).
  void expect_converged_or_one_line(const mhbs::test::CliResult &r, const std::string &what)
  {
    if (r.code == 0)
      {
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_TRUE(j["complete"].get<bool>()) << what;
        EXPECT_GT(j["wall_displacement"].get<double>(), 0.0) << what;
        return;
      }
    EXPECT_EQ(r.code, 2) << what << ": " << r.err;
    const auto at = r.err.find("mhbs: error:");
    ASSERT_NE(at, std::string::npos) << what << ": " << r.err;
    EXPECT_EQ(r.err.find('\n', at), r.err.size() - 1) << what << ": one line, the last: " << r.err;
  }
} // namespace

TEST(AdaptiveCli, StronglyAnisotropicFarFieldWithDemPointsConverges)
{
  // σH'/σh' = 6/4 MPa: every RVE is consolidated to the full 2×2 in-situ tensor first.
  const auto r = dem_case("--set in_situ/sigma_H=16e6 --set in_situ/sigma_h=14e6", "aniso");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // The load is the change of the wall traction, σH' − p_w along x and σh' − p_w
  // along y: as in Kirsch's solution the wall closes most along the major stress
  // (θ = 0) and least, here even outwards, across it.
  EXPECT_GT(j["wall_displacement_theta0"].get<double>(), 2 * std::abs(j["wall_displacement_theta90"].get<double>()));
}

TEST(AdaptiveCli, BarelyStableHydrateAndBarelyBondedSandEitherRunOrFailInOneLine)
{
  // σw just above P_eq(1 °C) = 2.9 MPa (the hydrate's stiffness and strength at
  // their lowest), and S_MH just above the bonding threshold S_MH0 = 0.2 (β → 0).
  expect_converged_or_one_line(dem_case("--set state/sigma_w=2.95e6 --set in_situ/sigma_H=7.95e6 "
                                        "--set in_situ/sigma_h=7.95e6 --set loading/mud_pressure=6.95e6",
                                        "near_peq"),
                               "sigma_w = 2.95 MPa");
  expect_converged_or_one_line(dem_case("--set state/S_MH=0.205", "near_smh0"), "S_MH = 0.205");
}

TEST(AdaptiveCli, StoppedAndRestartedAdaptiveRunEndsBitwiseWhereTheFullRunEnds)
{
  // The checkpoint records which points run DEM (and their RVEs), so the restart
  // continues the switched points and switches the others as the full run did.
  const std::string setup = "--set material/model=adaptive --set adaptive/switch_margin=0.8 --set loading/load_steps=3 "
                            "--set rve/particles=400 --set solver/threads=2 --set output/checkpoint_interval=1";
  const auto        full = fresh_output_dir("adaptive_full"), part = fresh_output_dir("adaptive_part"),
             rest = fresh_output_dir("adaptive_rest");
  const auto a    = run(setup, full);
  run(setup + " --set loading/stop_after_steps=2", part);
  const auto b = run(setup + " --set restart/directory=" + part, rest);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(a["wall_displacement"], b["wall_displacement"]);
  EXPECT_EQ(a["dem_points_per_step"], b["dem_points_per_step"]);
  EXPECT_EQ(a["model_switches"], b["model_switches"]);
  // The third step's switches are predicted from the second, committed before the
  // checkpoint: the restart predicts them too (a switch after the step and its
  // recomputation would give the same state, but not these counts).
  EXPECT_EQ(a["model_switches_ahead"], b["model_switches_ahead"]);
  EXPECT_EQ(a["recomputed_steps"], b["recomputed_steps"]);
  std::ifstream     fa(full + "/cells.csv"), fb(rest + "/cells.csv");
  std::stringstream sa, sb;
  sa << fa.rdbuf(), sb << fb.rdbuf();
  EXPECT_EQ(sa.str(), sb.str()) << "models in use and switch steps per cell";
  // Continuing the finished output (after its final checkpoint) keeps the
  // yielding zone: DEM points' last-step breaks are part of their saved state
  // (the plastic radius fell to the wall's, 0.1 m, before).
  ASSERT_GT(a["plastic_radius"].get<double>(), 0.1) << "points must yield beyond the wall for this to mean anything";
  const auto again = fresh_output_dir("adaptive_again");
  const auto c     = run(setup + " --set restart/directory=" + full, again);
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(a["plastic_radius"], c["plastic_radius"]);
  for (const char *f : {"/profile.csv", "/cells.csv", "/wall.csv"})
    {
      std::ifstream     x(full + f), y(again + f);
      std::stringstream sx, sy;
      sx << x.rdbuf(), sy << y.rdbuf();
      EXPECT_EQ(sx.str(), sy.str()) << f;
    }
}

TEST(AdaptiveCli, SwitchingAheadSolvesMostStepsOnceForNearlyTheSameClosure)
{
  // The points the coming step will switch are predicted from the last step and
  // switched before it: fewer steps are solved twice. A point switched ahead
  // runs the DEM at most one step earlier, so the closure moves little (0.03 %
  // on the README demo); 1 % would be a tenth of the surrogate's own error.
  const std::string setup = "--set material/model=adaptive --set adaptive/switch_margin=0.8 --set loading/load_steps=4 "
                            "--set rve/particles=400 --set solver/threads=2 --set adaptive/switch_ahead=";
  const auto        ahead = run(setup + "true", fresh_output_dir("adaptive_ahead"));
  const auto        after = run(setup + "false", fresh_output_dir("adaptive_after"));
  ASSERT_FALSE(ahead.empty());
  ASSERT_FALSE(after.empty());
  EXPECT_EQ(after["model_switches_ahead"], 0);
  EXPECT_GE(after["recomputed_steps"].get<long>(), 2) << "switches after steps 1 and 2 at least";
  EXPECT_GT(ahead["model_switches_ahead"].get<long>(), 0);
  EXPECT_LT(ahead["recomputed_steps"].get<long>(), after["recomputed_steps"].get<long>());
  EXPECT_EQ(ahead["model_switches"], ahead["dem_points_per_step"].back());
  const double ua = ahead["wall_displacement"].get<double>(), ub = after["wall_displacement"].get<double>();
  EXPECT_NEAR(ua, ub, 0.01 * ub);
}
