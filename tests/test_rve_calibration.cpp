// fit/rve_calibration: E50 of synthetic curves against hand-computed values at
// any sampling, the plane-strain elastic constants of an isotropic tangent, the
// peak-line fit with its standard errors.
#include "fit/rve_calibration.h"
#include "micro/input_error.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace mhbs::fit;

namespace
{
  /// Bilinear rise, q = 4 GPa ε to (0.5e-3, 2 MPa), then 1 GPa to the peak
  /// (3.5e-3, 5 MPa), then a drop to 3 MPa at 5e-3 and a partial recovery.
  double bilinear(double e)
  {
    if (e <= 0.5e-3)
      return 4e9 * e;
    if (e <= 3.5e-3)
      return 2e6 + 1e9 * (e - 0.5e-3);
    if (e <= 5e-3)
      return 5e6 - 2e6 * (e - 3.5e-3) / 1.5e-3;
    return 3e6 + 0.2e9 * (e - 5e-3);
  }
} // namespace

TEST(RveCalibration, E50OfABilinearCurveIsTheHandValueAtAnySampling)
{
  // Half the peak, 2.5 MPa, is reached at ε = 0.5e-3 + 0.5e6 / 1e9 = 1e-3: E50 = 2.5e6 / 1e-3.
  for (double h : {0.5e-3, 0.25e-3, 1e-4, 5e-5, 1e-5})
    {
      std::vector<double> e, q;
      for (int k = 0; k * h <= 8e-3 + 1e-12; ++k)
        e.push_back(k * h), q.push_back(bilinear(k * h));
      EXPECT_NEAR(secant_modulus_at_half_peak(e, q), 2.5e9, 2.5e9 * 1e-12) << "increment " << h;
    }
  // Non-uniform sampling: only the kink and the peak need to be points.
  const std::vector<double> e{0, 0.3e-3, 0.5e-3, 1.7e-3, 3.5e-3, 4e-3, 7e-3};
  std::vector<double>       q;
  for (double x : e)
    q.push_back(bilinear(x));
  EXPECT_NEAR(secant_modulus_at_half_peak(e, q), 2.5e9, 2.5e9 * 1e-12);
  // A non-zero start: the secant from the start to its half-way rise.
  std::vector<double> q1 = q, e1 = e;
  for (double &x : q1)
    x += 1e6;
  for (double &x : e1)
    x += 0.01;
  EXPECT_NEAR(secant_modulus_at_half_peak(e1, q1), 2.5e9, 2.5e9 * 1e-9);
  // Undefined: one point, or the peak at the start.
  EXPECT_TRUE(std::isnan(secant_modulus_at_half_peak({0}, {0})));
  EXPECT_TRUE(std::isnan(secant_modulus_at_half_peak({0, 1e-3}, {1e6, 0.5e6})));
}

TEST(RveCalibration, PathSummaryPeakAndDilationAngle)
{
  // t rises to its peak at the third point; after it ε_a grows by 0.5e-3 and
  // ε_lat by −1.5e-3: Δε_v = 1e-3, Δε_a − Δε_lat = 2e-3, sin ψ = 0.5, ψ = 30°.
  std::vector<PathPoint> p(4);
  const double           s1[] = {1e6, 3e6, 5e6, 4e6};
  const double           ea[] = {0, 1e-3, 2e-3, 2.5e-3}, el[] = {0, -0.2e-3, -0.4e-3, -1.9e-3};
  for (int k = 0; k < 4; ++k)
    {
      p[k].sigma1 = s1[k], p[k].sigma3 = 1e6, p[k].eps_a = ea[k], p[k].eps_lat = el[k];
      p[k].eps_v           = -(ea[k] + el[k]);
      p[k].intact_fraction = 1 - 0.1 * k;
    }
  const PathSummary r = summarise_path(p);
  EXPECT_EQ(r.peak_index, 2u);
  EXPECT_DOUBLE_EQ(r.peak_t, 2e6);
  EXPECT_DOUBLE_EQ(r.peak_s, 3e6);
  EXPECT_DOUBLE_EQ(r.strain_at_peak, 2e-3);
  EXPECT_DOUBLE_EQ(r.intact_at_peak, 0.8);
  EXPECT_NEAR(r.E50, 2e6 / 1e-3, 1e-3); // q0 = 0, half the peak q = 2 MPa at ε = 1e-3
  const double dv = p[3].eps_v - p[2].eps_v, dg = (ea[3] - ea[2]) - (el[3] - el[2]);
  EXPECT_NEAR(r.psi_deg, std::asin(dv / dg) * 180 / M_PI, 1e-12);
  EXPECT_NEAR(r.psi_deg, 30.0, 1e-9);
  p.pop_back(); // the peak is the last point: no post-peak dilation
  EXPECT_TRUE(std::isnan(summarise_path(p).psi_deg));
}

