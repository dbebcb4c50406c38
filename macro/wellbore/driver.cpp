// The analysis as the algorithm reads: set up, step the drawdown with Newton and
// cutbacks, post-process; and run_wellbore(), which validates the parameters.
#include "macro/wellbore/problem.h"

#include <deal.II/fe/fe_q.h>

#include <chrono>
#include <iomanip>
#include <mutex>
#include <random>

namespace mhbs::macro::wellbore
{
  namespace
  {
    /// The material with progress lines for RVE preparations (rank 0, verbose):
    /// at most one line every 2 s, so a normal preparation (under a second) prints none.
    MaterialSpec with_preparation_progress(MaterialSpec m, bool print)
    {
      if (!print)
        return m;
      using clock = std::chrono::steady_clock;
      struct Throttle
      {
        std::mutex        mutex;
        clock::time_point last = clock::now();
      };
      auto              throttle = std::make_shared<Throttle>();
      const std::size_t disks    = m.rve.base.sample.particles;
      m.rve_progress             = [throttle, disks](const std::string &stage, double f) {
        std::lock_guard<std::mutex> lock(throttle->mutex); // independent realisations prepare on threads
        if (clock::now() - throttle->last < std::chrono::seconds(2))
          return;
        throttle->last = clock::now();
        std::cerr << "wellbore: preparing an RVE of " << disks << " disks: " << stage << ", "
                  << (stage == "generate" ? "" : "step bound ") << int(100 * f) << " % "
                  << (stage == "generate" ? "done" : "used") << "\n";
      };
      return m;
    }
  } // namespace

  WellboreProblem::WellboreProblem(const WellboreParameters &p)
    : prm(p)
    , comm(MPI_COMM_WORLD)
    , rank(Utilities::MPI::this_mpi_process(MPI_COMM_WORLD))
    , pcerr(std::cerr, rank == 0 && p.verbose)
    , timer(pcerr, TimerOutput::never, TimerOutput::wall_times)
    , triangulation(MPI_COMM_WORLD)
    , fe(FE_Q<dim>(p.fe_degree), dim)
    , mapping(p.fe_degree)
    , dof_handler(triangulation)
    , quadrature(p.fe_degree + 1)
    , face_quadrature(p.fe_degree + 1)
    , factory(with_preparation_progress(p.material, rank == 0 && p.verbose))
  {
    // In-situ effective stress; σzz from plane-strain loading, ν(σxx + σyy).
    sigma0    = Mandel6::Zero();
    sigma0[0] = -(p.sigma_H - p.pore_pressure);
    sigma0[1] = -(p.sigma_h - p.pore_pressure);
    sigma0[2] = p.material.constants.nu * (sigma0[0] + sigma0[1]);
    std::ostringstream id;
    id << std::hex << std::random_device{}() << '-' << std::chrono::system_clock::now().time_since_epoch().count();
    run_id = Utilities::MPI::broadcast(comm, id.str(), 0);
  }

  WellboreResult WellboreProblem::run()
  {
    Timer          wall_clock(comm, true);
    WellboreResult res;
    double   lambda = 0, d_lambda = prm.load_control == "closure" ? prm.closure / prm.load_steps : 1.0 / prm.load_steps;
    unsigned step = 0;
    initialise(res, lambda, d_lambda, step);
    load_stepping(res, lambda, d_lambda, step);
    res.wall_time_s = wall_clock.wall_time();
    return res;
  }

