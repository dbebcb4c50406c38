// Eq 5 and the stability check against values computed by hand from the paper.
#include "micro/hydrate_properties.h"
#include "micro/input_error.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace mhbs::micro;

namespace
{
  HydrateState state(double sigma_w, double T = 1.0, double rho = 900.0) { return {sigma_w, T, rho}; }
  // SPEC §5 prints the check values to 4 significant digits: 0.05 % tolerance.
  void expect_close(double computed, double expected_MPa)
  {
    EXPECT_NEAR(computed / 1e6, expected_MPa, 5e-4 * expected_MPa);
  }
} // namespace

TEST(HydrateProperties, CheckValuesAt5MPa)
{
  const auto p = hydrate_properties_eq5(state(5e6));
  expect_close(p.E, 280.8);
  expect_close(p.sigma_c, 6.98);
  expect_close(p.sigma_t, 3.87);
}

TEST(HydrateProperties, CheckValuesAt20MPa)
{
  const auto p = hydrate_properties_eq5(state(20e6));
  expect_close(p.E, 325.8);
  expect_close(p.sigma_c, 19.13);
  expect_close(p.sigma_t, 10.62);
}

TEST(HydrateProperties, LinearInBackpressureWithPrintedSlopes)
{
  // Eq 5 slopes in σw are 3, 0.81, 0.45 (dimensionless): exact for a linear law.
  const auto a = hydrate_properties_eq5(state(8e6)), b = hydrate_properties_eq5(state(9e6));
  EXPECT_NEAR((b.E - a.E) / 1e6, 3.00, 1e-9);
  EXPECT_NEAR((b.sigma_c - a.sigma_c) / 1e6, 0.81, 1e-9);
  EXPECT_NEAR((b.sigma_t - a.sigma_t) / 1e6, 0.45, 1e-9);
}

TEST(HydrateProperties, StrengthFallsWithTemperatureRisesWithDensity)
{
  const auto ref   = hydrate_properties_eq5(state(10e6, 1.0, 900));
  const auto hot   = hydrate_properties_eq5(state(10e6, 5.0, 900));
  const auto dense = hydrate_properties_eq5(state(10e6, 1.0, 920));
  EXPECT_LT(hot.E, ref.E);
  EXPECT_LT(hot.sigma_t, ref.sigma_t);
  EXPECT_GT(dense.sigma_c, ref.sigma_c);
  EXPECT_NEAR(dense.E - ref.E, 1.01e5 * 4950.50 * 0.02, 1e-3); // ∂E/∂ρ by hand
}

TEST(HydrateStability, EquilibriumPressureAtOneDegreeIsPaperCriticalPressure)
{
  EXPECT_NEAR(phase_equilibrium_pressure(1.0), 2.9e6, 1e-6 * 2.9e6);
}

TEST(HydrateStability, EquilibriumPressureFollowsClausiusClapeyron)
{
  // ln(P2/P1) = 9459 (1/T1 − 1/T2): independent of the constant a.
  const double r = std::log(phase_equilibrium_pressure(10.0) / phase_equilibrium_pressure(1.0));
  EXPECT_NEAR(r, 9459.0 * (1.0 / 274.15 - 1.0 / 283.15), 1e-12);
  EXPECT_GT(phase_equilibrium_pressure(10.0), 8e6); // methane hydrate at 10 °C: ~7–9 MPa
  EXPECT_LT(phase_equilibrium_pressure(10.0), 1e7);
}

TEST(HydrateStability, UnstableStateIsAnInputError)
{
  EXPECT_THROW(checked_hydrate_properties(state(2.5e6)), mhbs::InputError);
  EXPECT_THROW(checked_hydrate_properties(state(2.9e6 * (1 - 1e-9))), mhbs::InputError);
  EXPECT_NO_THROW(checked_hydrate_properties(state(3.0e6)));
  try
    {
      checked_hydrate_properties(state(2e6));
      FAIL();
    }
  catch (const mhbs::InputError &e)
    {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("state/sigma_w"), std::string::npos) << msg;
      EXPECT_NE(msg.find("P_eq"), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line";
    }
}

TEST(HydrateStability, NonPositivePropertiesAreAnInputError)
{
  // ρ = 300 kg/m³ at 10 MPa: E/pa = 297.0 − 1.98 + 1485.2 − 1821.8 = −41.6 < 0.
  const auto p = hydrate_properties_eq5(state(10e6, 1.0, 300.0));
  ASSERT_LT(p.E, 0.0);
  EXPECT_THROW(checked_hydrate_properties(state(10e6, 1.0, 300.0)), mhbs::InputError);
  // ρ = 500 kg/m³ at 5 MPa: E > 0 but σt/pa = 22.28 − 1.15 + 50.88 − 74.39 = −2.39 < 0.
  const auto q = hydrate_properties_eq5(state(5e6, 1.0, 500.0));
  ASSERT_GT(q.E, 0.0);
  ASSERT_LT(q.sigma_t, 0.0);
  EXPECT_THROW(checked_hydrate_properties(state(5e6, 1.0, 500.0)), mhbs::InputError);
}