TEST(RveCalibration, PlaneStrainConstantsOfAnIsotropicTangent)
{
  const double    E = 4e9, nu = 0.12, lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), G = E / (2 * (1 + nu));
  Eigen::Matrix3d C;
  C << lambda + 2 * G, lambda, 0, lambda, lambda + 2 * G, 0, 0, 0, 2 * G;
  const ElasticConstants k = plane_strain_isotropic(C);
  EXPECT_NEAR(k.E, E, 1e-6 * E);
  EXPECT_NEAR(k.nu, nu, 1e-12);
  EXPECT_NEAR(k.G, G, 1e-6 * G);
  EXPECT_NEAR(k.G_shear, G, 1e-6 * G);
  EXPECT_NEAR(k.M, E / (1 - nu * nu), 1e-6 * E);
}

TEST(RveCalibration, PeakLineRecoversCohesionAndFriction)
{
  const double        c = 1.5e6, phi = 30 * M_PI / 180;
  std::vector<double> s{3e6, 5e6, 7e6}, t;
  for (double x : s)
    t.push_back(c * std::cos(phi) + x * std::sin(phi));
  StrengthFit f = fit_peak_line(s, t);
  EXPECT_NEAR(f.c, c, 1e-6);
  EXPECT_NEAR(f.phi_deg, 30.0, 1e-9);
  EXPECT_NEAR(f.r2, 1.0, 1e-12);
  EXPECT_LT(f.max_abs_residual, 1e-6);
  // Noise: standard errors appear; the residuals are what the fit reports.
  t[1] += 0.1e6;
  f = fit_peak_line(s, t);
  EXPECT_GT(f.c_standard_error, 0);
  EXPECT_GT(f.phi_standard_error_deg, 0);
  EXPECT_LT(f.r2, 1.0);
  EXPECT_NEAR(f.max_abs_residual, 2.0 / 3 * 0.1e6, 1.0); // the middle point of three, one moved by δ: 2δ/3
  // Two points: an exact line, standard errors undefined.
  f = fit_peak_line({3e6, 5e6}, {2e6, 3e6});
  EXPECT_NEAR(f.phi_deg, 30.0, 1e-9);
  EXPECT_TRUE(std::isnan(f.c_standard_error));
  EXPECT_LT(f.max_abs_residual, 1e-6);
  EXPECT_THROW(fit_peak_line({3e6}, {2e6}), mhbs::InputError);
  EXPECT_THROW(fit_peak_line({3e6, 3e6}, {2e6, 2.1e6}), mhbs::InputError);
}

TEST(RveCalibration, SecantAtAFixedStrainIsTheHandValueAtAnySampling)
{
  // q = 1 MPa + E1 ε up to ε1 = 5e-4, then E2 slope: the secant to Δε = 1e-3 is
  // (E1 ε1 + E2 (1e-3 − ε1)) / 1e-3 = 750 MPa for E1 = 1 GPa, E2 = 0.5 GPa.
  for (const int n : {7, 40, 401})
    {
      std::vector<double> e, q;
      for (int k = 0; k < n; ++k)
        {
          const double x = 0.004 * k / (n - 1);
          e.push_back(x);
          q.push_back(1e6 + (x <= 5e-4 ? 1e9 * x : 1e9 * 5e-4 + 0.5e9 * (x - 5e-4)));
        }
      EXPECT_NEAR(mhbs::fit::secant_modulus_at_strain(e, q, 1e-3), 750e6, 1e-6 * 750e6) << n << " samples";
    }
  EXPECT_TRUE(std::isnan(mhbs::fit::secant_modulus_at_strain({0, 1e-4}, {0, 1e5}, 1e-3))) << "curve too short";
}

