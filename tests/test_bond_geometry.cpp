// Bond geometry against an independent numerical integration of the region
// between two disks (composite Simpson over the bond width).
#include "micro/bond_geometry.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace mhbs::micro;

namespace
{
  // Area between disk 1 (centre (−R1, 0)) and disk 2 (centre (R2 + t0, 0)) over |y| ≤ B/2.
  double numerical_bond_area(double R1, double R2, double B, double t0)
  {
    const int    n   = 20000; // even; Simpson error ~ h⁴: far below 1e-10 relative here
    const double h   = B / n;
    auto         gap = [&](double y) {
      const double x1 = -R1 + std::sqrt(R1 * R1 - y * y);
      const double x2 = R2 + t0 - std::sqrt(R2 * R2 - y * y);
      return x2 - x1;
    };
    double s = gap(-B / 2) + gap(B / 2);
    for (int i = 1; i < n; ++i)
      s += (i % 2 ? 4.0 : 2.0) * gap(-B / 2 + i * h);
    return s * h / 3.0;
  }
} // namespace

TEST(BondGeometry, EquivalentRadius)
{
  EXPECT_DOUBLE_EQ(equivalent_radius(3e-3, 3e-3), 3e-3);
  EXPECT_DOUBLE_EQ(equivalent_radius(3e-3, 4.5e-3), 2 * 3e-3 * 4.5e-3 / 7.5e-3); // 3.6 mm
}

TEST(BondGeometry, ClosedFormAreaMatchesIntegrationForEqualDisks)
{
  // Equal disks: the closed form is exact, so only quadrature error (≪ 1e-9) remains.
  const double R = 3.8e-3;
  for (double beta : {0.1, 0.5, 1.0, 1.5, 1.9})
    for (double t0 : {0.0, 0.2e-3})
      {
        const double exact = numerical_bond_area(R, R, beta * R, t0);
        EXPECT_NEAR(bond_area(R, beta, t0), exact, 1e-9 * exact) << "beta " << beta << " t0 " << t0;
      }
}

TEST(BondGeometry, HarmonicRadiusApproximatesUnequalDisks)
{
  // With R̄ the two gaps agree to O(y²); the O(y⁴) term differs: 0.5 % covers the
  // paper's extreme size ratio 9/6 for β ≤ 0.5 (the estimate gives ~0.1 %).
  const double R1 = 3.0e-3, R2 = 4.5e-3, Rb = equivalent_radius(R1, R2);
  for (double beta : {0.1, 0.3, 0.5})
    {
      const double num = numerical_bond_area(R1, R2, beta * Rb, 0.0);
      EXPECT_NEAR(bond_area(Rb, beta, 0.0), num, 5e-3 * num) << "beta " << beta;
    }
}

TEST(BondGeometry, SmallBetaLimitIsCubic)
{
  // Series: A_b ≈ R̄² β³/12 for β → 0 (gap y²/R̄ integrated over |y| ≤ βR̄/2).
  const double R = 1.0, beta = 1e-2;
  EXPECT_NEAR(bond_area(R, beta, 0.0), std::pow(beta, 3) / 12.0, 1e-4 * std::pow(beta, 3) / 12.0);
}

TEST(BondGeometry, ThicknessIsAreaOverWidthAndGapAddsStrip)
{
  const auto g0 = bond_geometry(3e-3, 4e-3, 0.4, 0.0);
  const auto g1 = bond_geometry(3e-3, 4e-3, 0.4, 0.1e-3);
  EXPECT_DOUBLE_EQ(g0.thickness, g0.area / g0.width);
  EXPECT_NEAR(g1.area - g0.area, 0.1e-3 * g0.width, 1e-18);
  EXPECT_NEAR(g1.thickness - g0.thickness, 0.1e-3, 1e-15);
  // Overlapping pairs count as touching.
  EXPECT_DOUBLE_EQ(bond_geometry(3e-3, 4e-3, 0.4, -0.05e-3).area, g0.area);
}
