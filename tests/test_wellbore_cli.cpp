// `mhbs wellbore` as a user runs it: 1 vs 2 MPI ranks agree, output files exist,
// a non-converging drawdown fails cleanly.
#include "tests/cli_runner.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;
using mhbs::test::fresh_output_dir;
using mhbs::test::run_mhbs;
using mhbs::test::working_dir_of;

namespace
{
  const std::string mpirun    = "mpirun --oversubscribe --allow-run-as-root";
  const std::string case_args = "wellbore --set mesh/global_refinements=3 --set loading/load_steps=5 --json";
  // A mud pressure far below what the rock can carry, in a single load step with
  // no cutbacks and 3 Newton iterations: the Mohr–Coulomb drawdown finds no equilibrium.
  const std::string no_equilibrium_drawdown = "--set loading/mud_pressure=0 --set loading/load_steps=1 "
                                              "--set solver/max_cutbacks=0 --set solver/max_newton_iterations=3 ";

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
  const auto r = run_mhbs("wellbore " + no_equilibrium_drawdown + "--set mesh/global_refinements=2 --output " + d);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("Newton did not converge"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("loading/load_steps"), std::string::npos) << "the advice names a real key: " << r.err;
  // One line, the last, as for a bad input (a NumericalFailure, not an internal error).
  const auto at = r.err.find("mhbs: error: wellbore: no equilibrium at mud pressure");
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n', at), r.err.size() - 1) << r.err;
  EXPECT_FALSE(fs::exists(d));
}

TEST(WellboreCli, ExampleRunsAndWritesCurves)
{
  const auto d = fresh_output_dir("wb_example");
  const auto r =
      run_mhbs("wellbore " + std::string(MHBS_SOURCE_DIR) + "/examples/wellbore_surrogate.prm --json --output " + d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["plastic_radius"].get<double>(), 0.1) << "the example drawdown yields the wall";
  EXPECT_GT(j["wall_time_s"].get<double>(), 0.0); // no upper bound: Debug and sanitizer builds are slow
  std::ifstream wall(d + "/wall.csv");
  std::string   header;
  std::getline(wall, header);
  EXPECT_NE(header.find("closure"), std::string::npos);
}

TEST(CompareCli, SpeedErrorTableHasEveryVariant)
{
  const auto d = fresh_output_dir("compare");
  const auto r = run_mhbs("compare --set compare/variants=mohr_coulomb@1,mohr_coulomb@2,elastic@1 "
                          "--set loading/outer_boundary=exact --set loading/load_steps=5 --json --output " +
                          d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["variants"].size(), 3u);
  EXPECT_EQ(j["reference"], "closed_form");
  for (const auto &v : j["variants"])
    for (const char *k :
         {"wall_time_s", "speedup", "dem_points", "error_wall_displacement", "error_plastic_radius", "error_stress_l2"})
      EXPECT_TRUE(v.contains(k)) << k;
  for (const auto &v : j["variants"])
    EXPECT_EQ(v["dem_points"], 0) << "continuum variants have no DEM points";
  // Refining the mesh reduces the error against the closed form.
  EXPECT_LT(j["variants"][1]["error_wall_displacement"].get<double>(),
            j["variants"][0]["error_wall_displacement"].get<double>());
  for (const auto &v : j["variants"])
    EXPECT_EQ(v["recomputed_steps"], 0) << "no model switches, no step solved twice";
  // comparison.csv: every row has the header's fields (the adaptive cost columns included).
  std::ifstream csv(d + "/comparison.csv");
  std::string   line, header;
  std::getline(csv, line); // the comment
  std::getline(csv, header);
  for (const char *k : {"model_switches[-]", "model_switches_ahead[-]", "recomputed_steps[-]", "contact_updates[-]"})
    EXPECT_NE(header.find(k), std::string::npos) << k;
  int rows = 0;
  for (; std::getline(csv, line); ++rows)
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), std::count(header.begin(), header.end(), ',')) << line;
  EXPECT_EQ(rows, 3);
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
  const auto        full = run_mhbs(args + " --output " + fresh_output_dir("ck_full"));
  ASSERT_EQ(full.code, 0) << full.err;
  const auto d1    = fresh_output_dir("ck_part1");
  const auto part1 = run_mhbs(args + " --set loading/stop_after_steps=3 --output " + d1);
  ASSERT_EQ(part1.code, 0) << part1.err;
  EXPECT_FALSE(nlohmann::json::parse(part1.out)["complete"].get<bool>());
  EXPECT_TRUE(fs::exists(d1 + "/checkpoint.000003.0.h5"));
  const auto part2 = run_mhbs(args + " --set restart/directory=" + d1 + " --output " + fresh_output_dir("ck_part2"));
  ASSERT_EQ(part2.code, 0) << part2.err;
  const auto a = nlohmann::json::parse(full.out), b = nlohmann::json::parse(part2.out);
  EXPECT_TRUE(b["complete"].get<bool>());
  expect_rel(a["wall_displacement"], b["wall_displacement"], 1e-12, "wall displacement");
  expect_rel(a["plastic_radius"], b["plastic_radius"], 1e-12, "plastic radius");
  EXPECT_EQ(a["newton_iterations"], b["newton_iterations"]);
  // A checkpoint from another mesh is refused with a one-line error.
  const auto bad = run_mhbs("wellbore --set mesh/global_refinements=3 --set restart/directory=" + d1 + " --output " +
                            fresh_output_dir("ck_bad"));
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_NE(bad.err.find("restart/directory"), std::string::npos) << bad.err;
}

