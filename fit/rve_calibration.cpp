#include "fit/rve_calibration.h"

#include "fit/least_squares.h"
#include "micro/strength_envelope.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mhbs::fit
{
  namespace
  {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    constexpr double deg = 180 / M_PI;
  } // namespace

  double secant_modulus_at_half_peak(const std::vector<double> &strain, const std::vector<double> &q)
  {
    if (strain.size() != q.size() || q.size() < 2)
      return nan;
    const std::size_t ip = std::max_element(q.begin(), q.end()) - q.begin();
    const double      q0 = q[0], qh = q0 + 0.5 * (q[ip] - q0);
    for (std::size_t k = 1; k <= ip; ++k)
      if (q[k] >= qh)
        {
          const double f = q[k] > q[k - 1] ? (qh - q[k - 1]) / (q[k] - q[k - 1]) : 1.0;
          const double e = strain[k - 1] + f * (strain[k] - strain[k - 1]);
          return e > strain[0] ? (qh - q0) / (e - strain[0]) : nan;
        }
    return nan;
  }

  double secant_modulus_at_strain(const std::vector<double> &strain, const std::vector<double> &q, double d_strain)
  {
    if (strain.size() != q.size() || q.size() < 2 || !(d_strain > 0))
      return nan;
    const double target = strain[0] + d_strain;
    for (std::size_t k = 1; k < q.size(); ++k)
      if (strain[k] >= target)
        {
          const double f = strain[k] > strain[k - 1] ? (target - strain[k - 1]) / (strain[k] - strain[k - 1]) : 1.0;
          return (q[k - 1] + f * (q[k] - q[k - 1]) - q[0]) / d_strain;
        }
    return nan;
  }

  PathSummary summarise_path(const std::vector<PathPoint> &path, double secant_strain)
  {
    PathSummary r;
    if (path.empty())
      return r;
    for (std::size_t k = 0; k < path.size(); ++k)
      if (path[k].t() > path[r.peak_index].t())
        r.peak_index = k;
    const PathPoint &p = path[r.peak_index];
    r.peak_t = p.t(), r.peak_s = p.s(), r.strain_at_peak = p.eps_a, r.intact_at_peak = p.intact_fraction;
    std::vector<double> e, q;
    for (const PathPoint &x : path)
      e.push_back(x.eps_a), q.push_back(x.sigma1 - x.sigma3);
    r.E50                = secant_modulus_at_half_peak(e, q);
    r.E_secant           = secant_modulus_at_strain(e, q, secant_strain);
    const PathPoint &end = path.back();
    const double     dg  = (end.eps_a - p.eps_a) - (end.eps_lat - p.eps_lat);
    r.psi_deg            = r.peak_index + 1 < path.size() && dg > 0
                               ? deg * std::asin(std::clamp((end.eps_v - p.eps_v) / dg, -1.0, 1.0))
                               : nan;
    return r;
  }

  ElasticConstants plane_strain_isotropic(const Eigen::Matrix3d &C)
  {
    const double a = 0.5 * (C(0, 0) + C(1, 1)), b = 0.5 * (C(0, 1) + C(1, 0));
    return {(a - b) * (a + 2 * b) / (a + b), b / (a + b), 0.5 * (a - b), 0.5 * C(2, 2),
            C(1, 1) - C(1, 0) * C(0, 1) / C(0, 0)};
  }

  StrengthFit fit_peak_line(const std::vector<double> &s, const std::vector<double> &t)
  {
    const micro::StrengthLine line = micro::fit_strength_line(s, t); // InputError unless >= 2 distinct s
    StrengthFit               f;
    f.c = line.c, f.phi_deg = line.phi_deg, f.points = int(s.size());
    const int  n        = f.points;
    const auto residual = [&](const Eigen::VectorXd &p, int i) {
      return t[i] - p[0] * std::cos(p[1]) - s[i] * std::sin(p[1]);
    };
    Eigen::VectorXd p0(2);
    p0 << line.c, line.phi_deg / deg;
    // Started at the least-squares solution: LM only supplies the covariance.
    const LeastSquaresResult ls = levenberg_marquardt(residual, n, p0);
    f.c_standard_error          = n > 2 ? ls.standard_error[0] : nan;
    f.phi_standard_error_deg    = n > 2 ? deg * ls.standard_error[1] : nan;
    double mean = 0, ss_res = 0, ss_tot = 0;
    for (double x : t)
      mean += x / n;
    for (int i = 0; i < n; ++i)
      {
        const double r = residual(p0, i);
        ss_res += r * r, ss_tot += (t[i] - mean) * (t[i] - mean);
        f.max_abs_residual = std::max(f.max_abs_residual, std::abs(r));
      }
    f.r2   = ss_tot > 0 ? 1 - ss_res / ss_tot : 1.0;
    f.rmse = std::sqrt(ss_res / n);
    return f;
  }
} // namespace mhbs::fit
