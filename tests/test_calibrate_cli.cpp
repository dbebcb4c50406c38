// `mhbs calibrate` end to end on the FE² example file with a small RVE: the
// surrogate is a Mohr–Coulomb material consistent with its own paths, the
// wellbore command reads surrogate.prm back after the FE² file, the result does
// not depend on the thread count, and one sigma3' is refused.
#include "tests/cli_runner.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using mhbs::test::fresh_output_dir;
using mhbs::test::run_mhbs;

namespace
{
  const std::string fe2_prm = std::string(MHBS_SOURCE_DIR) + "/examples/wellbore_fem_dem.prm";
  // 160 disks, two sigma3' of the example's range, 1e-3 increments to 1.2 %: ~10 s.
  const std::string small = " --set rve/particles=160 --set calibrate/sigma3=3.5e6,5e6"
                            " --set calibrate/strain_increment=1e-3 --set calibrate/max_strain=0.012";

  std::string read(const std::string &path)
  {
    std::ifstream      f(path);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
  }
} // namespace

TEST(CalibrateCli, SurrogateOfASmallRveIsConsistentAndReadsBack)
{
  const auto d = fresh_output_dir("calibrate");
  const auto r = run_mhbs("calibrate " + fe2_prm + small + " --json --output " + d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char *f : {"surrogate.prm", "calibration.csv", "curves.csv", "summary.json"})
    EXPECT_TRUE(std::filesystem::exists(d + "/" + f)) << f;

  const auto  &m = j["surrogate"];
  const double c = m["c"].get<double>(), phi = m["phi"].get<double>(), E = m["E"].get<double>();
  EXPECT_GE(c, 0);
  EXPECT_GT(phi, 0);
  EXPECT_LT(phi, 90);
  const double nu = m["poisson_ratio"].get<double>(), psi = m["dilatancy_angle"].get<double>();
  EXPECT_GT(nu, 0);
  EXPECT_LT(nu, 0.5);
  EXPECT_GE(psi, 0);
  EXPECT_LE(psi, phi);
  // E (modulus = E50) lies within the paths' E50 (1 - nu^2); every path has a peak.
  ASSERT_EQ(j["paths"].size(), 2u);
  double lo = 1e300, hi = 0;
  for (const auto &p : j["paths"])
    {
      lo = std::min(lo, p["E50_young"].get<double>()), hi = std::max(hi, p["E50_young"].get<double>());
      EXPECT_GT(p["peak_t"].get<double>(), 0);
      EXPECT_GT(p["increments"].get<int>(), 1);
      EXPECT_TRUE(std::isfinite(p["E_initial"].get<double>())); // probes that break bonds: any sign
    }
  EXPECT_GE(E, lo);
  EXPECT_LE(E, hi);
  // Two points: the fitted line goes through both peaks (the reported residual is ~0).
  const double res = j["fit"]["max_abs_residual"].get<double>();
  EXPECT_TRUE(j["fit"]["c_standard_error"].is_null());
  for (const auto &p : j["paths"])
    {
      const double t = p["peak_t"].get<double>(), s = p["peak_s"].get<double>();
      const double line = c * std::cos(phi * M_PI / 180) + s * std::sin(phi * M_PI / 180);
      EXPECT_LE(std::abs(t - line), res + 1e-9 * t);
      EXPECT_LE(res, 1e-7 * t);
    }

  // The surrogate after the FE² file: the wellbore runs the fitted constants.
  const auto w =
      run_mhbs("wellbore " + fe2_prm + " " + d +
               "/surrogate.prm --set material/model=mohr_coulomb --set loading/load_steps=2 --json --output " +
               fresh_output_dir("calibrate_wellbore"));
  ASSERT_EQ(w.code, 0) << w.err;
  const auto wm = nlohmann::json::parse(w.out)["material"];
  EXPECT_EQ(wm["source"], "explicit");
  EXPECT_EQ(wm["E"].get<double>(), E);
  EXPECT_EQ(wm["c"].get<double>(), c);
  EXPECT_EQ(wm["phi"].get<double>(), phi);
  EXPECT_EQ(wm["nu"].get<double>(), nu);
  EXPECT_EQ(wm["psi"].get<double>(), psi);

  // Two threads over the paths: the same curves and the same surrogate, bitwise.
  const auto d2 = fresh_output_dir("calibrate_threads");
  const auto r2 = run_mhbs("calibrate " + fe2_prm + small + " --set calibrate/threads=2 --output " + d2);
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_EQ(read(d + "/curves.csv"), read(d2 + "/curves.csv"));
  EXPECT_EQ(read(d + "/surrogate.prm"), read(d2 + "/surrogate.prm"));
}

TEST(CalibrateCli, OneConfiningStressIsRefused)
{
  const auto d = fresh_output_dir("calibrate_one");
  const auto r = run_mhbs("calibrate " + fe2_prm + " --set calibrate/sigma3=1e6 --output " + d);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("calibrate/sigma3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at least two"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d));
  // The default sigma3' needs a drawdown above the pore pressure.
  const auto m = run_mhbs("calibrate " + fe2_prm + " --set loading/mud_pressure=9e6 --output " + d);
  EXPECT_EQ(m.code, 2);
  EXPECT_NE(m.err.find("loading/mud_pressure"), std::string::npos) << m.err;
  EXPECT_FALSE(std::filesystem::exists(d));
}

TEST(CalibrateCli, ConfiningStressesBeyondTheGrainStiffnessAreRefusedUpFront)
{
  // sigma3' above 0.05 rve/kn (mean overlap over ~5 % of a diameter) is refused
  // before any DEM work: no path starts (was an internal error after 17 s for
  // 1e300, and an E50 message blaming calibrate/max_strain for 1e10).
  for (const char *s3 : {"1e300,3e6", "3e6,1e10"})
    {
      const auto d = fresh_output_dir("calibrate_sigma3");
      const auto r =
          run_mhbs("calibrate " + fe2_prm + " --set rve/particles=160 --set calibrate/sigma3=" + s3 + " --output " + d);
      EXPECT_EQ(r.code, 2) << s3 << ": " << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_EQ(r.err.rfind("mhbs: error: calibrate/sigma3 = '", 0), 0u) << r.err;
      EXPECT_NE(r.err.find("0.05 rve/kn = 50000000 Pa"), std::string::npos) << "the allowed range: " << r.err;
      EXPECT_FALSE(std::filesystem::exists(d));
    }
  // The bound follows rve/kn: 3e6 is beyond 0.05 x 5e7 (rve/ks at most rve/kn).
  const auto r = run_mhbs("calibrate " + fe2_prm +
                          " --set rve/kn=5e7 --set rve/ks=2.5e7 --set calibrate/sigma3=1e6,3e6 --output " +
                          fresh_output_dir("calibrate_kn"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("2500000 Pa"), std::string::npos) << r.err;
}