  void WellboreProblem::initialise(WellboreResult &res, double &lambda, double &d_lambda, unsigned &step)
  {
    {
      TimerOutput::Scope scope(timer, "setup");
      make_quarter_annulus(triangulation, manifold, prm.inner_radius, prm.inner_radius * prm.outer_radius_ratio,
                           prm.angular_cells, prm.global_refinements);
      setup_system();
      setup_gauss_points();
      setup_closure_functional();
      force_scale = load_scale();
    }
    {
      // The stiffness users compare with (a DEM RVE's probed tangent): rank 0's first point.
      std::array<double, 9> c{};
      if (!points.empty())
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            c[3 * i + j] = points.front()->model->elastic_tangent()(plane_index[i], plane_index[j]);
      res.initial_tangent = Utilities::MPI::broadcast(comm, c, 0);
    }
    res.n_cells        = triangulation.n_global_active_cells();
    res.n_dofs         = dof_handler.n_dofs();
    res.n_gauss_points = res.n_cells * quadrature.size();
    if (!prm.restart_directory.empty())
      read_checkpoint(lambda, d_lambda, step, res); // before any output: a refusal is the only line
    pcerr << "wellbore: " << res.n_cells << " cells, " << res.n_dofs << " dofs, "
          << Utilities::MPI::n_mpi_processes(comm) << " rank(s), model " << prm.material.model << "\n";
    if (prm.restart_directory.empty())
      {
        res.steps.push_back(measure_wall(0.0));
        write_vtu(step, 0.0, res);
      }
    else
      pcerr << "wellbore: restarted from " << prm.restart_directory << " at step " << step << ", lambda " << lambda
            << "\n";
  }

  void WellboreProblem::load_stepping(WellboreResult &res, double &lambda, double &d_step, unsigned &step)
  {
    // d_step is the load-factor increment (pressure control) or the closure
    // increment [m] (closure control); a cutback halves it.
    const bool closure_control = prm.load_control == "closure";
    Timer      clock;
    unsigned   steps_this_run    = 0;
    long       checkpointed_step = -1; // by this run, into its own output
    unsigned   cutbacks_in_row   = 0;
    while (!path_complete(res, lambda))
      {
        throw_if_interrupted(comm);
        if (prm.stop_after_steps > 0 && steps_this_run == prm.stop_after_steps)
          {
            res.complete = false, res.path_end = "stopped";
            pcerr << "wellbore: stopping after " << steps_this_run << " steps as asked; restart from the checkpoint\n";
            break;
          }
        const double          committed_closure = res.steps.back().wall_closure;
        std::optional<double> closure_target;
        if (closure_control)
          closure_target = std::min(prm.closure, committed_closure + d_step);
        double   trial = closure_control ? lambda : std::min(1.0, lambda + d_step);
        unsigned its   = 0;
        switch_points_ahead(res, closure_target ? *closure_target - committed_closure : trial - lambda, step);
        bool converged = solve_load_step(trial, closure_target, its);
        if (converged && closure_control && trial > 1.0)
          {
            // The mud pressure would fall below loading/mud_pressure: the formation
            // stands there; the last step goes to it under pressure control.
            rollback_gauss_points();
            u_owned = u_committed_owned, trial = 1.0, closure_target.reset();
            converged = solve_load_step(trial, closure_target, its);
          }
        if (!converged)
          {
            // Cutback: back to the committed state with half the step.
            rollback_gauss_points();
            u_owned = u_committed_owned;
            // Pressure control: solver/max_cutbacks halvings in all; closure
            // control, whose step grows back: in a row, since the last converged step.
            ++res.cutbacks, ++cutbacks_in_row;
            if ((closure_control ? cutbacks_in_row : res.cutbacks) > prm.max_cutbacks)
              throw NumericalFailure(no_equilibrium_message(trial, closure_target));
            d_step *= 0.5;
            pcerr << "wellbore: no convergence at " << (closure_target ? "closure " : "lambda ")
                  << (closure_target ? *closure_target : trial) << ", cutting the step to " << d_step << "\n";
            continue;
          }
        // Adaptive models check the converged step; a point that switched to a
        // finer model starts from the committed state, so the step is recomputed.
        if (const unsigned long switched = refine_gauss_points(); switched > 0)
          {
            rollback_gauss_points();
            u_owned = u_committed_owned;
            res.switches += switched;
            ++res.recomputed_steps;
            pcerr << "wellbore: " << switched << " Gauss point(s) switched to a finer model at step " << step + 1
                  << "; recomputing the step\n";
            continue;
          }
        commit_gauss_points();
        u_committed_owned = u_owned;
        lambda            = trial;
        cutbacks_in_row   = 0;
        ++step;
        // Closure control: after a cutback the increment grows back (doubling,
        // up to the nominal loading/closure / load_steps) once a step converges
        // in at most a third of the allowed iterations; past a difficult point
        // the path would otherwise crawl on at the halved step.
        if (closure_control && its <= prm.max_newton_iterations / 3)
          d_step = std::min(prm.closure / prm.load_steps, 2 * d_step);
        record_step(res, lambda, its, step, steps_this_run, d_step, checkpointed_step, clock);
      }
    if (res.complete)
      res.path_end = lambda >= 1.0 - 1e-12 ? "mud_pressure" : "closure";
    find_limit_point(res);
    finish(res, lambda, d_step, step, checkpointed_step);
  }

