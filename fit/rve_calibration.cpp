#include "fit/rve_calibration.h"

#include "fit/least_squares.h"
#include "micro/input_error.h"
#include "micro/interrupt.h"
#include "micro/strength_envelope.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace mhbs::fit
{
  namespace
  {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    constexpr double deg = 180 / M_PI;

    Eigen::Matrix2d cell_matrix(const micro::PeriodicRve &rve)
    {
      const auto     &cell = rve.system().cell;
      Eigen::Matrix2d H;
      H << cell.H[0][0], cell.H[0][1], cell.H[1][0], cell.H[1][1];
      return H;
    }

    PathPoint measure(const micro::PeriodicRve &rve, const Eigen::Matrix2d &H0_inv)
    {
      const Eigen::Matrix2d F = cell_matrix(rve) * H0_inv; // deformation gradient since the prepared state
      const micro::Matrix2  s = rve.stress();
      const auto           &b = rve.system().bonds;
      PathPoint             p;
      p.eps_a = -std::log(F(1, 1)), p.eps_lat = -std::log(F(0, 0)), p.eps_v = std::log(F.determinant());
      p.sigma1 = s(1, 1), p.sigma3 = s(0, 0);
      p.intact_fraction = b.size() ? double(b.intact) / double(b.size()) : 1.0;
      return p;
    }

    double mean(const std::vector<double> &v)
    {
      double m = 0;
      for (double x : v)
        m += x / double(v.size());
      return m;
    }

    /// Per path the quantities the surrogate averages (psi: finite ones only).
    struct PathValues
    {
      std::vector<double> s, t, E50s, Ms, nus, psis, secants;
    };

    PathValues collect(const std::vector<CalibrationPath> &paths, const SurrogateOptions &o)
    {
      PathValues v;
      for (const CalibrationPath &p : paths)
        {
          v.s.push_back(p.summary.peak_s), v.t.push_back(p.summary.peak_t);
          v.E50s.push_back(p.summary.E50), v.Ms.push_back(p.elastic.M), v.nus.push_back(p.elastic.nu);
          v.secants.push_back(p.summary.E_secant);
          if (std::isfinite(p.summary.psi_deg))
            v.psis.push_back(p.summary.psi_deg);
          if (!std::isfinite(p.summary.E50) || !(p.summary.E50 > 0))
            throw InputError("calibrate/max_strain", to_string_exact(o.max_strain),
                             "the path at sigma3' = " + to_string_exact(p.sigma3) +
                                 " Pa has no rise to half its peak (E50 undefined); allowed: a longer path or a "
                                 "smaller calibrate/strain_increment");
        }
      return v;
    }

    double surrogate_nu(const PathValues &v, const SurrogateOptions &o)
    {
      const double nu = o.poisson_ratio == "material" ? o.material_nu : mean(v.nus);
      if (!(nu >= 0 && nu < 0.5))
        throw InputError("calibrate/poisson_ratio", o.poisson_ratio,
                         "the paths' tangents give a mean nu = " + to_string_exact(nu) +
                             ", outside [0, 0.5) (an RVE whose probes break bonds); allowed: material (the value of "
                             "material/poisson_ratio)");
      return nu;
    }

    StrengthFit surrogate_line(const PathValues &v, const SurrogateOptions &o)
    {
      const StrengthFit line = fit_peak_line(v.s, v.t);
      if (!(line.phi_deg > 0 && line.phi_deg < 90) || !(line.c >= 0))
        throw InputError("calibrate/sigma3", "'" + o.sigma3_text + "'",
                         "the peak t-s line gives c = " + to_string_exact(line.c) +
                             " Pa, phi = " + to_string_exact(line.phi_deg) +
                             " deg, not a Mohr-Coulomb material (c >= 0, 0 < phi < 90); allowed: more or more widely "
                             "spaced confining stresses, or a larger rve/particles");
      return line;
    }

    double surrogate_E(const PathValues &v, const SurrogateOptions &o, double plane_strain_factor)
    {
      const std::string &m = o.modulus;
      const double       E = plane_strain_factor * (m == "E50"       ? mean(v.E50s)
                                                    : m == "initial" ? mean(v.Ms)
                                                                     : mean(v.secants));
      if (!(E > 0) || !std::isfinite(E))
        throw InputError("calibrate/modulus", m,
                         "gives E = " + to_string_exact(E) +
                             " Pa (a path shorter than calibrate/secant_strain, or a softening start); allowed: E50, "
                             "or a secant_strain inside every path");
      return E;
    }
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

  void follow_biaxial_path(micro::PeriodicRve &rve, double sigma3, const PathSettings &set, CalibrationPath &path)
  {
    using clock                    = std::chrono::steady_clock;
    const auto t1                  = clock::now();
    path.sigma3                    = sigma3;
    path.tangent                   = rve.tangent();
    path.elastic                   = plane_strain_isotropic(path.tangent);
    path.tangent_s                 = std::chrono::duration<double>(clock::now() - t1).count();
    const Eigen::Matrix2d H0_inv   = cell_matrix(rve).inverse();
    const std::uint64_t   updates0 = rve.system().contact_updates;
    path.curve.push_back(measure(rve, H0_inv));
    path.steps.push_back(0);
    const long n    = std::lround(std::ceil(set.max_strain / set.increment - 1e-9));
    double     peak = path.curve[0].t(), peak_strain = 0;
    for (long k = 1; k <= n; ++k)
      {
        throw_if_interrupted();
        rve.apply_mixed_increment(set.increment, sigma3);
        const auto &inc = rve.last_increment();
        path.curve.push_back(measure(rve, H0_inv));
        path.steps.push_back(inc.loading_steps + inc.relax_steps);
        path.unrelaxed_increments += inc.converged ? 0 : 1;
        path.lateral_max_deviation =
            std::max(path.lateral_max_deviation, std::abs(path.curve.back().sigma3 / sigma3 - 1));
        const double t = path.curve.back().t();
        if (t > peak)
          peak = t, peak_strain = path.curve.back().eps_a;
        // A bond-break cascade of a small RVE drops t for a few increments: only
        // a drop that persists stop_window past the peak ends the path.
        if (t < (1 - set.stop_after_peak) * peak && path.curve.back().eps_a >= peak_strain + set.stop_window)
          {
            path.stopped_after_peak = true;
            break;
          }
      }
    path.contact_updates = rve.system().contact_updates - updates0;
    path.summary         = summarise_path(path.curve, set.secant_strain);
  }

  Surrogate fit_surrogate(const std::vector<CalibrationPath> &paths, const SurrogateOptions &options)
  {
    // The checks in this order: each names the parameter that fixes it.
    const PathValues v = collect(paths, options);
    Surrogate        r;
    r.nu                  = surrogate_nu(v, options);
    r.plane_strain_factor = 1 - r.nu * r.nu;
    r.line                = surrogate_line(v, options);
    r.E                   = surrogate_E(v, options, r.plane_strain_factor);
    r.psi_deg = options.fitted_dilatancy && !v.psis.empty() ? std::clamp(mean(v.psis), 0.0, r.line.phi_deg) : 0.0;
    return r;
  }
} // namespace mhbs::fit
