// FE²: `mhbs wellbore` with a bonded DEM RVE at every Gauss point, as a user
// runs it, on a small case (8 Q2 cells, 72 Gauss points, 200-disk RVEs, a small
// drawdown in two load steps): it converges, its result does not depend on the
// thread count, a run stopped at a checkpoint and restarted ends bitwise where
// the uninterrupted run ends, and in the elastic range the wall closure agrees
// with the closed form computed with the RVE's own probed stiffness.
#include "tests/cli_runner.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

namespace fs = std::filesystem;
using mhbs::test::fresh_output_dir;
using mhbs::test::run_mhbs;

namespace
{
  const std::string small_case = std::string("wellbore ") + MHBS_SOURCE_DIR +
                                 "/examples/wellbore_fem_dem.prm --set mesh/global_refinements=0 "
                                 "--set rve/particles=200 --set loading/load_steps=2 "
                                 "--set loading/mud_pressure=14e6 --set output/checkpoint_interval=1 --json";

  std::string file(const std::string &path)
  {
    std::ifstream     in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  nlohmann::json run(const std::string &extra, const std::string &dir, const std::string &prefix = "")
  {
    const auto r = run_mhbs(small_case + " " + extra + " --output " + dir, prefix);
    EXPECT_EQ(r.code, 0) << r.err;
    return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json{};
  }
} // namespace

TEST(FemDemCli, SmallWellboreConvergesIndependentOfTheThreadCount)
{
  // Every Gauss point is independent and a point's RVE runs serially, so 1 and
  // 2 threads must give the same files bit for bit.
  const auto d1 = fresh_output_dir("t1"), d2 = fresh_output_dir("t2");
  const auto a = run("--set solver/threads=1 --set output/rve_snapshot_steps=1,2", d1),
             b = run("--set solver/threads=2", d2);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(a["model"], "dem_rve");
  EXPECT_EQ(a["dem_points"], 72);
  EXPECT_EQ(a["gauss_points"], 72);
  EXPECT_GT(a["contact_updates"].get<double>(), 1e5);
  EXPECT_EQ(a["cutbacks"], 0);
  EXPECT_GT(a["wall_displacement"].get<double>(), 0.0) << "a drawdown closes the well";
  // The default in-situ formation bonds the host sand at each point's stress:
  // the RVEs keep their bonds through the preparation (the 90 %).
  EXPECT_GE(a["intact_bond_fraction"]["prepared_min"].get<double>(), 0.9);
  EXPECT_LE(a["intact_bond_fraction"]["final_mean"].get<double>(), a["intact_bond_fraction"]["prepared_mean"]);
  for (const auto &n : a["newton_iterations_per_step"])
    EXPECT_LE(n.get<int>(), 15);
  for (const char *f : {"wall.csv", "profile.csv"})
    EXPECT_EQ(file(d1 + "/" + f), file(d2 + "/" + f)) << f;
  EXPECT_EQ(a["wall_displacement"], b["wall_displacement"]);
  // The RVE at the wall on θ = 0 as particles and bonds, at the asked steps only.
  for (const char *f : {"rve_wall_0001_particles.vtp", "rve_wall_0002_particles.vtp", "rve_wall_0002_bonds.vtp"})
    {
      EXPECT_NE(file(d1 + "/" + f).find("<Piece NumberOfPoints=\"200\""), std::string::npos) << f;
      EXPECT_NE(std::find(a["files"].begin(), a["files"].end(), f), a["files"].end()) << f << " listed";
    }
  EXPECT_FALSE(fs::exists(d2 + "/rve_wall_0002_bonds.vtp")) << "not asked for";
}

TEST(FemDemCli, StoppedAndRestartedRunEndsBitwiseWhereTheFullRunEnds)
{
  // The checkpoint holds every RVE (particles, pair and bond histories, cell):
  // the second half of a restarted run repeats the full run's exactly.
  const auto full = fresh_output_dir("full"), part = fresh_output_dir("part"), rest = fresh_output_dir("rest");
  const auto a = run("", full);
  run("--set loading/stop_after_steps=1", part);
  ASSERT_TRUE(fs::exists(part + "/checkpoint.000001.0.h5"));
  const auto b = run("--set restart/directory=" + part, rest);
  ASSERT_FALSE(b.empty());
  for (const char *f : {"wall.csv", "profile.csv"})
    EXPECT_EQ(file(full + "/" + f), file(rest + "/" + f)) << f;
  EXPECT_EQ(a["wall_displacement"], b["wall_displacement"]);
  EXPECT_EQ(a["contact_updates"], b["contact_updates"]) << "the cost counters are part of the RVE state";
}

TEST(FemDemCli, ElasticRangeWallClosureMatchesKirschWithTheProbedTangent)
{
  // Isotropic far field p0' = 5 MPa, wall p' from 5 to 4.5 MPa: Kirsch gives a
  // wall closure u = Δp a / (2G), independent of ν. G of the RVE from its probed
  // in-plane tangent (Mandel: C_xy,xy = 2G; an isotropic medium also has
  // C_xx,xx − C_xx,yy = 2G). Tolerance: the spread of the two G estimates (the
  // RVE's fabric anisotropy and probe noise), plus 5 % for the bond breaks and
  // contact changes of the step (the tangent is probed at 1e-4 strain, the wall
  // strain is a few 1e-4) and the coarse mesh (8 Q2 cells: < 1 % on Kirsch).
  const auto d = fresh_output_dir("kirsch");
  const auto j = run("--set loading/mud_pressure=14.5e6", d);
  ASSERT_FALSE(j.empty());
  const auto  &C  = j["initial_tangent"];
  const double G1 = 0.5 * C[8].get<double>(),
               G2 = 0.25 * (C[0].get<double>() + C[4].get<double>()) - 0.25 * (C[1].get<double>() + C[3].get<double>());
  const double G = 0.5 * (G1 + G2), a = 0.1, dp = 0.5e6;
  ASSERT_GT(G1, 0.0);
  ASSERT_GT(G2, 0.0);
  const double kirsch = dp * a / (2 * G), fe2 = j["wall_displacement"].get<double>();
  const double tol = std::abs(G1 - G2) / G + 0.05;
  EXPECT_NEAR(fe2 / kirsch, 1.0, tol) << "G1 " << G1 << " G2 " << G2 << " FE2 " << fe2 << " Kirsch " << kirsch;
}

TEST(FemDemCli, OneAndTwoRanksAgreeToTheNewtonBound)
{
  // Threads cannot change a result (each point is computed alone), but ranks
  // change the summation order of the assembled residual in the last bits, and
  // a DEM RVE amplifies a last-bit change of its strain like any chaotic
  // dynamics, up to its noise level. Both runs stop with ‖R‖ ≤ 2e-3 of the
  // in-situ wall force, i.e. ≤ 1e-2 of this 1 MPa drawdown's load, which bounds
  // each closure's error and so their difference (measured: 2.6e-4).
  const auto d1 = fresh_output_dir("np1"), d2 = fresh_output_dir("np2");
  const auto a = run("", d1), b = run("", d2, "mpirun --oversubscribe --allow-run-as-root -np 2");
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(b["mpi_ranks"], 2);
  EXPECT_EQ(b["dem_points"], 72);
  const double ua = a["wall_displacement"], ub = b["wall_displacement"];
  EXPECT_NEAR(ub / ua, 1.0, 1e-2);
}

TEST(FemDemCli, RestartFromTheFinalCheckpointKeepsTheBondBreakingZone)
{
  // A DEM point's "bonds broke in the last step" (its yielding flag) is part of
  // its saved state: continuing a finished output (nothing left to compute)
  // must give the full run's profile and cells, yielding columns included. It
  // gave yielding 0 everywhere and a plastic radius equal to the wall's before.
  const auto full = fresh_output_dir("final_full"), again = fresh_output_dir("final_again");
  // The laboratory formation: its RVEs, bonded at 0.2 MPa, break bonds at this drawdown.
  const std::string lab = "--set rve/formation=laboratory --set loading/mud_pressure=13.5e6";
  const auto        a   = run(lab, full);
  ASSERT_FALSE(a.empty());
  ASSERT_GT(a["plastic_radius"].get<double>(), 0.1) << "bonds must break beyond the wall for the test to mean anything";
  EXPECT_LT(a["intact_bond_fraction"]["prepared_mean"].get<double>(), 0.5) << "the laboratory sequence breaks bonds";
  const auto b = run(lab + " --set restart/directory=" + full, again);
  ASSERT_FALSE(b.empty());
  for (const char *f : {"wall.csv", "profile.csv", "cells.csv"})
    EXPECT_EQ(file(full + "/" + f), file(again + "/" + f)) << f;
  EXPECT_EQ(a["plastic_radius"], b["plastic_radius"]);
  EXPECT_EQ(a["plastic_radius_theta90"], b["plastic_radius_theta90"]);
}

TEST(FemDemCli, ExtremeRveValuesEndInOneLineWithinAMinute)
{
  // These hung in the RVE preparation (still preparing at 25-120 s): values the
  // engine cannot resolve are refused up front, and an in-situ stress the
  // RVE's servo cannot reach ends the preparation, each in one line, exit 2.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"rve/kn=1e-320", "rve/kn"},
      {"rve/kn=1", "rve/kn"},
      {"rve/kn=1e20", "rve/kn"},
      {"rve/ks=1e20", "rve/ks"},
      {"rve/sigma_consolidation=1e30", "rve/sigma_consolidation"},
      {"in_situ/sigma_H=40e6 --set in_situ/sigma_h=12e6", "in_situ/sigma_H"},
      {"rve/particles=1000000", "rve/particles"}, // 72 points x 2 copies of a million disks
  };
  for (const auto &[set, name] : cases)
    {
      const auto   t0 = std::chrono::steady_clock::now();
      const auto   r  = run_mhbs(small_case + " --set " + set + " --output " + fresh_output_dir("extreme"));
      const double s  = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      EXPECT_EQ(r.code, 2) << set << ": " << r.err;
      EXPECT_NE(r.err.find(name), std::string::npos) << set << ": " << r.err;
      // One error line, last; anything before it is a progress line.
      std::istringstream lines(r.err);
      std::string        line, last;
      while (std::getline(lines, line))
        {
          if (!last.empty())
            EXPECT_EQ(last.rfind("wellbore: preparing", 0), 0u) << set << ": " << r.err;
          last = line;
        }
      EXPECT_EQ(last.rfind("mhbs: error: ", 0), 0u) << set << ": " << r.err;
      EXPECT_LT(s, 60.0) << set;
    }
}