  bool WellboreProblem::path_complete(const WellboreResult &res, double lambda) const
  {
    if (lambda >= 1.0 - 1e-12) // loading/mud_pressure reached
      return true;
    return prm.load_control == "closure" && res.steps.back().wall_closure >= prm.closure - 1e-9 * std::abs(prm.closure);
  }

  void WellboreProblem::switch_points_ahead(WellboreResult &res, double increment, unsigned step)
  {
    // Adaptive models switch now the points that the coming step, predicted
    // from the last one, would switch, so that the step is solved once. The
    // ratio is of the controlled quantity (load factor or closure).
    const std::size_t n = res.steps.size();
    if (n < 2)
      return;
    const double last = prm.load_control == "closure" ? res.steps[n - 1].wall_closure - res.steps[n - 2].wall_closure
                                                      : res.steps[n - 1].lambda - res.steps[n - 2].lambda;
    if (!(last > 0))
      return;
    if (const unsigned long ahead = refine_gauss_points_ahead(increment / last); ahead > 0)
      {
        res.switches += ahead, res.switches_ahead += ahead;
        pcerr << "wellbore: " << ahead << " Gauss point(s) switched to a finer model ahead of step " << step + 1
              << "\n";
      }
  }

  std::string WellboreProblem::no_equilibrium_message(double lambda, const std::optional<double> &closure_target) const
  {
    const std::string where = closure_target ? "closure " + to_string_exact(*closure_target) + " m"
                                             : "load factor " + to_string_exact(lambda);
    return "wellbore: no equilibrium at mud pressure " +
           to_string_exact(effective_wall_pressure(lambda) + prm.pore_pressure) + " Pa: Newton did not converge at " +
           where + " after " + std::to_string(prm.max_cutbacks) +
           " cutbacks; allowed: a gentler drawdown (more loading/load_steps), more solver/max_cutbacks, " +
           (closure_target ? std::string("or a smaller loading/closure")
                           : std::string("loading/control = closure to pass a limit point, or a mud pressure nearer "
                                         "the in-situ stress"));
  }

  void WellboreProblem::record_step(WellboreResult &res, double lambda, unsigned its, unsigned step,
                                    unsigned &steps_this_run, double d_step, long &checkpointed_step, Timer &clock)
  {
    LoadStepRecord rec    = measure_wall(lambda);
    rec.newton_iterations = its;
    rec.dem_points        = count_dem_points();
    rec.residuals         = residual_history;
    res.total_newton_iterations += its;
    res.steps.push_back(rec);
    ++steps_this_run;
    const bool last = path_complete(res, lambda);
    if (last || (prm.vtu_interval > 0 && step % prm.vtu_interval == 0))
      write_vtu(step, lambda, res);
    write_snapshot(step, res);
    if (prm.checkpoint_interval > 0 &&
        (step % prm.checkpoint_interval == 0 || last || steps_this_run == prm.stop_after_steps))
      write_checkpoint(lambda, d_step, step, res), checkpointed_step = step;
    // Progress: the share of the path done (load factor, or closure of its target).
    const double done = prm.load_control == "closure" ? std::max(lambda, rec.wall_closure / prm.closure) : lambda;
    const double t    = clock.wall_time();
    pcerr << "wellbore: step " << step << "  lambda " << std::setprecision(3) << lambda << "  mud pressure "
          << rec.mud_pressure / 1e6 << " MPa  closure " << rec.wall_closure * 1e3 << " mm  Newton " << its
          << "  yielding " << rec.yielding_points << "  DEM points " << rec.dem_points << "  " << int(100 * done)
          << "%  ETA " << std::setprecision(2) << t * (1 - done) / std::max(done, 1e-12) << " s\n";
  }

