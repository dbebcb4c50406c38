// Newton–Raphson for one load step, with a backtracking line search, and the
// linear solves.
#include "macro/wellbore/problem.h"

#include "macro/wellbore/anderson.h"

#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>

namespace mhbs::macro::wellbore
{
  void WellboreProblem::solve_linear(const LinearSystems &systems)
  {
    try
      {
        solve_linear_systems(systems);
      }
    catch (const dealii::ExceptionBase &e) // a singular tangent, GMRES not converging: the step may be too large
      {
        throw NumericalFailure(std::string("wellbore: the linear solve failed: ") + e.get_exc_name());
      }
  }

  void WellboreProblem::solve_linear_systems(const LinearSystems &systems)
  {
    TimerOutput::Scope scope(timer, "linear solve");
    if (prm.linear_solver == "direct")
      {
        SolverControl                                  control(1, 0);
        TrilinosWrappers::SolverDirect::AdditionalData data(false, "Amesos_Klu");
        TrilinosWrappers::SolverDirect                 solver(control, data);
        solver.initialize(system_matrix); // one factorisation for every right-hand side
        for (const auto &[x, b] : systems)
          solver.solve(*x, *b);
      }
    else
      {
        // GMRES, since the tangent is unsymmetric for non-associated flow; AMG on
        // the (elliptic) displacement block. The tolerance keeps Newton's quadratic
        // convergence down to the Newton tolerance.
        TrilinosWrappers::PreconditionAMG                 amg;
        TrilinosWrappers::PreconditionAMG::AdditionalData data;
        data.elliptic              = true;
        data.higher_order_elements = prm.fe_degree > 1;
        amg.initialize(system_matrix, data);
        for (const auto &[x, b] : systems)
          {
            // Relative to its own right-hand side: ∂F/∂λ is of another scale than R.
            const double  scale = x == systems.front().first ? force_scale : b->l2_norm();
            SolverControl control(2000, 1e-3 * prm.newton_tolerance * std::max(scale, 1e-300));
            // Right preconditioning: the stopping test then sees the true residual.
            SolverGMRES<TrilinosWrappers::MPI::Vector>::AdditionalData gmres_data(100, true);
            SolverGMRES<TrilinosWrappers::MPI::Vector>                 gmres(control, gmres_data);
            gmres.solve(system_matrix, *x, *b, amg);
          }
      }
    for (const auto &[x, b] : systems)
      constraints.distribute(*x);
  }

  double WellboreProblem::solve_bordered(double lambda, double closure_target, TrilinosWrappers::MPI::Vector &du)
  {
    // [K  −F̂] [δu]   [−R            ]
    // [gᵀ  0 ] [δλ] = [c* − g·u      ]   (F̂ = ∂F/∂λ): two solves with one K.
    // The closure is linear in u, so after one full correction it holds exactly;
    // past the limit point g·b < 0 and δλ turns negative (the mud pressure rises).
    TrilinosWrappers::MPI::Vector load_direction(locally_owned, comm), b(locally_owned, comm);
    assemble_load_direction(lambda, load_direction);
    du = 0;
    solve_linear({{&du, &system_rhs}, {&b, &load_direction}});
    const double gb = closure_functional * b;
    if (!(std::abs(gb) > 0) || !std::isfinite(gb))
      throw NumericalFailure("wellbore: closure control: the wall closure does not change with the mud pressure");
    const double d_lambda = (closure_target - closure_functional * u_owned - closure_functional * du) / gb;
    du.add(d_lambda, b);
    return d_lambda;
  }

  void WellboreProblem::set_trial(const TrilinosWrappers::MPI::Vector &u)
  {
    TrilinosWrappers::MPI::Vector diff(u);
    diff -= u_committed_owned;
    du_ghost = diff;
  }

  double WellboreProblem::residual(double lambda, TangentRequest tangent)
  {
    if (!update_material_points(tangent))
      return std::numeric_limits<double>::quiet_NaN(); // a failed point: cut the step back
    return assemble_system(lambda, tangent != TangentRequest::none);
  }

  double WellboreProblem::newton_threshold() const
  {
    double noise = 0;
    for (const GaussPoint *gp : points)
      noise = std::max(noise, gp->model->stress_accuracy());
    return std::max(prm.newton_tolerance * force_scale, Utilities::MPI::max(noise, comm) * in_situ_scale);
  }

