// Anderson mixing (type II) of Newton corrections: x_{k+1} = x_k + f_k − (ΔX + ΔF) γ,
// γ = argmin ‖f_k − ΔF γ‖, over the last `depth` iterates. Each x_j + f_j of a
// closure-controlled step satisfies the (linear) closure constraint, and the mix
// is an affine combination of them, so it does too. Private to macro/wellbore/.
#pragma once

#include <deal.II/lac/trilinos_vector.h>

#include <Eigen/Dense>

#include <deque>

namespace mhbs::macro::wellbore
{
  class AndersonMixing
  {
  public:
    using Vector = dealii::TrilinosWrappers::MPI::Vector;

    explicit AndersonMixing(unsigned depth)
      : depth_(depth)
    {}

    /// Forgets the history (after a line search or a change of tangent).
    void reset() { history_.clear(); }

    /// Replaces the correction (f, df) computed at (x, λ) by the mixed one.
    void mix(const Vector &x, double lambda, Vector &f, double &df)
    {
      history_.push_back({x, f, lambda, df});
      if (history_.size() > depth_ + 1)
        history_.pop_front();
      const std::size_t n = history_.size() - 1; // differences
      if (n == 0)
        return;
      std::vector<Vector> dF(n, f), dX(n, x);
      Eigen::MatrixXd     A(n, n);
      Eigen::VectorXd     b(n);
      for (std::size_t j = 0; j < n; ++j)
        {
          dF[j] = history_[j + 1].f, dF[j] -= history_[j].f;
          dX[j] = history_[j + 1].x, dX[j] -= history_[j].x;
        }
      for (std::size_t i = 0; i < n; ++i)
        {
          b[i] = dF[i] * f;
          for (std::size_t j = 0; j <= i; ++j)
            A(i, j) = A(j, i) = dF[i] * dF[j];
        }
      // A small Tikhonov term keeps nearly parallel differences from blowing γ up.
      A.diagonal().array() += 1e-10 * A.diagonal().maxCoeff() + 1e-300;
      const Eigen::VectorXd gamma = A.ldlt().solve(b);
      for (std::size_t j = 0; j < n; ++j)
        {
          f.add(-gamma[j], dX[j]);
          f.add(-gamma[j], dF[j]);
          df -= gamma[j] * ((history_[j + 1].lambda - history_[j].lambda) + (history_[j + 1].df - history_[j].df));
        }
    }

  private:
    struct Iterate
    {
      Vector x, f;
      double lambda, df;
    };
    unsigned            depth_;
    std::deque<Iterate> history_;
  };
} // namespace mhbs::macro::wellbore
