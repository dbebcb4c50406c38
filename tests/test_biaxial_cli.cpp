// `mhbs biaxial` end to end on a tiny sample: files, summary keys, bad input.
#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace
{
  int run(const std::string &args, std::string &out, std::string &err, const std::string &prefix = "")
  {
    // One file per test process: ctest -j runs the tests of this file concurrently.
    const std::string errfile = testing::TempDir() + "mhbs_biaxial_err_" + std::to_string(getpid()) + ".txt";
    FILE *p = popen((prefix + std::string(MHBS_EXECUTABLE) + " biaxial " + args + " 2>" + errfile).c_str(), "r");
    std::array<char, 4096> buf;
    out.clear(), err.clear();
    while (fgets(buf.data(), buf.size(), p))
      out += buf.data();
    const int     status = pclose(p);
    std::ifstream e(errfile);
    err.assign(std::istreambuf_iterator<char>(e), {});
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  const std::string tiny = " --set sample/particles=120 --set test/max_strain=0.01 --set test/strain_rate=2"
                           " --set test/curve_points=20 --set output/snapshot_strains=0,0.01";
} // namespace

TEST(BiaxialCli, RunsEndToEndAndWritesCurveSummaryAndSnapshots)
{
  const std::string dir = testing::TempDir() + "mhbs_biaxial_ok";
  fs::remove_all(dir);
  std::string out, err;
  ASSERT_EQ(run(tiny + " --set test/sigma_w_values=5e6,20e6 --output " + dir + " --json", out, err), 0) << err;
  const auto j = nlohmann::json::parse(out);
  for (const char *k : {"beta", "S_MH", "peak_t", "axial_strain_at_peak", "E50", "residual_t", "max_dilation",
                        "bonds_formed", "intact_bond_fraction_end", "particles", "steps", "contact_updates",
                        "wall_time_s", "contact_updates_per_s", "breaks"})
    EXPECT_TRUE(j.contains(k)) << k;
  // Issue 11: step-level stiffness, consolidation damage, rate indicators.
  for (const char *k : {"E50_curve", "E_secant", "E_tangent", "peak_t_step", "consolidation_broken_fraction",
                        "kinetic_energy_fraction_peak", "hold_t_drop", "hold_broken_fraction", "loading_steps",
                        "relax_steps", "pauses", "unrelaxed_pauses", "mean_strain_rate"})
    EXPECT_TRUE(j.contains(k) && j["runs"][1].contains(k)) << k;
  EXPECT_GE(j["peak_t_step"].get<double>(), j["peak_t"].get<double>()) << "the steps include the curve points";
  EXPECT_EQ(j["particles"], 120);
  EXPECT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][1]["sigma_w"], 20e6);
  std::ifstream curve(dir + "/curve.csv");
  std::string   line1, line2;
  std::getline(curve, line1), std::getline(curve, line2);
  EXPECT_NE(line1.find("compression positive"), std::string::npos);
  EXPECT_NE(line1.find("dilation positive"), std::string::npos);
  EXPECT_NE(line2.find("axial_strain [-]"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir + "/particles_sw5MPa_s31MPa_e0.010.vtp"));
  EXPECT_TRUE(fs::exists(dir + "/bonds_sw20MPa_s31MPa_e0.000.vtp"));
  EXPECT_NE(err.find("shear"), std::string::npos) << "progress on stderr";
}

