// The statistics of `mhbs validate` (fit/validation) against hand-computed
// values: mean, sample standard deviation, standard error, the agreement verdict
// (|difference| <= 2 standard errors of the difference), the groups and the
// measures of a curve. No DEM: the numbers are made up so that each can be
// checked on paper.
#include "fit/validation.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace mhbs::fit;

// Tolerance 1e-12 relative: a handful of additions and one square root.
TEST(Validation, EstimateIsTheHandComputedMeanSdAndStandardError)
{
  // {1, 2, 3, 6}: mean 3, squares of the deviations 4 + 1 + 0 + 9 = 14, sd =
  // √(14/3), standard error sd/√4. The NaN (a run without the measure) is left out.
  const Estimate e = estimate({1, 2, std::nan(""), 3, 6});
  EXPECT_EQ(e.scatter.n, 4);
  EXPECT_NEAR(e.scatter.mean, 3.0, 1e-12);
  EXPECT_NEAR(e.scatter.sd, std::sqrt(14.0 / 3.0), 1e-12);
  EXPECT_NEAR(e.standard_error, std::sqrt(14.0 / 3.0) / 2.0, 1e-12);
  // One value: a mean, no scatter.
  const Estimate one = estimate({5});
  EXPECT_EQ(one.scatter.mean, 5.0);
  EXPECT_TRUE(std::isnan(one.scatter.sd));
  EXPECT_TRUE(std::isnan(one.standard_error));
}

