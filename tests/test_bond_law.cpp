// Bond law (Eqs 1–4) against hand-computed stiffness and strength values.
#include "micro/bond_law.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace mhbs::micro;

namespace
{
  BondParameters reference_bond()
  {
    // R1 = R2 = 3.8 mm, β = 0.5, touching; hydrate at σw = 10 MPa, 1 °C, 900 kg/m³.
    const auto g = bond_geometry(3.8e-3, 3.8e-3, 0.5, 0.0);
    return bond_parameters(g, hydrate_properties_eq5({10e6, 1.0, 900.0}));
  }
} // namespace

TEST(BondLaw, StiffnessFromEq2)
{
  const auto   g = bond_geometry(3.8e-3, 3.8e-3, 0.5, 0.0);
  const double E = hydrate_properties_eq5({10e6, 1.0, 900.0}).E;
  const auto   p = bond_parameters(g, {E, 1, 1});
  // By hand: R̄ = 3.8 mm, B = 1.9 mm, A_b = R̄²(1 − 0.5·√0.9375 − 2 asin 0.25).
  const double Ab = 3.8e-3 * 3.8e-3 * (1.0 - 0.5 * std::sqrt(0.9375) - 2 * std::asin(0.25));
  const double t  = Ab / 1.9e-3;
  EXPECT_NEAR(p.kn, 1.9e-3 * E / t, 1e-9 * p.kn);
  EXPECT_NEAR(p.ks / p.kn, 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(p.kr, p.kn * 1.9e-3 * 1.9e-3 / 12.0, 1e-12 * p.kr);
}

// bond/stiffness_factor (issue 11 §3): Kn, Ks, Kr scale by the factor, the
// strengths and the width do not. Kn = (B E/t)·f is the same product as the
// unscaled Kn times f (bitwise); Ks and Kr are derived from Kn (a few ulps).
TEST(BondLaw, StiffnessFactorScalesStiffnessNotStrength)
{
  const auto g = bond_geometry(3.8e-3, 3.2e-3, 0.9, 1e-4);
  const auto h = hydrate_properties_eq5({10e6, 1.0, 900.0});
  const auto p = bond_parameters(g, h);
  EXPECT_EQ(bond_parameters(g, h, 1.0).kn, p.kn) << "factor 1: the paper as printed, bitwise";
  for (double f : {1.0 / 65.0, 1.0 / 30.0, 3.0})
    {
      const auto q = bond_parameters(g, h, f);
      EXPECT_EQ(q.kn, p.kn * f) << f;
      EXPECT_DOUBLE_EQ(q.ks, p.ks * f) << f;
      EXPECT_DOUBLE_EQ(q.kr, p.kr * f) << f;
      EXPECT_EQ(q.R_tb, p.R_tb) << f;
      EXPECT_EQ(q.R_cb, p.R_cb) << f;
      EXPECT_EQ(q.width, p.width) << f;
    }
}

TEST(BondLaw, StrengthLimitsFromEq4cd)
{
  const auto p = reference_bond();
  const auto h = hydrate_properties_eq5({10e6, 1.0, 900.0});
  EXPECT_NEAR(p.R_tb, 1.9e-3 * h.sigma_t, 1e-9);
  EXPECT_NEAR(p.R_cb, 1.9e-3 * h.sigma_c, 1e-9);
}

TEST(BondLaw, ShearAndRollingStrengthVanishAtTipsAndPeakInside)
{
  const double Rt = 1.0, Rc = 3.0, B = 0.5;
  EXPECT_EQ(shear_strength(-Rt, Rt, Rc), 0.0);
  EXPECT_EQ(shear_strength(Rc, Rt, Rc), 0.0);
  EXPECT_EQ(shear_strength(5.0, Rt, Rc), 0.0);
  // Hand value at Fn = 0: 1.38·0.38·1·ln(4)^0.59.
  EXPECT_NEAR(shear_strength(0.0, Rt, Rc), 1.38 * 0.38 * std::pow(std::log(4.0), 0.59), 1e-14);
  EXPECT_NEAR(rolling_strength(0.0, Rt, Rc, B), B * 1.366 * 0.741 * std::pow(std::log(4.0), 0.59), 1e-14);
  // x ln(K/x)^0.59 peaks where ln(K/x) = 0.59, i.e. Fn + Rt = K e^-0.59.
  const double x_peak = 4.0 * std::exp(-0.59);
  EXPECT_GT(shear_strength(x_peak - Rt, Rt, Rc), shear_strength(x_peak - Rt - 0.05, Rt, Rc));
  EXPECT_GT(shear_strength(x_peak - Rt, Rt, Rc), shear_strength(x_peak - Rt + 0.05, Rt, Rc));
}

TEST(BondLaw, PulledApartBreaksInTensionAtRtb)
{
  const auto p = reference_bond();
  BondState  s;
  // Open the bond in steps of 1 % of the displacement that reaches Rtb.
  const double du    = -0.01 * p.R_tb / p.kn;
  int          steps = 0;
  BreakMode    mode  = BreakMode::none;
  while (mode == BreakMode::none && steps < 1000)
    mode = update_bond(p, s, du, 0, 0), ++steps;
  EXPECT_EQ(mode, BreakMode::tension);
  EXPECT_NEAR(steps, 100, 1); // 100 steps of 0.01 Rtb reach Rtb (±1 for round-off)
  EXPECT_FALSE(s.intact);
  EXPECT_EQ(s.Fn, 0.0);
  EXPECT_EQ(update_bond(p, s, -du, 0, 0), BreakMode::none) << "broken bonds never re-form";
  EXPECT_EQ(s.Fn, 0.0);
}

TEST(BondLaw, CrushedBreaksInCompressionAtRcb)
{
  const auto p = reference_bond();
  BondState  s;
  EXPECT_EQ(update_bond(p, s, 0.999 * p.R_cb / p.kn, 0, 0), BreakMode::none);
  EXPECT_EQ(update_bond(p, s, 0.002 * p.R_cb / p.kn, 0, 0), BreakMode::compression);
}

TEST(BondLaw, ShearBreaksOnTheEq3Ellipse)
{
  const auto   p  = reference_bond();
  const double Fn = 0.3 * p.R_cb;
  const double rs = shear_strength(Fn, p.R_tb, p.R_cb), rr = rolling_strength(Fn, p.R_tb, p.R_cb, p.width);
  // Points on a ray M/Rrb0 = Fs/Rsb0 = λ/√2: the ellipse is crossed at λ = 1.
  for (double lambda : {0.99, 1.01})
    {
      const double fs = lambda * rs / std::sqrt(2.0), m = lambda * rr / std::sqrt(2.0);
      EXPECT_EQ(breakage_test(p, Fn, fs, m), lambda < 1 ? BreakMode::none : BreakMode::shear);
    }
  // Pure shear: break between 0.999 and 1.001 Rsb0 (set by the shear increment).
  BondState s;
  s.Fn = Fn;
  EXPECT_EQ(update_bond(p, s, 0, 0.999 * rs / p.ks, 0), BreakMode::none);
  EXPECT_EQ(update_bond(p, s, 0, 0.002 * rs / p.ks, 0), BreakMode::shear);
}

TEST(BondLaw, IncrementalUpdateReproducesEq1)
{
  const auto p = reference_bond();
  BondState  s;
  update_bond(p, s, 1e-7, 2e-7, 3e-5);
  update_bond(p, s, 1e-7, -1e-7, -1e-5);
  EXPECT_NEAR(s.Fn, p.kn * 2e-7, 1e-12 * p.kn * 2e-7);
  EXPECT_NEAR(s.Fs, p.ks * 1e-7, 1e-12 * p.ks * 1e-7);
  EXPECT_NEAR(s.M, p.kr * 2e-5, 1e-12 * p.kr * 2e-5);
}

TEST(BondLaw, BackpressureSwitchKeepsStoredForcesAndChangesStiffness)
{
  const auto g   = bond_geometry(3.8e-3, 3.8e-3, 0.5, 0.0);
  const auto p4  = bond_parameters(g, hydrate_properties_eq5({4e6, 1.0, 900.0}));
  const auto p20 = bond_parameters(g, hydrate_properties_eq5({20e6, 1.0, 900.0}));
  BondState  s;
  update_bond(p4, s, 1e-7, 0, 0);
  const double Fn_before = s.Fn;
  update_bond(p20, s, 0, 0, 0); // the switch itself moves nothing
  EXPECT_EQ(s.Fn, Fn_before);
  update_bond(p20, s, 1e-7, 0, 0);
  EXPECT_NEAR(s.Fn - Fn_before, p20.kn * 1e-7, 1e-9 * p20.kn * 1e-7);
  EXPECT_GT(p20.kn, p4.kn);
  EXPECT_GT(p20.R_tb, p4.R_tb);
}
