// Newton–Raphson for one load step, with a backtracking line search, and the
// linear solves.
#include "macro/wellbore/problem.h"

#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>

namespace mhbs::macro::wellbore
{
  void WellboreProblem::solve_linear(TrilinosWrappers::MPI::Vector &du)
  {
    try
      {
        solve_linear_system(du);
      }
    catch (const dealii::ExceptionBase &e) // a singular tangent, GMRES not converging: the step may be too large
      {
        throw NumericalFailure(std::string("wellbore: the linear solve failed: ") + e.get_exc_name());
      }
  }

  void WellboreProblem::solve_linear_system(TrilinosWrappers::MPI::Vector &du)
  {
    TimerOutput::Scope scope(timer, "linear solve");
    if (prm.linear_solver == "direct")
      {
        SolverControl                                  control(1, 0);
        TrilinosWrappers::SolverDirect::AdditionalData data(false, "Amesos_Klu");
        TrilinosWrappers::SolverDirect                 solver(control, data);
        solver.solve(system_matrix, du, system_rhs);
      }
    else
      {
        // GMRES, since the tangent is unsymmetric for non-associated flow; AMG on
        // the (elliptic) displacement block. The tolerance keeps Newton's quadratic
        // convergence down to the Newton tolerance.
        SolverControl                                     control(2000, 1e-3 * prm.newton_tolerance * force_scale);
        TrilinosWrappers::PreconditionAMG                 amg;
        TrilinosWrappers::PreconditionAMG::AdditionalData data;
        data.elliptic              = true;
        data.higher_order_elements = prm.fe_degree > 1;
        amg.initialize(system_matrix, data);
        // Right preconditioning: the stopping test then sees the true residual.
        SolverGMRES<TrilinosWrappers::MPI::Vector>::AdditionalData gmres_data(100, true);
        SolverGMRES<TrilinosWrappers::MPI::Vector>                 gmres(control, gmres_data);
        gmres.solve(system_matrix, du, system_rhs, amg);
      }
    constraints.distribute(du);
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

  bool WellboreProblem::solve_load_step(double lambda, unsigned &iterations)
  {
    // Newton–Raphson from the committed state. Each update δu is damped by a
    // backtracking line search on ‖R‖ (α = 1, ½, ¼, ...): while the set of
    // yielding points still changes, full steps can overshoot; near the solution
    // α = 1 is accepted and convergence is quadratic.
    TrilinosWrappers::MPI::Vector du(locally_owned, comm), u_start(locally_owned, comm);
    const double                  tol = newton_threshold();
    set_trial(u_owned);
    double res = residual(lambda, TangentRequest::consistent);
    residual_history.clear();
    for (iterations = 0;; ++iterations)
      {
        residual_history.push_back(res / force_scale);
        if (std::getenv("MHBS_NEWTON_TRACE"))
          pcerr << "  newton " << iterations << " |R|/|F| " << res / force_scale << "\n";
        if (!std::isfinite(res))
          return false;
        if (res <= tol)
          return true;
        if (iterations == prm.max_newton_iterations)
          return false;
        throw_if_interrupted(comm);
        du = 0;
        // A singular tangent (e.g. many apex returns) counts as a failed step:
        // the load step is cut back rather than aborting the run.
        int ok = 1;
        try
          {
            solve_linear(du);
          }
        catch (const NumericalFailure &)
          {
            ok = 0;
          }
        if (Utilities::MPI::min(ok, comm) == 0)
          return false;
        // Full step first, evaluated with its tangent (the usual case costs nothing
        // extra); on a tenfold increase of ‖R‖ search along du.
        u_start = u_owned;
        u_owned.add(1.0, du);
        set_trial(u_owned);
        const double full = residual(lambda, TangentRequest::consistent);
        res               = std::isfinite(full) && full < 10 * res // non-monotone: the active set may still move
                                ? full
                                : line_search(lambda, u_start, du, res, full);
      }
  }

  double WellboreProblem::line_search(double lambda, const TrilinosWrappers::MPI::Vector &u_start,
                                      const TrilinosWrappers::MPI::Vector &du, double res, double full)
  {
    // α = ½, ¼, ... with residual-only evaluations (no tangent), the first α that
    // reduces ‖R‖ below the start, or else the best one seen; then the tangent there.
    double best = full, best_alpha = 1.0;
    for (double alpha = 0.5; alpha > 0.05; alpha *= 0.5)
      {
        u_owned = u_start;
        u_owned.add(alpha, du);
        set_trial(u_owned);
        const double r = residual(lambda, TangentRequest::none);
        if (std::isfinite(r) && (r < best || !std::isfinite(best)))
          best = r, best_alpha = alpha;
        if (r < res)
          break;
      }
    u_owned = u_start;
    u_owned.add(best_alpha, du);
    set_trial(u_owned);
    return residual(lambda, TangentRequest::consistent);
  }
} // namespace mhbs::macro::wellbore