  void WellboreProblem::finish(WellboreResult &res, double lambda, double d_lambda, unsigned step,
                               long checkpointed_step)
  {
    // Every output with checkpoints ends with one, so that it can be continued.
    if (prm.checkpoint_interval > 0 && checkpointed_step != long(step))
      write_checkpoint(lambda, d_lambda, step, res);
    if (prm.checkpoint_interval > 0 && !prm.output_directory.empty())
      keep_only_checkpoint(step); // the fallback set is not needed once the run has ended

    {
      TimerOutput::Scope scope(timer, "post-processing");
      const auto         profile = gather_profile(theta0_id);
      res.plastic_radius         = plastic_radius_from_profile(profile);
      res.profile.clear();
      for (const auto &q : profile)
        res.profile.push_back({{q.r, q.sigma_r, q.sigma_theta}});
      res.plastic_radius_y = plastic_radius_from_profile(gather_profile(theta90_id));
      compute_reference_error(res);
    }
    {
      TimerOutput::Scope scope(timer, "output");
      write_csv(res);
    }
    add_material_cost(res);
    if (!prm.output_directory.empty())
      res.files.insert(res.files.end(), {"wellbore.pvd", "wall.csv", "profile.csv", "cells.csv"});
    if (!prm.output_directory.empty() && prm.checkpoint_interval > 0)
      res.files.push_back("checkpoint.<step>.<rank>.h5");
    for (const auto &[section, seconds] : timer.get_summary_data(TimerOutput::total_wall_time))
      res.timings_s[section] = seconds;
    pcerr << "wellbore: time";
    for (const auto &[section, seconds] : res.timings_s)
      pcerr << "  " << section << " " << std::setprecision(3) << seconds << " s";
    pcerr << "\n";
  }
} // namespace mhbs::macro::wellbore

namespace mhbs::macro
{
  WellboreResult run_wellbore(const WellboreParameters &p)
  {
    if (!(p.inner_radius > 0))
      throw InputError("geometry/inner_radius", to_string_exact(p.inner_radius), "allowed: > 0 m");
    if (!(p.outer_radius_ratio >= 2))
      throw InputError("geometry/outer_radius_ratio", to_string_exact(p.outer_radius_ratio), "allowed: >= 2");
    if (!(p.sigma_H > p.pore_pressure) || !(p.sigma_h > p.pore_pressure))
      throw InputError("in_situ/sigma_H, sigma_h", to_string_exact(p.sigma_H) + ", " + to_string_exact(p.sigma_h),
                       "allowed: total far-field stresses above the pore pressure " + to_string_exact(p.pore_pressure) +
                           " Pa");
    if (p.outer_boundary != "in_situ" && p.outer_boundary != "exact")
      throw InputError("loading/outer_boundary", p.outer_boundary, "allowed: in_situ|exact");
    if (p.load_control != "pressure" && p.load_control != "closure")
      throw InputError("loading/control", p.load_control, "allowed: pressure|closure");
    if (p.load_control == "closure")
      {
        if (!(p.closure > 0))
          throw InputError("loading/closure", to_string_exact(p.closure),
                           "allowed: > 0 m with loading/control = closure (the final mean wall closure)");
        if (!(p.mud_pressure < 0.5 * (p.sigma_H + p.sigma_h)))
          throw InputError("loading/mud_pressure", to_string_exact(p.mud_pressure),
                           "allowed with loading/control = closure: below the mean in-situ stress " +
                               to_string_exact(0.5 * (p.sigma_H + p.sigma_h)) + " Pa (a drawdown closes the hole)");
      }
    material_model(p.material.model); // a registered model
    if (p.outer_boundary == "exact" &&
        !wellbore_closed_form(p.material, p.inner_radius, p.sigma_H - p.pore_pressure, p.sigma_h - p.pore_pressure,
                              p.mud_pressure - p.pore_pressure))
      throw InputError("loading/outer_boundary", p.outer_boundary,
                       "no closed form describes this problem (elastic, or perfectly plastic Mohr-Coulomb with "
                       "sigma_H = sigma_h); allowed: in_situ");
    wellbore::WellboreProblem problem(p);
    return problem.run();
  }
} // namespace mhbs::macro