TEST(Validation, AgreementIsTheDifferenceWithinTwoOfItsStandardErrors)
{
  // Walled {7, 9}: mean 8, sd √2, se 1. RVE {10, 12}: mean 11, se 1. The
  // difference 3 has the standard error √(1 + 1) = 1.414, 2 se = 2.83 < 3: no.
  // RVE {9, 11} (mean 10): 2 <= 2.83: yes. Both sides of the bound, so a verdict
  // that ignored the scatter (or used one standard error) fails one of them
  // (with a factor 1 in fit::agreement the d = 2 and 2.5 cases fail).
  const Estimate  walled = estimate({7, 9});
  const Agreement off    = agreement(estimate({10, 12}), walled);
  EXPECT_NEAR(off.difference, 3.0, 1e-12);
  EXPECT_NEAR(off.standard_error, std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(off.defined);
  EXPECT_FALSE(off.agrees);
  const Agreement on = agreement(estimate({9, 11}), walled);
  EXPECT_NEAR(on.difference, 2.0, 1e-12);
  EXPECT_TRUE(on.agrees);
  // A difference of 2.5 agrees at 2 standard errors, not at 1: the factor is 2.
  EXPECT_TRUE(agreement(estimate({9.5, 11.5}), walled).agrees);
  EXPECT_GT(2.5, 1 * std::sqrt(2.0));
  // One seed on a side: no standard error, no verdict (never a "yes").
  const Agreement none = agreement(estimate({8}), walled);
  EXPECT_FALSE(none.defined);
  EXPECT_FALSE(none.agrees);
}

namespace
{
  ValidationRun made_up_run(bool periodic, std::size_t n, long seed, double peak)
  {
    ValidationRun r;
    r.periodic = periodic, r.particles = n, r.seed = seed, r.done = true;
    r.values.fill(1.0);
    r.values[Measure::peak_t] = peak;
    r.contact_updates = 100 * std::uint64_t(seed), r.wall_time_s = double(seed);
    return r;
  }
} // namespace

TEST(Validation, GroupsPutTheWalledTestFirstAndCompareEverySizeWithIt)
{
  // The plan's order is walled first; a resumed list may come in any order, and
  // unfinished runs do not count.
  std::vector<ValidationRun> runs = {made_up_run(true, 400, 1, 10), made_up_run(false, 800, 1, 7),
                                     made_up_run(true, 400, 2, 12), made_up_run(false, 800, 2, 9),
                                     made_up_run(true, 100, 1, 9),  made_up_run(true, 100, 2, 11)};
  runs.push_back(made_up_run(true, 100, 3, 1e9));
  runs.back().done = false;
  const auto g     = validation_groups(runs);
  ASSERT_EQ(g.size(), 3u);
  EXPECT_FALSE(g[0].periodic);
  EXPECT_EQ(g[0].particles, 800u);
  EXPECT_EQ(g[1].particles, 400u);
  EXPECT_EQ(g[2].particles, 100u);
  EXPECT_EQ(g[2].n, 2u);
  EXPECT_NEAR(g[1].measures[Measure::peak_t].scatter.mean, 11.0, 1e-12);
  EXPECT_FALSE(g[1].against_walled[Measure::peak_t].agrees); // 3 > 2.83, as above
  EXPECT_TRUE(g[2].against_walled[Measure::peak_t].agrees);  // 2 <= 2.83
  EXPECT_NEAR(g[1].contact_updates_mean, 150.0, 1e-12);
  EXPECT_NEAR(g[1].wall_time_mean_s, 1.5, 1e-12);
  // validation.csv: one row per group and measure, the verdicts as computed.
  const std::string csv = validation_csv(g);
  EXPECT_NE(csv.find("rve,400,2,peak_t,Pa,11,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",no\n"), std::string::npos);
  EXPECT_NE(csv.find(",yes\n"), std::string::npos);
}

TEST(Validation, CurveMeasuresAreThePeakTheResidualTheDilatancyAndTheLateralStress)
{
  // t rises linearly to its peak 2 MPa at ε_a = 1 %, falls to 1 MPa by the end
  // (the last point at 2.05 %); ε_v grows by 0.5 % and ε_lat by −1.5 % after the
  // peak: sin ψ = 0.005 / (0.0105 + 0.015). The residual t is the mean over
  // ε_a >= 0.9 × 2.05 % = 1.845 %: the points at 1.9 and 2.05 %, t = 1.1 and 1.0 MPa.
  ValidationRun run;
  run.periodic = true;
  for (int k = 0; k <= 20; ++k)
    {
      const double e = k == 20 ? 0.0205 : 0.001 * k, t = k <= 10 ? 0.2e6 * k : 2e6 - 0.1e6 * (k - 10);
      PathPoint    p;
      p.eps_a = e, p.eps_lat = k <= 10 ? 0 : -0.0015 * (k - 10), p.eps_v = k <= 10 ? 0 : 0.0005 * (k - 10);
      p.sigma3 = k == 20 ? 1.01e6 : 1e6, p.sigma1 = p.sigma3 + 2 * t;
      p.intact_fraction = 1 - 0.01 * k;
      run.curve.push_back(p);
    }
  measure_curve(run, 1e6);
  EXPECT_NEAR(run.values[Measure::peak_t], 2e6, 1e-6);
  EXPECT_NEAR(run.values[Measure::axial_strain_at_peak], 0.01, 1e-15);
  EXPECT_NEAR(run.values[Measure::E50], 4e6 / 0.01, 1e-3); // q linear from 0: secant = slope
  EXPECT_NEAR(run.values[Measure::dilatancy_angle], std::asin(0.005 / 0.0255) * 180 / M_PI, 1e-9);
  EXPECT_NEAR(run.values[Measure::residual_t], 1.05e6, 1e-6);
  EXPECT_NEAR(run.values[Measure::intact_at_peak], 0.9, 1e-15);
  EXPECT_NEAR(run.sigma3_max_deviation, 0.01, 1e-12);
  EXPECT_NEAR(run.sigma3_mean, 1e6 + 0.01e6 / 21, 1e-6);
}

TEST(Validation, PlanIsSizeMajorWithTheWalledTestFirst)
{
  const auto plan = plan_validation(800, {200, 400}, {3, 5});
  ASSERT_EQ(plan.size(), 6u);
  EXPECT_EQ(plan[0].name, "walled_seed_3");
  EXPECT_EQ(plan[1].name, "walled_seed_5");
  EXPECT_EQ(plan[2].name, "rve_200_seed_3");
  EXPECT_EQ(plan[5].name, "rve_400_seed_5");
  // The RVE is the walled test's material in a square cell at its strain rate.
  ValidationSpec spec;
  spec.biaxial.strain_rate = 0.02, spec.biaxial.contact.mu = 0.3, spec.sigma3 = 2e6;
  const mhbs::micro::RveSpec r = validation_rve_spec(spec, 400, 5);
  EXPECT_EQ(r.base.sample.particles, 400u);
  EXPECT_EQ(r.base.sample.seed, 5u);
  EXPECT_EQ(r.base.sample.aspect, 1.0);
  EXPECT_EQ(r.base.contact.mu, 0.3);
  EXPECT_EQ(r.strain_rate, 0.02);
  EXPECT_EQ(r.sigma, 2e6);
}