  bool WellboreProblem::solve_load_step(double &lambda, std::optional<double> closure_target, unsigned &iterations)
  {
    // Newton–Raphson from the committed state. Each update (δu, δλ) is damped by
    // a backtracking line search on ‖R‖ (α = 1, ½, ¼, ...): while the set of
    // yielding points still changes, full steps can overshoot; near the solution
    // α = 1 is accepted and convergence is quadratic. Under closure control the
    // step has also converged only once the closure constraint holds.
    TrilinosWrappers::MPI::Vector du(locally_owned, comm), u_start(locally_owned, comm);
    const double                  tol           = newton_threshold();
    const auto                    closure_error = [&] {
      return closure_target ? std::abs(closure_functional * u_owned - *closure_target) : 0.0;
    };
    const double closure_tol = closure_target ? 1e-9 * std::max(std::abs(*closure_target), prm.inner_radius * 1e-9) : 0;
    // Three rises of |R| in a row: the consistent (for DEM points: secant)
    // iterates drift; the rest of the step uses the elastic tangent, whose
    // modified-Newton iterates converge linearly but surely.
    TangentRequest tangent = TangentRequest::consistent;
    unsigned       rises   = 0;
    AndersonMixing anderson(prm.anderson_depth);
    set_trial(u_owned);
    double res = residual(lambda, tangent);
    residual_history.clear();
    for (iterations = 0;; ++iterations)
      {
        if (!residual_history.empty() && res > residual_history.back() * force_scale && ++rises == 3)
          {
            tangent = TangentRequest::elastic;
            res     = residual(lambda, tangent); // the same state, the elastic tangent
            anderson.reset();
          }
        else if (!residual_history.empty() && res <= residual_history.back() * force_scale)
          rises = 0;
        residual_history.push_back(res / force_scale);
        if (std::getenv("MHBS_NEWTON_TRACE"))
          pcerr << "  newton " << iterations << " |R|/|F| " << res / force_scale << "  lambda " << lambda << "\n";
        if (!std::isfinite(res))
          return false;
        if (res <= tol && closure_error() <= closure_tol)
          return true;
        if (iterations == prm.max_newton_iterations)
          return false;
        throw_if_interrupted(comm);
        // A singular tangent (e.g. many apex returns) counts as a failed step:
        // the load step is cut back rather than aborting the run.
        int    ok       = 1;
        double d_lambda = 0;
        try
          {
            if (closure_target)
              d_lambda = solve_bordered(lambda, *closure_target, du);
            else
              du = 0, solve_linear({{&du, &system_rhs}});
          }
        catch (const NumericalFailure &)
          {
            ok = 0;
          }
        if (Utilities::MPI::min(ok, comm) == 0)
          return false;
        if (prm.anderson_depth > 0)
          anderson.mix(u_owned, lambda, du, d_lambda);
        // Full step first, evaluated with its tangent (the usual case costs nothing
        // extra); on a tenfold increase of ‖R‖ search along (du, dλ).
        u_start                   = u_owned;
        const double lambda_start = lambda;
        u_owned.add(1.0, du);
        lambda += d_lambda;
        set_trial(u_owned);
        const double full = residual(lambda, tangent);
        if (std::isfinite(full) && full < 10 * res) // non-monotone: the active set may still move
          res = full;
        else
          res = line_search(lambda, lambda_start, d_lambda, u_start, du, res, full, tangent), anderson.reset();
      }
  }

  double WellboreProblem::line_search(double &lambda, double lambda_start, double d_lambda,
                                      const TrilinosWrappers::MPI::Vector &u_start,
                                      const TrilinosWrappers::MPI::Vector &du, double res, double full,
                                      TangentRequest tangent)
  {
    // α = ½, ¼, ... with residual-only evaluations (no tangent), the first α that
    // reduces ‖R‖ below the start, or else the best one seen; then the tangent there.
    double     best = full, best_alpha = 1.0;
    const auto try_alpha = [&](double alpha, TangentRequest tangent) {
      u_owned = u_start;
      u_owned.add(alpha, du);
      lambda = lambda_start + alpha * d_lambda;
      set_trial(u_owned);
      return residual(lambda, tangent);
    };
    for (double alpha = 0.5; alpha > 0.05; alpha *= 0.5)
      {
        const double r = try_alpha(alpha, TangentRequest::none);
        if (std::isfinite(r) && (r < best || !std::isfinite(best)))
          best = r, best_alpha = alpha;
        if (r < res)
          break;
      }
    return try_alpha(best_alpha, tangent);
  }
} // namespace mhbs::macro::wellbore
