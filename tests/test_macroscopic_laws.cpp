// Macroscopic laws with the paper's constants against hand-computed check values.
#include "fit/macroscopic_laws.h"
#include "micro/input_error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

using namespace mhbs::fit;

namespace
{
  MacroState reference_state() // the foundation issue's check state
  {
    MacroState s;
    s.hydrate = {10e6, 1.0, 900.0};
    s.S_MH    = 0.4;
    s.sigma3  = 1e6;
    return s;
  }
} // namespace

TEST(MacroscopicLaws, Eq12CheckValue)
{
  // 6.92·1 MPa + 0.55·295.80 MPa·0.2^0.3 = 107.3 MPa (issue check value, 4 digits).
  EXPECT_NEAR(E50_eq12(reference_state()) / 1e6, 107.3, 0.05);
}

TEST(MacroscopicLaws, Eq14CheckValue)
{
  EXPECT_NEAR(cohesion_eq14(reference_state()) / 1e6, 0.622, 0.001); // 0.6226: the issue prints 3 digits
}

TEST(MacroscopicLaws, Eq16CheckValue) { EXPECT_NEAR(friction_angle_eq16(reference_state()), 18.85, 0.005); }

TEST(MacroscopicLaws, Eq8ByHand)
{
  // E50/pa = 6.46·(1e6/pa) + (1.36·(1e7/pa) + 1470)·0.2^0.3
  const double pa       = 1.01e5;
  const double expected = pa * (6.46 * 1e6 / pa + (1.36 * 1e7 / pa + 1470.0) * std::pow(0.2, 0.3));
  EXPECT_NEAR(E50_eq8(reference_state()), expected, 1e-6 * expected);
  EXPECT_NEAR(expected / 1e6, 107.3, 0.03 * 107.3); // Eq 8 and Eq 12 fit the same tests
}

TEST(MacroscopicLaws, Eq10aAnd10bByHand)
{
  const double pa = 1.01e5, w = 1e7 / pa;
  EXPECT_NEAR(cohesion_eq10a(reference_state()), pa * (0.115 * w - 0.10) * std::pow(0.2, 0.43), 1e-6);
  EXPECT_NEAR(friction_angle_eq10b(reference_state()), 23.2 - 0.14 * std::pow(w, 0.72), 1e-12);
}

TEST(MacroscopicLaws, FrictionAngleFallsAndCohesionRisesWithBackpressure)
{
  // Paper §5.2 and Fig 16: the sign fix C1 = +0.14 makes Eq 10b agree with Eq 16.
  MacroState lo = reference_state(), hi = reference_state();
  lo.hydrate.sigma_w = 5e6;
  hi.hydrate.sigma_w = 20e6;
  EXPECT_GT(friction_angle_eq10b(lo), friction_angle_eq10b(hi));
  EXPECT_GT(friction_angle_eq16(lo), friction_angle_eq16(hi));
  EXPECT_LT(cohesion_eq10a(lo), cohesion_eq10a(hi));
  EXPECT_LT(cohesion_eq14(lo), cohesion_eq14(hi));
  EXPECT_LT(E50_eq12(lo), E50_eq12(hi));
  // The two φ forms describe the same tests: within 1.5° over 5–20 MPa.
  EXPECT_NEAR(friction_angle_eq10b(lo), friction_angle_eq16(lo), 1.5);
  EXPECT_NEAR(friction_angle_eq10b(hi), friction_angle_eq16(hi), 1.5);
}

TEST(MacroscopicLaws, SurrogateRejectsBadStates)
{
  MacroState s = reference_state();
  s.S_MH       = 0.2;
  EXPECT_THROW(surrogate_parameters(s), mhbs::InputError);
  s                 = reference_state();
  s.hydrate.sigma_w = 2e6;
  EXPECT_THROW(surrogate_parameters(s), mhbs::InputError);
  s        = reference_state();
  s.sigma3 = -1;
  EXPECT_THROW(surrogate_parameters(s), mhbs::InputError);
  EXPECT_NO_THROW(surrogate_parameters(reference_state()));
}

TEST(MacroscopicLaws, FittedConstantsAreUsed)
{
  MacroLawConstants k;
  k.a1         = 0.0;
  k.a2         = 1.0;
  k.a3         = 1.0;
  const auto m = surrogate_parameters(reference_state(), k);
  EXPECT_NEAR(m.E50, mhbs::micro::hydrate_properties_eq5({10e6, 1.0, 900.0}).E * 0.2, 1e-3);
}

TEST(MacroscopicLaws, NonFiniteOrOutOfRangeResultsNameTheLawAndItsConstants)
{
  // Issue 7, item 10: a3 = -1000 makes (S - S0)^a3 overflow; b2 likewise; phi_host
  // far off puts phi out of (0, 90).
  auto message = [](MacroLawConstants k) {
    try
      {
        surrogate_parameters(reference_state(), k);
      }
    catch (const mhbs::InputError &e)
      {
        return std::string(e.what());
      }
    return std::string();
  };
  MacroLawConstants k;
  k.a3 = -1000;
  EXPECT_NE(message(k).find("laws/a3"), std::string::npos) << message(k);
  EXPECT_NE(message(k).find("Eq 12"), std::string::npos) << message(k);
  k    = {};
  k.b2 = -1000;
  EXPECT_NE(message(k).find("laws/b2"), std::string::npos) << message(k);
  k          = {};
  k.phi_host = 200;
  EXPECT_NE(message(k).find("laws/phi_host"), std::string::npos) << message(k);
  EXPECT_EQ(message({}), "");
}

// One table of the law constants: every constant once, and every law's fitted
// and given constants are its rows (same member), so a parameter laws/<name>
// reaches exactly the member the fits change.
TEST(MacroscopicLaws, TheLawsConstantsAreTheRowsOfOneTable)
{
  const auto           &table = mhbs::fit::law_constants();
  std::set<std::string> names;
  for (const auto &c : table)
    EXPECT_TRUE(names.insert(c.name).second) << c.name << " twice";
  EXPECT_EQ(table.front().name, std::string("S_MH0"));
  std::size_t in_laws = 0;
  for (const auto &law : mhbs::fit::laws())
    for (const auto *list : {&law.constants, &law.given})
      for (const auto &[name, member] : *list)
        {
          ++in_laws;
          const auto row = std::find_if(table.begin(), table.end(),
                                        [&](const mhbs::fit::LawConstant &c) { return std::string(c.name) == name; });
          ASSERT_NE(row, table.end()) << name;
          EXPECT_TRUE(row->member == member) << name;
        }
  EXPECT_EQ(in_laws + 1, table.size()) << "every constant but S_MH0 belongs to one law";
}