TEST(BiaxialCli, UnstableBackpressureIsOneLineExitTwoNoOutput)
{
  const std::string dir = testing::TempDir() + "mhbs_biaxial_bad";
  fs::remove_all(dir);
  std::string out, err;
  EXPECT_EQ(run(tiny + " --set test/sigma_w_values=5e6,2e6 --output " + dir, out, err), 2);
  EXPECT_NE(err.find("sigma_w"), std::string::npos) << err;
  EXPECT_NE(err.find("P_eq"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_EQ(run(tiny + " --set test/sigma3_values=1e6,abc --output " + dir, out, err), 2);
  EXPECT_NE(err.find("test/sigma3_values"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir));
}

TEST(BiaxialCli, UnstableBondingStateNamesBondSigmaW)
{
  const std::string dir = testing::TempDir() + "mhbs_biaxial_bad_bond";
  fs::remove_all(dir);
  std::string out, err;
  EXPECT_EQ(run(tiny + " --set bond/sigma_w=2e6 --output " + dir, out, err), 2);
  EXPECT_NE(err.find("bond/sigma_w = 2000000"), std::string::npos) << err;
  EXPECT_EQ(err.find("state/sigma_w"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(dir));
}

TEST(BiaxialCli, GenerationReportsProgress)
{
  // Issue 7, item 13: the radius expansion ran silently (minutes for large samples).
  const std::string dir = testing::TempDir() + "mhbs_biaxial_progress";
  fs::remove_all(dir);
  std::string out, err;
  ASSERT_EQ(run(tiny + " --set bond/enabled=false --output " + dir, out, err), 0) << err;
  EXPECT_NE(err.find("generate: 100 % done"), std::string::npos) << err;
}

TEST(BiaxialCli, SampleSizeIsBoundedByMemory)
{
  // 5e6 disks under a 3 GB address-space limit: refused at once with the bound,
  // instead of minutes of preparation and a crash.
  const std::string dir = testing::TempDir() + "mhbs_biaxial_memory";
  fs::remove_all(dir);
  std::string out, err;
  const auto  t0   = std::chrono::steady_clock::now();
  const int   code = run(tiny + " --set sample/particles=5000000 --output " + dir, out, err, "ulimit -v 3000000;");
  EXPECT_EQ(code, 2) << err;
  EXPECT_NE(err.find("sample/particles = 5000000"), std::string::npos) << err;
  EXPECT_NE(err.find("memory"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  EXPECT_FALSE(fs::exists(dir));
}

TEST(BiaxialCli, AnExplicitSingleValueIsNeverSilentlyOverridden)
{
  // `mhbs biaxial examples/biaxial.prm --set state/sigma_w=10e6` ran at the file's
  // 5 and 20 MPa instead: now the conflict is one line naming both keys, and
  // emptying the list makes the single value count.
  const std::string dir = testing::TempDir() + "mhbs_biaxial_override";
  fs::remove_all(dir);
  const std::string example = std::string(MHBS_SOURCE_DIR) + "/examples/biaxial.prm";
  std::string       out, err;
  EXPECT_EQ(run(example + " --set state/sigma_w=10e6 --output " + dir, out, err), 2);
  EXPECT_EQ(err.rfind("mhbs: error: state/sigma_w = 10e6: would be ignored: test/sigma_w_values", 0), 0u) << err;
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_EQ(run(example + " --set test/sigma3_values=1e6,2e6 --output " + dir, out, err), 2)
      << "the file's state/sigma3 and a list";
  EXPECT_NE(err.find("state/sigma3"), std::string::npos) << err;
  EXPECT_EQ(run(tiny + " --set test/sigma_w_values= --set state/sigma_w=10e6 --json --output " + dir, out, err), 0)
      << err;
  EXPECT_EQ(nlohmann::json::parse(out)["runs"][0]["sigma_w"].get<double>(), 10e6);
}

// bond/stiffness_factor must be > 0: one line naming it, exit 2, no output.
TEST(BiaxialCli, NonPositiveBondStiffnessFactorIsOneLineExitTwo)
{
  const std::string dir = testing::TempDir() + "mhbs_biaxial_bad_factor";
  fs::remove_all(dir);
  std::string out, err;
  for (const char *v : {"0", "-0.5"})
    {
      EXPECT_EQ(run(tiny + " --set bond/stiffness_factor=" + v + " --output " + dir, out, err), 2) << v;
      EXPECT_NE(err.find("bond/stiffness_factor"), std::string::npos) << err;
      EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
      EXPECT_FALSE(fs::exists(dir));
    }
}
