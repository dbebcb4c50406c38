#include "fit/least_squares.h"

#include <cmath>

namespace mhbs::fit
{
  namespace
  {
    Eigen::VectorXd residuals(const std::function<double(const Eigen::VectorXd &, int)> &f, int n,
                              const Eigen::VectorXd &p)
    {
      Eigen::VectorXd r(n);
      for (int i = 0; i < n; ++i)
        r[i] = f(p, i);
      return r;
    }

    Eigen::MatrixXd jacobian(const std::function<double(const Eigen::VectorXd &, int)> &f, int n,
                             const Eigen::VectorXd &p)
    {
      Eigen::MatrixXd J(n, p.size());
      for (int k = 0; k < p.size(); ++k)
        {
          // A constant at 0 in large units (a modulus in Pa) would get a step below
          // the round-off of the model: a column of zeros. Then the step grows.
          double h = 1e-6 * std::max(std::abs(p[k]), 1e-3);
          for (int grow = 0; grow < 8; ++grow, h *= 1e3)
            {
              Eigen::VectorXd pp = p, pm = p;
              pp[k] += h;
              pm[k] -= h;
              J.col(k) = (residuals(f, n, pp) - residuals(f, n, pm)) / (2 * h);
              if (p[k] != 0 || J.col(k).cwiseAbs().maxCoeff() > 0)
                break;
            }
        }
      return J;
    }
  } // namespace

  LeastSquaresResult levenberg_marquardt(const std::function<double(const Eigen::VectorXd &, int)> &f, int n,
                                         const Eigen::VectorXd &p0, double tol, int max_it)
  {
    LeastSquaresResult out;
    Eigen::VectorXd    p   = p0;
    Eigen::VectorXd    r   = residuals(f, n, p);
    double             rss = r.squaredNorm(), mu = 1e-3;
    for (out.iterations = 0; out.iterations < max_it; ++out.iterations)
      {
        const Eigen::MatrixXd J        = jacobian(f, n, p);
        const Eigen::MatrixXd JtJ      = J.transpose() * J;
        const Eigen::VectorXd g        = J.transpose() * r;
        bool                  improved = false;
        // Marquardt's scaling: damp with the diagonal of JᵀJ (invariant to the
        // units of each constant).
        for (int tries = 0; tries < 30 && !improved; ++tries)
          {
            Eigen::MatrixXd A = JtJ;
            A.diagonal() += mu * JtJ.diagonal().cwiseMax(1e-300);
            const Eigen::VectorXd dp      = A.ldlt().solve(-g);
            const Eigen::VectorXd p_new   = p + dp;
            const Eigen::VectorXd r_new   = residuals(f, n, p_new);
            const double          rss_new = r_new.squaredNorm();
            if (std::isfinite(rss_new) && rss_new <= rss)
              {
                const double step = dp.norm() / std::max(p.norm(), 1e-300);
                const double drop = (rss - rss_new) / std::max(rss, 1e-300);
                p = p_new, r = r_new;
                rss      = rss_new;
                mu       = std::max(mu / 3, 1e-12);
                improved = true;
                if (step < tol || drop < tol || rss < 1e-300)
                  out.converged = true;
              }
            else
              mu *= 4;
          }
        if (!improved || out.converged)
          {
            out.converged = out.converged || !improved; // no descent left: a (local) minimum
            break;
          }
      }
    out.params                = p;
    out.rss                   = rss;
    const Eigen::MatrixXd J   = jacobian(f, n, p);
    const int             dof = std::max(1, n - int(p.size()));
    const Eigen::MatrixXd cov = (J.transpose() * J).ldlt().solve(Eigen::MatrixXd::Identity(p.size(), p.size()));
    out.standard_error        = (cov.diagonal() * rss / dof).cwiseSqrt();
    return out;
  }
} // namespace mhbs::fit
