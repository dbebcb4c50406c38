// `mhbs wellbore` as a user runs it: 1 vs 2 MPI ranks agree, output files exist,
// a non-converging drawdown fails cleanly.
#include "tests/cli_runner.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using mhbs::test::fresh_output_dir;
using mhbs::test::run_mhbs;

namespace
{
  const std::string mpirun = "mpirun --oversubscribe --allow-run-as-root";
  const std::string case_args =
    "wellbore --set mesh/global_refinements=3 --set loading/load_steps=5 --json";

  nlohmann::json run_ranks(int n, const std::string &dir)
  {
    const auto r = run_mhbs(case_args + " --output " + dir, mpirun + " -np " + std::to_string(n));
    EXPECT_EQ(r.code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  }

  void expect_rel(double a, double b, double tol, const char *what)
  {
    EXPECT_LE(std::abs(a - b), tol * std::max(std::abs(a), std::abs(b))) << what << ": " << a << " vs " << b;
  }
} // namespace

TEST(WellboreCli, OneAndTwoRanksAgree)
{
  // Direct (KLU) solves: only the summation order of assembly differs between
  // rank counts, so results agree to round-off; 1e-10 relative as the issue asks.
  const auto d1 = fresh_output_dir("wb_np1"), d2 = fresh_output_dir("wb_np2");
  const auto a = run_ranks(1, d1), b = run_ranks(2, d2);
  expect_rel(a["wall_displacement"], b["wall_displacement"], 1e-10, "wall displacement");
  expect_rel(a["plastic_radius"], b["plastic_radius"], 1e-10, "plastic radius");
  EXPECT_EQ(a["newton_iterations"], b["newton_iterations"]);
  EXPECT_EQ(b["mpi_ranks"], 2);
  for (const char *f : {"summary.json", "wall.csv", "profile.csv", "wellbore.pvd"})
    EXPECT_TRUE(fs::exists(d2 + "/" + f)) << f;
  EXPECT_TRUE(fs::exists(d2 + "/wellbore_0005.1.vtu")) << "per-rank VTU pieces";
  EXPECT_TRUE(fs::exists(d2 + "/wellbore_0005.pvtu"));
}

TEST(WellboreCli, NonConvergingDrawdownFailsCleanly)
{
  // A mud pressure far below what the rock can carry, with a single load step and
  // no cutbacks allowed: Newton must give up with exit code 2 and leave nothing.
  const auto d = fresh_output_dir("wb_fail");
  const auto r = run_mhbs("wellbore --set loading/mud_pressure=0 --set loading/load_steps=1 "
                          "--set solver/max_cutbacks=0 --set solver/max_newton_iterations=3 "
                          "--set mesh/global_refinements=2 --output " + d);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("Newton did not converge"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d));
}

TEST(WellboreCli, ExampleRunsAndWritesCurves)
{
  const auto d = fresh_output_dir("wb_example");
  const auto r = run_mhbs("wellbore " + std::string(MHBS_SOURCE_DIR) + "/examples/wellbore_surrogate.prm --json --output " + d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["plastic_radius"].get<double>(), 0.1) << "the example drawdown yields the wall";
  EXPECT_LT(j["wall_time_s"].get<double>(), 60.0);
  std::ifstream wall(d + "/wall.csv");
  std::string   header;
  std::getline(wall, header);
  EXPECT_NE(header.find("closure"), std::string::npos);
}

TEST(CompareCli, SpeedErrorTableHasEveryVariant)
{
  const auto d = fresh_output_dir("compare");
  const auto r = run_mhbs("compare --set compare/variants=mohr_coulomb@1,mohr_coulomb@2,elastic@1 "
                          "--set loading/outer_boundary=exact --set loading/load_steps=5 --json --output " + d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["variants"].size(), 3u);
  EXPECT_EQ(j["reference"], "closed_form");
  for (const auto &v : j["variants"])
    for (const char *k : {"wall_time_s", "speedup", "dem_points", "error_wall_displacement",
                          "error_plastic_radius", "error_stress_l2"})
      EXPECT_TRUE(v.contains(k)) << k;
  // Refining the mesh reduces the error against the closed form.
  EXPECT_LT(j["variants"][1]["error_wall_displacement"].get<double>(),
            j["variants"][0]["error_wall_displacement"].get<double>());
  EXPECT_TRUE(fs::exists(d + "/comparison.csv"));
  const auto bad = run_mhbs("compare --set compare/variants=dem@9 --output " + fresh_output_dir("compare_bad"));
  EXPECT_EQ(bad.code, 2);
}

TEST(WellboreCli, CheckpointRestartReproducesTheFullRun)
{
  // Stop after 3 of 6 load steps, restart from the HDF5 checkpoint: the final
  // state must equal the uninterrupted run's to round-off (the committed state is
  // stored exactly; only the order of operations is the same, so 1e-12).
  const std::string args = "wellbore --set mesh/global_refinements=2 --set loading/load_steps=6 "
                           "--set output/checkpoint_interval=1 --json";
  const auto full = run_mhbs(args + " --output " + fresh_output_dir("ck_full"));
  ASSERT_EQ(full.code, 0) << full.err;
  const auto d1    = fresh_output_dir("ck_part1");
  const auto part1 = run_mhbs(args + " --set loading/stop_after_steps=3 --output " + d1);
  ASSERT_EQ(part1.code, 0) << part1.err;
  EXPECT_FALSE(nlohmann::json::parse(part1.out)["complete"].get<bool>());
  EXPECT_TRUE(fs::exists(d1 + "/checkpoint.0.h5"));
  const auto part2 = run_mhbs(args + " --set restart/directory=" + d1 + " --output " + fresh_output_dir("ck_part2"));
  ASSERT_EQ(part2.code, 0) << part2.err;
  const auto a = nlohmann::json::parse(full.out), b = nlohmann::json::parse(part2.out);
  EXPECT_TRUE(b["complete"].get<bool>());
  expect_rel(a["wall_displacement"], b["wall_displacement"], 1e-12, "wall displacement");
  expect_rel(a["plastic_radius"], b["plastic_radius"], 1e-12, "plastic radius");
  EXPECT_EQ(a["newton_iterations"], b["newton_iterations"]);
  // A checkpoint from another mesh is refused with a one-line error.
  const auto bad = run_mhbs("wellbore --set mesh/global_refinements=3 --set restart/directory=" + d1 +
                            " --output " + fresh_output_dir("ck_bad"));
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_NE(bad.err.find("restart/directory"), std::string::npos) << bad.err;
}