namespace
{
  std::string read_text(const std::string &path)
  {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

  /// A file without deal.II's "generated ... at <time>" comment line.
  std::string without_timestamp(const std::string &path)
  {
    std::istringstream in(read_text(path));
    std::string        out;
    for (std::string line; std::getline(in, line);)
      if (line.find("generated by the deal.II library") == std::string::npos)
        out += line + "\n";
    return out;
  }
} // namespace

TEST(WellboreCli, RestartFromTheLastStepKeepsThePlasticZone)
{
  // Before the fix the restored Gauss points came back non-yielding and the
  // plastic radius was reported as the wall radius (0.1 m instead of 0.168 m).
  const std::string args = "wellbore " + std::string(MHBS_SOURCE_DIR) +
                           "/examples/wellbore_surrogate.prm --set mesh/global_refinements=2 --json";
  const auto a = fresh_output_dir("last_a"), b = fresh_output_dir("last_b");
  const auto full = run_mhbs(args + " --output " + a);
  ASSERT_EQ(full.code, 0) << full.err;
  const auto again = run_mhbs(args + " --set restart/directory=" + a + " --output " + b);
  ASSERT_EQ(again.code, 0) << again.err;
  const auto ja = nlohmann::json::parse(full.out), jb = nlohmann::json::parse(again.out);
  EXPECT_GT(ja["plastic_radius"].get<double>(), 0.15);
  EXPECT_EQ(ja["plastic_radius"], jb["plastic_radius"]);
  EXPECT_EQ(ja["plastic_radius_theta90"], jb["plastic_radius_theta90"]);
  EXPECT_EQ(read_text(a + "/profile.csv"), read_text(b + "/profile.csv")) << "yielding flags restored too";
  EXPECT_EQ(read_text(a + "/wall.csv"), read_text(b + "/wall.csv"));
  // The restarted output is whole: every VTU step is listed and present.
  EXPECT_EQ(without_timestamp(a + "/wellbore.pvd"), without_timestamp(b + "/wellbore.pvd"));
  EXPECT_TRUE(fs::exists(b + "/wellbore_0001.0.vtu"));
}

TEST(WellboreCli, KilledRunResumesBitwiseWithTheReadmeCommand)
{
  // The README's recipe: after a crash, the same command with --resume continues
  // from the newest checkpoint and finishes the output. SIGKILL (no handler runs)
  // right after the first checkpoint; the resumed output must equal an
  // uninterrupted run's, file by file (bar deal.II's time stamps).
  const std::string args = "wellbore --set mesh/global_refinements=3 --set loading/load_steps=30 "
                           "--set output/checkpoint_interval=2";
  const auto        full = fresh_output_dir("kill_full"), d = fresh_output_dir("kill_resumed");
  fs::remove_all(working_dir_of(d));
  ASSERT_EQ(run_mhbs(args + " --output " + full).code, 0);

  const auto [work, killed] = mhbs::test::kill_when_written(args, d, "checkpoint.000002.0.h5");
  ASSERT_TRUE(killed) << "the run ended before it could be killed";
  ASSERT_FALSE(fs::exists(d));
  ASSERT_TRUE(fs::exists(work + "/checkpoint.000002.0.h5"));

  const auto resumed = run_mhbs(args + " --output " + d + " --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("restarted from"), std::string::npos) << resumed.err;
  EXPECT_FALSE(fs::exists(work)) << "the adopted working directory became the output";
  for (const char *f : {"wall.csv", "profile.csv", "wellbore.pvd", "wellbore_0001.0.vtu", "wellbore_0030.0.vtu"})
    EXPECT_EQ(without_timestamp(full + "/" + f), without_timestamp(d + "/" + f)) << f;
  auto summary = [](const std::string &dir) {
    auto j = nlohmann::json::parse(std::ifstream(dir + "/summary.json"));
    for (const char *k : {"wall_time_s", "timings_s", "material_updates", "material_time_fraction",
                          "contact_updates_per_s"}) // this run's cost, not the result
      j.erase(k);
    return j;
  };
  EXPECT_EQ(summary(full), summary(d));
  // Nothing left to resume now: --resume continues from the output's own final checkpoint.
  const auto nothing = run_mhbs(args + " --output " + d + " --resume");
  EXPECT_EQ(nothing.code, 0) << nothing.err;
}

TEST(WellboreCli, RestartRefusesAChangedProblem)
{
  // A restart with other material constants, S_MH or mud pressure would continue
  // another problem from this one's state: refused, naming the parameter.
  const std::string args = "wellbore --set mesh/global_refinements=1 --set loading/load_steps=4";
  const auto        d    = fresh_output_dir("changed");
  ASSERT_EQ(run_mhbs(args + " --set loading/stop_after_steps=2 --output " + d).code, 0);
  for (const std::string change : {"state/S_MH=0.45", "loading/mud_pressure=12e6", "material/poisson_ratio=0.25",
                                   "laws/b1=0.3", "loading/load_steps=8"})
    {
      const auto r = run_mhbs(args + " --set " + change + " --set restart/directory=" + d + " --output " +
                              fresh_output_dir("changed_b"));
      EXPECT_EQ(r.code, 2) << change << ": " << r.err;
      EXPECT_EQ(r.err.rfind("mhbs: error: " + change.substr(0, change.find('=')) + " = ", 0), 0u)
          << change << " is named: " << r.err;
      EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    }
  // Output options and solver limits may change.
  const auto ok =
      run_mhbs(args + " --set output/vtu_interval=2 --set solver/max_cutbacks=8 --set restart/directory=" + d +
               " --output " + fresh_output_dir("changed_ok"));
  EXPECT_EQ(ok.code, 0) << ok.err;
}

TEST(WellboreCli, RankLocalCheckpointFailuresAreCollective)
{
  // Two ranks; one rank's checkpoint file missing, truncated, or from another
  // run: every case must end within seconds with one line and exit code 2 (it
  // hung before: only rank 0 printed and nobody aborted). `timeout` turns a hang
  // into exit code 124.
  const std::string args = "wellbore --set mesh/global_refinements=2 --set loading/load_steps=4";
  const std::string np2  = "timeout 60 " + mpirun + " --quiet -np 2"; // --quiet: no mpirun banner
  const auto        a = fresh_output_dir("mpi_ck_a"), b = fresh_output_dir("mpi_ck_b");
  ASSERT_EQ(run_mhbs(args + " --output " + a, np2).code, 0);
  ASSERT_EQ(run_mhbs(args + " --output " + b, np2).code, 0);
  const std::string r1      = "/checkpoint.000004.1.h5";
  auto              restart = [&](const std::string &dir) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r =
        run_mhbs(args + " --set restart/directory=" + dir + " --output " + fresh_output_dir("mpi_ck_out"), np2);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
    return r;
  };
  // Another run's file for rank 1 (same step, same problem): not one set.
  const auto mixed = fresh_output_dir("mpi_ck_mixed");
  fs::copy(a, mixed, fs::copy_options::recursive);
  fs::copy_file(b + r1, mixed + r1, fs::copy_options::overwrite_existing);
  auto r = restart(mixed);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("different runs"), std::string::npos) << r.err;
  // Truncated file on rank 1.
  fs::resize_file(mixed + r1, 100);
  r = restart(mixed);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("checkpoint.000004.1.h5"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  // Missing on rank 1: no complete set.
  fs::remove(mixed + r1);
  r = restart(mixed);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("no complete checkpoint set"), std::string::npos) << r.err;
  // A two-rank checkpoint on one rank.
  r = run_mhbs(args + " --set restart/directory=" + a + " --output " + fresh_output_dir("mpi_ck_np1"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("-np"), std::string::npos) << r.err;
}

TEST(WellboreCli, MaterialPassIsThreadCountIndependentAndTimed)
{
  // The material-update pass runs over the Gauss points with solver/threads
  // threads: every point is independent, so the files must be bitwise equal.
  // The summary says where the time went and how many updates were made.
  const std::string args = "wellbore " + std::string(MHBS_SOURCE_DIR) +
                           "/examples/wellbore_surrogate.prm --set mesh/global_refinements=3 --json";
  const auto d1 = fresh_output_dir("threads1"), d2 = fresh_output_dir("threads2");
  const auto a = run_mhbs(args + " --set solver/threads=1 --output " + d1);
  const auto b = run_mhbs(args + " --set solver/threads=2 --output " + d2);
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  for (const char *f : {"wall.csv", "profile.csv"})
    EXPECT_EQ(read_text(d1 + "/" + f), read_text(d2 + "/" + f)) << f;
  const auto j = nlohmann::json::parse(a.out);
  for (const char *phase : {"material update", "assembly", "linear solve", "output", "setup"})
    EXPECT_TRUE(j["timings_s"].contains(phase)) << phase;
  // Every Newton iteration updates every point at least once (plus line searches).
  EXPECT_GE(j["material_updates"].get<double>(),
            j["gauss_points"].get<double>() * (j["newton_iterations"].get<double>() + j["load_steps"].get<double>()));
  EXPECT_EQ(j["dem_points"], 0) << "a continuum model has no contacts";
  EXPECT_EQ(j["failed_material_updates"], 0);
}

TEST(CompareCli, AVariantWithoutEquilibriumIsAResultNotALossOfTheOthers)
{
  // mohr_coulomb@1 cannot carry a drawdown to 0 MPa in one step without cutbacks;
  // the elastic variants run, one of them is the reference (the costliest run).
  const auto d = fresh_output_dir("compare_fail");
  const auto r = run_mhbs("compare --set compare/variants=mohr_coulomb@1,elastic@1,elastic@2 " +
                          no_equilibrium_drawdown + "--json --output " + d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["variants"].size(), 3u);
  EXPECT_EQ(j["variants"][0]["status"].get<std::string>().rfind("failed: ", 0), 0u) << j["variants"][0];
  EXPECT_NE(j["variants"][0]["status"].get<std::string>().find("no equilibrium at mud pressure"), std::string::npos);
  EXPECT_TRUE(j["variants"][0]["wall_displacement"].is_null());
  EXPECT_EQ(j["variants"][1]["status"], "ok");
  EXPECT_EQ(j["variants"][2]["status"], "ok");
  EXPECT_NE(j["reference"], "mohr_coulomb@1") << "a failed variant is never the reference";
  EXPECT_TRUE(fs::exists(d + "/comparison.md"));
  // Variant syntax errors name the key and the grammar.
  for (const char *bad : {"adaptive:1.5@1", "mohr_coulomb:0.3@1", "mohr_coulomb/paper@1", "elastic@1,elastic@1"})
    {
      const auto b = run_mhbs(std::string("compare --set compare/variants=") + bad + " --output " +
                              fresh_output_dir("compare_syntax"));
      EXPECT_EQ(b.code, 2) << bad;
      EXPECT_NE(b.err.find("compare/variants"), std::string::npos) << b.err;
    }
}

namespace
{
  /// Flips one bit of the byte at `offset` (from the end if negative).
  void flip_byte(const std::string &path, long offset)
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(0, std::ios::end);
    const long n   = long(f.tellg());
    const long pos = offset < 0 ? n + offset : offset;
    f.seekg(pos);
    char c = 0;
    f.get(c);
    f.seekp(pos);
    f.put(char(c ^ 0x04));
  }
} // namespace