namespace
{
  /// A path whose summary and elastic fit are given directly (no DEM).
  CalibrationPath synthetic_path(double sigma3, double peak_s, double peak_t, double E50, double psi, double nu)
  {
    CalibrationPath p;
    p.sigma3          = sigma3;
    p.summary.peak_s  = peak_s;
    p.summary.peak_t  = peak_t;
    p.summary.E50     = E50;
    p.summary.psi_deg = psi;
    p.elastic.nu      = nu;
    p.elastic.M       = 2 * E50;
    return p;
  }
} // namespace

TEST(RveCalibration, SurrogateOfExactPeaksAndItsChoices)
{
  // Peaks on t = c cos φ + s sin φ with c = 1 MPa, φ = 30°.
  const double                 c = 1e6, phi = M_PI / 6;
  std::vector<CalibrationPath> paths;
  for (double s : {4e6, 8e6, 12e6})
    paths.push_back(synthetic_path(s / 2, s, c * std::cos(phi) + s * std::sin(phi), 1e9, 50, 0.1));
  SurrogateOptions o;
  o.material_nu     = 0.25;
  const Surrogate f = fit_surrogate(paths, o);
  EXPECT_NEAR(f.line.c, c, 1e-6 * c);
  EXPECT_NEAR(f.line.phi_deg, 30, 1e-9);
  EXPECT_DOUBLE_EQ(f.nu, 0.25);
  EXPECT_DOUBLE_EQ(f.E, (1 - 0.25 * 0.25) * 1e9);
  EXPECT_NEAR(f.psi_deg, 30, 1e-9); // the mean ψ clipped to φ
  o.modulus = "initial", o.poisson_ratio = "tangent", o.fitted_dilatancy = false;
  const Surrogate g = fit_surrogate(paths, o);
  EXPECT_DOUBLE_EQ(g.nu, 0.1);
  EXPECT_DOUBLE_EQ(g.E, (1 - 0.1 * 0.1) * 2e9);
  EXPECT_EQ(g.psi_deg, 0);
}

TEST(RveCalibration, SurrogateRefusalsNameTheParameter)
{
  const auto refused = [](std::vector<CalibrationPath> paths, SurrogateOptions o) {
    try
      {
        fit_surrogate(paths, o);
      }
    catch (const mhbs::InputError &e)
      {
        return e.parameter();
      }
    return std::string("accepted");
  };
  std::vector<CalibrationPath> good{synthetic_path(1e6, 2e6, 2e6, 1e9, 5, 0.1),
                                    synthetic_path(2e6, 4e6, 3e6, 1e9, 5, 0.1)};
  SurrogateOptions             o;
  o.material_nu = 0.25;
  EXPECT_EQ(refused(good, o), "accepted");
  auto no_E50           = good;
  no_E50[1].summary.E50 = std::nan("");
  EXPECT_EQ(refused(no_E50, o), "calibrate/max_strain");
  auto bad_nu          = o;
  bad_nu.poisson_ratio = "tangent", good[0].elastic.nu = good[1].elastic.nu = -0.2;
  EXPECT_EQ(refused(good, bad_nu), "calibrate/poisson_ratio");
  std::vector<CalibrationPath> falling{synthetic_path(1e6, 2e6, 3e6, 1e9, 5, 0.1),
                                       synthetic_path(2e6, 4e6, 2e6, 1e9, 5, 0.1)};
  EXPECT_EQ(refused(falling, o), "calibrate/sigma3"); // φ < 0
  auto secant    = o;
  secant.modulus = "secant"; // E_secant 0 in every path
  EXPECT_EQ(refused(std::vector<CalibrationPath>{synthetic_path(1e6, 2e6, 2e6, 1e9, 5, 0.1),
                                                 synthetic_path(2e6, 4e6, 3e6, 1e9, 5, 0.1)},
                    secant),
            "calibrate/modulus");
}
