// Nonlinear least squares by Levenberg–Marquardt with a central-difference
// Jacobian: small problems (a handful of constants, tens to thousands of points),
// used to fit the paper's macroscopic laws to a campaign of biaxial tests.
#pragma once

#include <Eigen/Dense>

#include <functional>

namespace mhbs::fit
{
  struct LeastSquaresResult
  {
    Eigen::VectorXd params;
    Eigen::VectorXd standard_error; ///< from the Gauss–Newton covariance σ²(JᵀJ)⁻¹
    double          rss        = 0; ///< residual sum of squares (of the weighted residuals)
    int             iterations = 0;
    bool            converged  = false;
  };

  /// Minimises Σ_i r_i(p)², r_i = residual(p, i), i = 0..n−1, from p0.
  /// Converges when the relative step and the relative change of the RSS both fall
  /// below `tolerance`.
  LeastSquaresResult levenberg_marquardt(const std::function<double(const Eigen::VectorXd &, int)> &residual, int n,
                                         const Eigen::VectorXd &p0, double tolerance = 1e-12, int max_iterations = 500);
} // namespace mhbs::fit