TEST(FemDemCli, TheFailureExampleFollowsTheClosurePath)
{
  // examples/wellbore_fem_dem_failure.prm (closure control) on the small mesh,
  // 200-disk RVEs, 3 steps of 0.01 mm: every step ends at its prescribed closure
  // (a linear constraint: 1e-9 relative), the mud pressure falls monotonically
  // (the RVEs stay before their peak at 0.03 mm), and the summary says how the
  // path ended and where the breakout is.
  const auto d = fresh_output_dir("fe2_closure");
  const auto r =
      run_mhbs(std::string("wellbore ") + MHBS_SOURCE_DIR +
               "/examples/wellbore_fem_dem_failure.prm --set mesh/global_refinements=0 --set "
               "rve/particles=200 --set loading/closure=0.03e-3 --set loading/load_steps=3 --json --output " +
               d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["load_control"], "closure");
  EXPECT_EQ(j["path_end"], "closure");
  EXPECT_TRUE(j["limit_point"].is_null());
  EXPECT_NEAR(j["wall_displacement"].get<double>(), 0.03e-3, 1e-9 * 0.03e-3);
  EXPECT_GE(j["breakout"]["width_deg"].get<double>(), 0.0);
  EXPECT_LE(j["breakout"]["width_deg"].get<double>(), 180.0);
  std::ifstream wall(d + "/wall.csv");
  std::string   line;
  std::getline(wall, line), std::getline(wall, line); // comment, header
  double last_pressure = 1e300;
  int    rows          = 0;
  while (std::getline(wall, line))
    {
      const double p = std::stod(line.substr(line.find(',') + 1));
      EXPECT_LT(p, last_pressure) << line;
      last_pressure = p, ++rows;
    }
  EXPECT_EQ(rows, 4); // the in-situ row and 3 steps
}