TEST(WellboreCli, ADamagedCheckpointIsRefusedAndThePreviousSetIsUsed)
{
  // A checkpoint with a changed byte was resumed and gave another answer. Now
  // each file is checksummed: a damaged newest set is named in one line and the
  // set before it is used (the answer is the full run's); with no intact set
  // the restart is refused in one line, exit 2, and writes nothing.
  const std::string args = "wellbore " + std::string(MHBS_SOURCE_DIR) +
                           "/examples/wellbore_surrogate.prm --set mesh/global_refinements=2 "
                           "--set loading/load_steps=4 --set output/checkpoint_interval=1";
  const auto full = fresh_output_dir("ck_full"), two = fresh_output_dir("ck_two"), three = fresh_output_dir("ck_3");
  ASSERT_EQ(run_mhbs(args + " --output " + full).code, 0);
  ASSERT_EQ(run_mhbs(args + " --set loading/stop_after_steps=2 --output " + two).code, 0);
  ASSERT_EQ(run_mhbs(args + " --set loading/stop_after_steps=3 --output " + three).code, 0);
  EXPECT_FALSE(fs::exists(three + "/checkpoint.000002.0.h5")) << "a finished output keeps its last set only";
  // A crashed run's directory holds its newest set and the one before it.
  fs::copy_file(two + "/checkpoint.000002.0.h5", three + "/checkpoint.000002.0.h5");
  for (const long where : {600L, -3000L, -1L}) // inside the file, near its end, its last byte
    {
      const auto damaged = fresh_output_dir("ck_damaged");
      fs::copy(three, damaged, fs::copy_options::recursive);
      flip_byte(damaged + "/checkpoint.000003.0.h5", where);
      const auto out = fresh_output_dir("ck_out");
      const auto r   = run_mhbs(args + " --set restart/directory=" + damaged + " --output " + out);
      ASSERT_EQ(r.code, 0) << where << ": " << r.err;
      EXPECT_NE(r.err.find("checkpoint of step 3 is refused"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("continuing from step 2"), std::string::npos) << r.err;
      EXPECT_EQ(read_text(full + "/wall.csv"), read_text(out + "/wall.csv")) << where;
      EXPECT_EQ(read_text(full + "/profile.csv"), read_text(out + "/profile.csv")) << where;
    }
  // Both sets damaged: refused, naming the newest file, nothing written.
  flip_byte(three + "/checkpoint.000003.0.h5", 700);
  flip_byte(three + "/checkpoint.000002.0.h5", 700);
  const auto out = fresh_output_dir("ck_none");
  const auto r   = run_mhbs(args + " --set restart/directory=" + three + " --output " + out);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("mhbs: error: restart/directory = ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("checkpoint.000003.0.h5"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("checksum does not match"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

namespace
{
  nlohmann::json read_json(const std::string &path)
  {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
  }

  /// The last line of `err`, without its newline.
  std::string last_line(std::string err)
  {
    if (!err.empty() && err.back() == '\n')
      err.pop_back();
    const auto nl = err.rfind('\n');
    return nl == std::string::npos ? err : err.substr(nl + 1);
  }
} // namespace

TEST(CompareCli, EveryVariantFailingExitsTwoButKeepsTheTable)
{
  // The only variant finds no equilibrium: nothing was measured, so the exit code
  // is 2 (it was 0), with one error line; the table says what failed.
  const auto d = fresh_output_dir("compare_all_failed");
  const auto r = run_mhbs("compare --set compare/variants=mohr_coulomb@0 " + no_equilibrium_drawdown + "--output " + d);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.find("mhbs: error:"), r.err.rfind("mhbs: error:")) << "one error line: " << r.err;
  EXPECT_EQ(last_line(r.err).rfind("mhbs: error: compare/variants: every variant", 0), 0u) << r.err;
  ASSERT_TRUE(fs::exists(d + "/comparison.csv")) << "the table of what ran is kept";
  const auto j = read_json(d + "/summary.json");
  EXPECT_EQ(j["variants"][0]["status"].get<std::string>().rfind("failed: ", 0), 0u);
  EXPECT_EQ(j["reference_status"].get<std::string>().rfind("failed: ", 0), 0u);
}

TEST(CompareCli, AFailedReferenceIsNeverReplacedAndWhatRanIsKept)
{
  // A named reference that fails: exit 2 with one line naming it, no errors
  // measured (null, not against another variant), the variant that ran is in
  // the table with its closure (before: exit 2 and every result discarded).
  const auto d = fresh_output_dir("compare_ref_failed");
  const auto r =
      run_mhbs("compare --set compare/variants=mohr_coulomb@0,elastic@0 --set compare/reference=mohr_coulomb@0 " +
               no_equilibrium_drawdown + "--output " + d);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(last_line(r.err).rfind("mhbs: error: compare/reference = 'mohr_coulomb@0': the reference failed", 0), 0u)
      << r.err;
  EXPECT_NE(last_line(r.err).find(d), std::string::npos) << "says where the results are: " << r.err;
  ASSERT_TRUE(fs::exists(d + "/summary.json")) << r.err;
  const auto j = read_json(d + "/summary.json");
  EXPECT_EQ(j["reference"], "mohr_coulomb@0");
  EXPECT_EQ(j["variants"][1]["status"], "ok");
  EXPECT_GT(j["variants"][1]["wall_displacement"].get<double>(), 0.0);
  for (const auto &v : j["variants"])
    EXPECT_TRUE(v["error_wall_displacement"].is_null()) << v;
  std::ifstream csv(d + "/comparison.csv");
  std::string   comment;
  std::getline(csv, comment);
  EXPECT_NE(comment.find("failed"), std::string::npos) << comment;
}

TEST(CompareCli, AFailedFullDemReferenceIsNotSwappedForAnotherVariant)
{
  // The automatic reference is the full-DEM variant; when it fails (its RVE
  // increments exceed rve/max_strain_increment = 1e-5 at once: a failure in
  // seconds) the elastic run must not silently become the reference (it did, exit 0).
  const auto d = fresh_output_dir("compare_dem_failed");
  const auto r = run_mhbs(std::string("compare ") + MHBS_SOURCE_DIR +
                          "/examples/wellbore_fem_dem.prm --set compare/variants=elastic@0,dem_rve@0 "
                          "--set rve/particles=200 --set rve/max_strain_increment=1e-5 " +
                          no_equilibrium_drawdown + "--output " + d);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(last_line(r.err).rfind("mhbs: error: compare/reference = 'dem_rve@0'", 0), 0u) << r.err;
  ASSERT_TRUE(fs::exists(d + "/summary.json"));
  const auto j = read_json(d + "/summary.json");
  EXPECT_EQ(j["reference"], "dem_rve@0");
  EXPECT_EQ(j["variants"][0]["status"], "ok");
  EXPECT_TRUE(j["variants"][0]["error_wall_displacement"].is_null());
}

TEST(CompareCli, BadReferenceAndMeaninglessSuffixesAreRefusedBeforeAnyRun)
{
  // No variant runs (no progress line) before a reference that is not a variant,
  // or a closed form with @refinements (it has no mesh: @1 was ignored).
  for (const char *bad : {"--set compare/variants=elastic@0 --set compare/reference=nonexistent",
                          "--set compare/variants=closed_form@1,mohr_coulomb@0"})
    {
      const auto d = fresh_output_dir("compare_refused");
      const auto r = run_mhbs(std::string("compare ") + bad + " --output " + d);
      EXPECT_EQ(r.code, 2) << bad;
      EXPECT_EQ(r.err.find("compare: variant"), std::string::npos) << "nothing ran: " << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_FALSE(fs::exists(d));
    }
  const auto r = run_mhbs("compare --set compare/variants=closed_form@1 --output " + fresh_output_dir("cf"));
  EXPECT_NE(r.err.find("compare/variants = 'closed_form@1'"), std::string::npos) << r.err;
  const auto q = run_mhbs("compare --set compare/variants=elastic@0 --set compare/reference=nonexistent --output " +
                          fresh_output_dir("ref"));
  EXPECT_NE(q.err.find("compare/reference = 'nonexistent'"), std::string::npos) << q.err;
  EXPECT_NE(q.err.find("elastic@0"), std::string::npos) << "lists the allowed: " << q.err;
}

TEST(CompareCli, FittedSurrogateIsRelativeToThePrmFileThatNamesIt)
{
  // A case directory with its .prm and the surrogate beside it, run from elsewhere:
  // the relative name is found next to the .prm (it was looked up in the working
  // directory). From --set, a relative name stays relative to the working directory.
  const fs::path dir = fs::path(fresh_output_dir("case")) / "sub";
  fs::create_directories(dir);
  fs::copy_file(fs::path(MHBS_SOURCE_DIR) / "examples/surrogate_rve.prm", dir / "fitted.prm");
  std::ofstream(dir / "case.prm") << "subsection compare\n  set variants = mohr_coulomb/fitted@0\n"
                                     "  set fitted_surrogate = fitted.prm\nend\n";
  const auto r = run_mhbs("compare " + (dir / "case.prm").string() + " --set loading/load_steps=2 --output " +
                          fresh_output_dir("case_out"));
  EXPECT_EQ(r.code, 0) << r.err;
  const auto cwd =
      run_mhbs("compare --set compare/variants=mohr_coulomb/fitted@0 --set compare/fitted_surrogate=fitted.prm "
               "--set loading/load_steps=2 --output " +
                   fresh_output_dir("cwd_out"),
               "cd '" + dir.string() + "' &&");
  EXPECT_EQ(cwd.code, 0) << cwd.err;
  const auto missing = run_mhbs("compare --set compare/variants=mohr_coulomb/fitted@0 "
                                "--set compare/fitted_surrogate=missing.prm --output " +
                                fresh_output_dir("missing"));
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(missing.err.rfind("mhbs: error: compare/fitted_surrogate: ", 0), 0u)
      << "names the parameter: " << missing.err;
  EXPECT_NE(missing.err.find("missing.prm"), std::string::npos) << missing.err;
}

namespace
{
  /// Runs `mhbs args`, sends SIGTERM `delay` after `marker` appears on its stderr
  /// (≤ 120 s), and returns the exit code and stderr.
  mhbs::test::CliResult terminate_after(const std::string &args, const std::string &marker,
                                        std::chrono::milliseconds delay)
  {
    const std::string err = fresh_output_dir("sigterm_err") + ".txt";
    const pid_t       pid = fork();
    if (pid == 0)
      {
        freopen(err.c_str(), "w", stderr);
        freopen("/dev/null", "w", stdout);
        execl("/bin/sh", "sh", "-c", ("exec " + std::string(MHBS_EXECUTABLE) + " " + args).c_str(), (char *)nullptr);
        _exit(127);
      }
    auto read_err = [&] {
      std::ifstream in(err);
      return std::string(std::istreambuf_iterator<char>(in), {});
    };
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (read_err().find(marker) == std::string::npos && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::this_thread::sleep_for(delay);
    kill(pid, SIGTERM);
    int status = 0;
    waitpid(pid, &status, 0);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, "", read_err()};
  }

  const std::string small_fe2 = std::string(MHBS_SOURCE_DIR) +
                                "/examples/wellbore_fem_dem.prm --set mesh/global_refinements=0 "
                                "--set rve/particles=200 --set loading/load_steps=2 --set loading/mud_pressure=14e6 ";
} // namespace

TEST(WellboreCli, SigtermDuringANewtonStepIsAnInterruptionNotANonConvergence)
{
  // The RVEs stop inside their DEM loop; that failed update looked like
  // non-convergence ("no convergence ..., cutting the step") before the
  // interruption line. 0.3 s after setup the run is inside the first step's
  // RVE updates (each Newton iteration updates 72 RVEs, ~1 s).
  const auto d = fresh_output_dir("sigterm_newton");
  const auto r = terminate_after("wellbore " + small_fe2 +
                                     "--set loading/load_steps=40 --set output/checkpoint_interval=0 --output " + d,
                                 "model dem_rve", std::chrono::milliseconds(300));
  EXPECT_EQ(r.code, 128 + SIGTERM) << r.err;
  EXPECT_EQ(r.err.find("no convergence"), std::string::npos) << r.err;
  EXPECT_NE(last_line(r.err).find("interrupted by signal 15"), std::string::npos) << r.err;
}

TEST(CompareCli, TheInterruptionLineIsNotGluedToTheProgressLine)
{
  // The progress line "compare: variant 1/1 ... " has no newline until the
  // variant ends; an interruption must end it first.
  const auto d = fresh_output_dir("sigterm_compare");
  // 40 load steps: the variant runs for many seconds, so the signal (0.5 s after
  // the progress line) always lands inside it, however fast the machine.
  const auto r = terminate_after("compare " + small_fe2 +
                                     "--set loading/load_steps=40 --set compare/variants=dem_rve@0 --output " + d,
                                 "compare: variant 1/1", std::chrono::milliseconds(500));
  EXPECT_EQ(r.code, 128 + SIGTERM) << r.err;
  EXPECT_EQ(last_line(r.err).rfind("mhbs: error: interrupted by signal 15", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(d));
}
