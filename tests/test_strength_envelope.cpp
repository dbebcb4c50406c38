// The peak strength line t = s sinφ + c cosφ: exact for points on a known line,
// least squares otherwise, refused without two distinct confining stresses.
#include "micro/input_error.h"
#include "micro/strength_envelope.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace mhbs;

TEST(StrengthEnvelope, RecoversAKnownLineAndItsLeastSquaresFit)
{
  const double        phi = 24.0 * M_PI / 180, c = 0.6e6;
  std::vector<double> s = {1.5e6, 3e6, 4.5e6}, t;
  for (double x : s)
    t.push_back(x * std::sin(phi) + c * std::cos(phi));
  const auto line = micro::fit_strength_line(s, t);
  EXPECT_NEAR(line.phi_deg, 24.0, 1e-12);
  EXPECT_NEAR(line.c, c, 1e-6);
  // Symmetric noise ±δ on the outer points and ∓2δ... keeps the fit: residuals (δ, −2δ, δ)
  // are orthogonal to (1, s) for equally spaced s, so the least-squares line is the same.
  t[0] += 1e4, t[1] -= 2e4, t[2] += 1e4;
  const auto noisy = micro::fit_strength_line(s, t);
  EXPECT_NEAR(noisy.phi_deg, 24.0, 1e-9);
  EXPECT_NEAR(noisy.c, c, 1e-3);
  EXPECT_THROW(micro::fit_strength_line({1e6}, {1e6}), InputError);
  EXPECT_THROW(micro::fit_strength_line({1e6, 1e6}, {1e6, 2e6}), InputError);
}

// The secant convention: a cohesionless line is recovered exactly; for a line with
// cohesion the through-origin fit is the hand value asin(Σst/Σs²), steeper than
// the line's own φ (the intercept is folded into the angle).
TEST(StrengthEnvelope, SecantAngleIsTheThroughOriginLeastSquaresFit)
{
  const double        phi = 23.8 * M_PI / 180;
  std::vector<double> s   = {1.5e6, 3e6, 4.5e6}, t;
  for (double x : s)
    t.push_back(x * std::sin(phi));
  EXPECT_NEAR(micro::fit_secant_angle(s, t), 23.8, 1e-12);
  EXPECT_NEAR(micro::fit_secant_angle({2e6}, {1e6}), 30.0, 1e-12);
  // t = 0.4 s + 0.3 MPa: Σst = 0.4·31.5e12 + 0.3e6·9e6 = 15.3e12, Σs² = 31.5e12.
  for (std::size_t i = 0; i < s.size(); ++i)
    t[i] = 0.4 * s[i] + 0.3e6;
  EXPECT_NEAR(micro::fit_secant_angle(s, t), std::asin(15.3 / 31.5) * 180 / M_PI, 1e-10);
  EXPECT_GT(micro::fit_secant_angle(s, t), micro::fit_strength_line(s, t).phi_deg);
  EXPECT_THROW(micro::fit_secant_angle({}, {}), InputError);
  EXPECT_THROW(micro::fit_secant_angle({0.0}, {1e6}), InputError);
}
